// What an instruction count depends on besides tandem's own code, one "key value" line each:
// the compiler that built this binary, Bullet (headers and library), Eigen, glibc and the SIMD
// path the primitives pick on this CPU. scripts/perf-gate.sh records them with its baseline.
#include <LinearMath/btScalar.h>
#include <gnu/libc-version.h>

#include <Eigen/Core>
#include <cstdio>

#include "tandem/primitives/simd_path.hpp"

int main() {
#if defined(__clang__)
  std::printf("compiler clang %s\n", __clang_version__);
#elif defined(__GNUC__)
  std::printf("compiler gcc %s\n", __VERSION__);
#else
  std::printf("compiler unknown\n");
#endif
  std::printf("bullet %d (library %d)\n", BT_BULLET_VERSION, btGetVersion());
  std::printf("eigen %d.%d.%d\n", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION);
  std::printf("glibc %s\n", gnu_get_libc_version());
  std::printf("simd %s\n", tandem::simd_path_name(tandem::default_simd_path()));
  return 0;
}
