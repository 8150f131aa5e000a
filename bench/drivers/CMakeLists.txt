# Fixed-work drivers for instruction counts (scripts/perf-gate.sh runs them under callgrind):
# no timing inside, a fixed deterministic amount of work, a checksum printed at the end.
# build/bench/drivers/drive_<name>.
function(tandem_add_driver name source)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${source})
  tandem_target_defaults(${name})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_compile_definitions(${name} PRIVATE TANDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench/drivers)
endfunction()

if(TARGET tandem_primitives)
  tandem_add_driver(drive_periodic_dmp periodic_dmp_driver.cpp LIBS tandem::primitives)
  tandem_add_driver(drive_discrete_dmp discrete_dmp_driver.cpp LIBS tandem::primitives)
  tandem_add_driver(drive_ilwr ilwr_driver.cpp LIBS tandem::primitives)
  tandem_add_driver(drive_rls rls_driver.cpp LIBS tandem::primitives)
  tandem_add_driver(drive_rrrc rrrc_driver.cpp LIBS tandem::primitives)
endif()

if(TARGET tandem_engine)
  tandem_add_driver(drive_box_world box_world_driver.cpp LIBS tandem::robots tandem::engine)
  tandem_add_driver(drive_fcl_distance fcl_distance_driver.cpp LIBS tandem::engine)
  tandem_add_driver(perf_versions perf_versions.cpp LIBS tandem::engine tandem::primitives)
endif()

if(TARGET tandem_tasks)
  tandem_add_driver(drive_task_episode task_episode_driver.cpp LIBS tandem::tasks)
endif()
