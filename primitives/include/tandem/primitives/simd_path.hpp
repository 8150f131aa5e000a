#pragma once

namespace tandem {

/// Instruction set of the vectorized inner loops (basis windows, DMP forcing and Euler steps,
/// ILWR updates). Both paths run the same additions, multiplications and divisions in the same
/// order (no fused multiply-add), so they give identical bits: the choice changes speed only, and a
/// run is byte-identical on CPUs with and without AVX2. kAvx2 does four doubles per instruction
/// instead of two.
enum class SimdPath { kPortable, kAvx2 };

/// Whether this build and CPU can run `path` (kPortable always; kAvx2 on x86-64 CPUs with AVX2).
bool simd_path_supported(SimdPath path);

/// The path objects use unless told otherwise: kAvx2 where supported, else kPortable.
SimdPath default_simd_path();

/// "portable" or "avx2".
const char* simd_path_name(SimdPath path);

}  // namespace tandem
