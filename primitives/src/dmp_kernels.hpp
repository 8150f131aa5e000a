#pragma once

// Inner loops shared by the DMP steps. Each loop is instantiated for DOF counts 1..16 so that the
// compiler unrolls and vectorizes it for the exact size; other counts use the generic loop.

#include <Eigen/Core>

#include "simd.hpp"
#include "tandem/primitives/basis.hpp"

namespace tandem::detail {

// f_d = scale / sum * sum_j w(d, begin + j) psi_j over the activation's support (weights
// D x 2N). Using raw psi keeps the division by the sum off the dot products' critical path.
template <int kDofs>
[[gnu::always_inline]] inline void forcing_loop(Eigen::Index dofs_runtime,
                                                const double* weights_doubled,
                                                const BasisActivation& activation, double scale,
                                                double* f) {
  const Eigen::Index dofs = kDofs > 0 ? kDofs : dofs_runtime;
  const Eigen::Index width = activation.support_size;
  const double* a = activation.support_psi.data();
  const double* base = weights_doubled + activation.support_begin * dofs;
  double acc[kDofs > 0 ? kDofs : 1];
  double* __restrict out = kDofs > 0 ? acc : f;
  for (Eigen::Index d = 0; d < dofs; ++d) out[d] = 0.0;
  Eigen::Index j = 0;
  for (; j + 1 < width; j += 2) {  // two kernels per pass over the DOFs
    const double a0 = a[j];
    const double a1 = a[j + 1];
    const double* __restrict w0 = base + j * dofs;
    const double* __restrict w1 = w0 + dofs;
    for (Eigen::Index d = 0; d < dofs; ++d) out[d] += w0[d] * a0 + w1[d] * a1;
  }
  if (j < width) {
    const double a0 = a[j];
    const double* __restrict w0 = base + j * dofs;
    for (Eigen::Index d = 0; d < dofs; ++d) out[d] += w0[d] * a0;
  }
  const double k = activation.sum > 0.0 ? scale / activation.sum : 0.0;
  for (Eigen::Index d = 0; d < dofs; ++d) f[d] = k * out[d];
}

// Semi-implicit Euler on (y, z) with step h (= dt Omega or dt / tau); c, a may be null.
template <int kDofs>
[[gnu::always_inline]] inline void euler_loop(Eigen::Index dofs_runtime, double h, double alpha_z,
                                              double beta_z, const double* __restrict g,
                                              const double* __restrict f,
                                              const double* __restrict c,
                                              const double* __restrict a, double* __restrict y,
                                              double* __restrict z) {
  const Eigen::Index dofs = kDofs > 0 ? kDofs : dofs_runtime;
  if (c == nullptr) {
    for (Eigen::Index d = 0; d < dofs; ++d) {
      z[d] += h * (alpha_z * (beta_z * (g[d] - y[d]) - z[d]) + f[d]);
      y[d] += h * z[d];
    }
  } else {
    for (Eigen::Index d = 0; d < dofs; ++d) {
      z[d] += h * (alpha_z * (beta_z * (g[d] - y[d]) - z[d]) + f[d] + a[d]);
      y[d] += h * (z[d] + c[d]);
    }
  }
}

// The same loops compiled for AVX2 (SimdPath::kAvx2, see simd.hpp): equal bits.
template <int kDofs>
TANDEM_TARGET_AVX2 void forcing_loop_avx2(Eigen::Index dofs_runtime, const double* weights_doubled,
                                          const BasisActivation& activation, double scale,
                                          double* f) {
  forcing_loop<kDofs>(dofs_runtime, weights_doubled, activation, scale, f);
}

template <int kDofs>
TANDEM_TARGET_AVX2 void euler_loop_avx2(Eigen::Index dofs_runtime, double h, double alpha_z,
                                        double beta_z, const double* g, const double* f,
                                        const double* c, const double* a, double* y, double* z) {
  euler_loop<kDofs>(dofs_runtime, h, alpha_z, beta_z, g, f, c, a, y, z);
}

// Calls body.template operator()<k>() with k = dofs for 1..16, else k = 0 (generic).
template <typename Body>
void dispatch_dofs(Eigen::Index dofs, Body&& body) {
  switch (dofs) {
    case 1:
      return body.template operator()<1>();
    case 2:
      return body.template operator()<2>();
    case 3:
      return body.template operator()<3>();
    case 4:
      return body.template operator()<4>();
    case 5:
      return body.template operator()<5>();
    case 6:
      return body.template operator()<6>();
    case 7:
      return body.template operator()<7>();
    case 8:
      return body.template operator()<8>();
    case 9:
      return body.template operator()<9>();
    case 10:
      return body.template operator()<10>();
    case 11:
      return body.template operator()<11>();
    case 12:
      return body.template operator()<12>();
    case 13:
      return body.template operator()<13>();
    case 14:
      return body.template operator()<14>();
    case 15:
      return body.template operator()<15>();
    case 16:
      return body.template operator()<16>();
    default:
      return body.template operator()<0>();
  }
}

// Semi-implicit Euler step of a DMP on the given path (dispatches on the DOF count).
inline void euler_step(SimdPath path, Eigen::Index dofs, double h, double alpha_z, double beta_z,
                       const double* g, const double* f, const double* c, const double* a,
                       double* y, double* z) {
  if (path == SimdPath::kAvx2) {
    dispatch_dofs(dofs, [&]<int kDofs>() {
      euler_loop_avx2<kDofs>(dofs, h, alpha_z, beta_z, g, f, c, a, y, z);
    });
  } else {
    dispatch_dofs(
        dofs, [&]<int kDofs>() { euler_loop<kDofs>(dofs, h, alpha_z, beta_z, g, f, c, a, y, z); });
  }
}

}  // namespace tandem::detail
