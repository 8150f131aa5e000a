#pragma once

// Run-time selected AVX2 clones of inner loops (internal to tandem_primitives). A loop written once
// as an always-inline template is instantiated twice: plainly (SSE2, every x86-64) and inside a
// function marked TANDEM_TARGET_AVX2. "avx2" without "fma" lets the compiler use 4-wide registers
// but never contract a multiply and an add, so both instances compute the same bits.

#include "tandem/primitives/simd_path.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define TANDEM_TARGET_AVX2 __attribute__((target("avx2")))
#define TANDEM_HAVE_AVX2_BUILD 1
#else
#define TANDEM_TARGET_AVX2
#define TANDEM_HAVE_AVX2_BUILD 0
#endif
