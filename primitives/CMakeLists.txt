add_library(tandem_primitives STATIC
  src/basis.cpp
  src/simd_path.cpp
  src/batch_lwr.cpp
  src/dmp_integrator.cpp
  src/periodic_dmp.cpp
  src/discrete_dmp.cpp
  src/dmp_fit.cpp
  src/orientation_dmp.cpp
  src/ilwr.cpp
  src/rls.cpp
  src/afo.cpp
  src/frequency.cpp
  src/gpr.cpp
  src/coupling.cpp
  src/ilc.cpp
  src/repetitive_control.cpp
  src/recursive_learning.cpp
  src/coaching.cpp
  src/force_adaptation.cpp
)
add_library(tandem::primitives ALIAS tandem_primitives)
target_include_directories(tandem_primitives PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tandem_primitives PUBLIC tandem::core Eigen3::Eigen)
tandem_target_defaults(tandem_primitives)
# Lets GCC if-convert the clamp of fast_exp() into vector selects so its loops vectorize. It
# changes no computed value (trapping math concerns floating-point exception flags only).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/basis.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
endif()
