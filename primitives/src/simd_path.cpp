#include "tandem/primitives/simd_path.hpp"

#include "simd.hpp"

namespace tandem {

bool simd_path_supported(SimdPath path) {
  if (path == SimdPath::kPortable) return true;
#if TANDEM_HAVE_AVX2_BUILD
  static const bool has_avx2 = __builtin_cpu_supports("avx2") != 0;
  return has_avx2;
#else
  return false;
#endif
}

SimdPath default_simd_path() {
  return simd_path_supported(SimdPath::kAvx2) ? SimdPath::kAvx2 : SimdPath::kPortable;
}

const char* simd_path_name(SimdPath path) { return path == SimdPath::kAvx2 ? "avx2" : "portable"; }

}  // namespace tandem
