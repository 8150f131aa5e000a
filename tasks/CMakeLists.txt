find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
# Boost.Math's Student t quantile (header-only) for the 95 % intervals of bench and compare.
find_package(Boost 1.74 REQUIRED)

# The built-in tasks, in `tandem list` order: a name here is src/builtin/<name>.cpp defining
# make_<name>_task(), and the one line that registers it (the generated tandem_builtin_tasks.inc
# lists the factories for builtin_tasks.cpp).
set(tandem_builtin_tasks moving_contact force_adapt coaching lwr_pair box_carry carpet_carry
    table_wipe chair_push surface_follow pot_stir pedal_crank)
set(tandem_builtin_task_sources)
set(tandem_builtin_task_lines "")
foreach(task IN LISTS tandem_builtin_tasks)
  list(APPEND tandem_builtin_task_sources src/builtin/${task}.cpp)
  string(APPEND tandem_builtin_task_lines "TANDEM_TASK(make_${task}_task)\n")
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/tandem_builtin_tasks.inc
     CONTENT "${tandem_builtin_task_lines}")

add_library(tandem_tasks STATIC
  src/assets.cpp
  src/scene.cpp
  src/csv.cpp
  src/dmp_file.cpp
  src/param.cpp
  src/task.cpp
  src/scenario.cpp
  src/task_registry.cpp
  src/builtin_tasks.cpp
  src/runner.cpp
  src/stats.cpp
  src/claims.cpp
  src/peer_channel.cpp
  src/random_streams.cpp
  src/episode.cpp
  src/schema_pieces.cpp
  src/trace_metrics.cpp
  src/bullet_arms.cpp
  ${tandem_builtin_task_sources}
)
add_library(tandem::tasks ALIAS tandem_tasks)
target_include_directories(tandem_tasks PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tandem_tasks
  PUBLIC tandem::primitives tandem::engine Eigen3::Eigen nlohmann_json::nlohmann_json
         tomlplusplus::tomlplusplus
  PRIVATE Boost::headers)
if(TARGET tandem_robots)
  target_link_libraries(tandem_tasks PUBLIC tandem::robots)
endif()
tandem_target_defaults(tandem_tasks)
target_compile_definitions(tandem_tasks PRIVATE TANDEM_BUILD_DATA_DIR="${TANDEM_BUILD_DATA_DIR}")

# Build information for the `build` block of metrics.json (engineer "tasks"): project version,
# `git describe` at configure time, compiler id and version, Bullet version.
find_package(Git QUIET)
set(TANDEM_BUILD_GIT "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --tags
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE tandem_git_describe
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE tandem_git_result)
  if(tandem_git_result EQUAL 0 AND NOT tandem_git_describe STREQUAL "")
    set(TANDEM_BUILD_GIT "${tandem_git_describe}")
  endif()
endif()
find_package(Bullet QUIET CONFIGS BulletConfig-float64.cmake)
set(TANDEM_BUILD_BULLET "${BULLET_VERSION_STRING}")
if(TANDEM_BUILD_BULLET STREQUAL "")
  set(TANDEM_BUILD_BULLET "unknown")
endif()
set(TANDEM_BUILD_COMPILER "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")
configure_file(src/build_config.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/tandem_tasks_build_config.hpp @ONLY)
target_include_directories(tandem_tasks PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# The report viewer's JavaScript bundle (report/): npm installs the pinned packages of
# report/package-lock.json into report/node_modules, then report/build.mjs bundles the viewer
# into one script that report_bundle.cpp links into the binary.
find_program(TANDEM_NODE node REQUIRED)
find_program(TANDEM_NPM npm REQUIRED)
set(tandem_report_dir ${PROJECT_SOURCE_DIR}/report)
set(tandem_report_bundle ${CMAKE_BINARY_DIR}/report/tandem-report.js)
set(tandem_report_sources)
foreach(file bench.js controllers.js dom.js format.js main.js plots.js replay.js stats.js style.css
             views.js)
  list(APPEND tandem_report_sources ${tandem_report_dir}/src/${file})
endforeach()
add_custom_command(
  OUTPUT ${CMAKE_BINARY_DIR}/report/npm-ci.stamp
  COMMAND ${TANDEM_NPM} ci --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_BINARY_DIR}/report/npm-ci.stamp
  WORKING_DIRECTORY ${tandem_report_dir}
  DEPENDS ${tandem_report_dir}/package.json ${tandem_report_dir}/package-lock.json
  COMMENT "npm ci: the report viewer's packages"
  VERBATIM)
add_custom_command(
  OUTPUT ${tandem_report_bundle}
  COMMAND ${TANDEM_NODE} ${tandem_report_dir}/build.mjs ${tandem_report_bundle}
  DEPENDS ${CMAKE_BINARY_DIR}/report/npm-ci.stamp ${tandem_report_dir}/build.mjs
          ${tandem_report_sources}
  COMMENT "Bundling the report viewer"
  VERBATIM)
add_custom_target(tandem_report_bundle DEPENDS ${tandem_report_bundle})
set_source_files_properties(cli/report_bundle.cpp PROPERTIES
  OBJECT_DEPENDS ${tandem_report_bundle}
  COMPILE_DEFINITIONS "TANDEM_REPORT_BUNDLE=\"${tandem_report_bundle}\"")

# The command line: build/tandem.
add_executable(tandem
  cli/main.cpp
  cli/cmd_bench.cpp
  cli/cmd_dmp.cpp
  cli/cmd_freq.cpp
  cli/cmd_mesh.cpp
  cli/cmd_model.cpp
  cli/cmd_report.cpp
  cli/cmd_run.cpp
  cli/report_bundle.cpp
)
add_dependencies(tandem tandem_report_bundle)
target_link_libraries(tandem PRIVATE tandem::tasks CLI11::CLI11)
target_compile_definitions(tandem PRIVATE TANDEM_VERSION="${PROJECT_VERSION}")
tandem_target_defaults(tandem)
set_target_properties(tandem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
install(TARGETS tandem RUNTIME DESTINATION bin)
# The claims `tandem bench` checks, found in the data folder like robots and meshes.
install(DIRECTORY claims/ DESTINATION share/tandem/tasks/claims)
