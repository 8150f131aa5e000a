find_package(tomlplusplus 3 REQUIRED)

add_library(tandem_robots STATIC
  src/robot_model.cpp
  src/robot_data.cpp
  src/kinematics.cpp
  src/gravity.cpp
  src/dynamics.cpp
  src/cartesian_impedance.cpp
  src/ik.cpp
  src/reachability_map.cpp
)
add_library(tandem::robots ALIAS tandem_robots)
target_include_directories(tandem_robots PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tandem_robots
  PUBLIC tandem::core tandem::engine tandem::primitives Eigen3::Eigen
  PRIVATE tomlplusplus::tomlplusplus)
tandem_target_defaults(tandem_robots)
