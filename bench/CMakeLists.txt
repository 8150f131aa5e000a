find_package(benchmark REQUIRED)

# One Google Benchmark binary per area: build/bench/bench_<area>.
function(tandem_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  tandem_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark benchmark::benchmark_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()

if(TARGET tandem_primitives)
  tandem_add_bench(bench_primitives SOURCES primitives/dmp_bench.cpp primitives/learning_bench.cpp primitives/regression_bench.cpp LIBS tandem::primitives)
endif()

if(TARGET tandem_engine)
  tandem_add_bench(bench_engine SOURCES engine/world_bench.cpp engine/fcl_bench.cpp LIBS tandem::robots tandem::engine)
  target_include_directories(bench_engine PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  target_compile_definitions(bench_engine PRIVATE TANDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

if(TARGET tandem_robots)
  tandem_add_bench(bench_robots SOURCES robots/kinematics_bench.cpp LIBS tandem::robots)
  target_compile_definitions(bench_robots PRIVATE TANDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

if(TARGET tandem_tasks)
  tandem_add_bench(bench_tasks SOURCES tasks/tasks_bench.cpp LIBS tandem::tasks)
endif()

add_subdirectory(drivers)
