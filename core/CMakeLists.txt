# The base target below primitives, engine and robots: what every layer uses (bad-input errors,
# the number formatter of messages and traces, checked invariants, run status, small types).
add_library(tandem_core STATIC
  src/format.cpp
  src/check.cpp
  src/status.cpp
)
add_library(tandem::core ALIAS tandem_core)
target_include_directories(tandem_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tandem_core PUBLIC Eigen3::Eigen)
tandem_target_defaults(tandem_core)
