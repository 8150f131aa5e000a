cmake_minimum_required(VERSION 3.22)
project(tandem VERSION 0.1.0 DESCRIPTION "Simulator and benchmark for cooperating robots" LANGUAGES CXX)

option(TANDEM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(TANDEM_BUILD_BENCH "Build the Google Benchmark suites" ON)
option(TANDEM_WERROR "Treat warnings as errors" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(TandemTargets)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# The data folder (robots/ and meshes/) of a build that is not installed: this source tree. The
# installed one is <prefix>/share/tandem, found beside bin/ at run time (tandem/tasks/assets.hpp).
set(TANDEM_BUILD_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# Each folder is one library target; includes point downward only (see DESIGN.md).
# A folder is added once it has code.
foreach(area core primitives engine robots tasks)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

# `cmake --install build --prefix P`: P/bin/tandem (tasks/CMakeLists.txt) and its data in
# P/share/tandem/{robots,meshes}; the robot folders are listed, the code beside them is not data.
install(DIRECTORY meshes/ DESTINATION share/tandem/meshes)
install(DIRECTORY robots/armar3 robots/lwr DESTINATION share/tandem/robots)

if(TANDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TANDEM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
