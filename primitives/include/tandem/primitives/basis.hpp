#pragma once

#include <Eigen/Core>

#include "tandem/primitives/simd_path.hpp"

namespace tandem {

/// Kernel family of a basis.
enum class Kernel {
  kGaussian,  ///< Psi_i(x) = exp(-h_i (x - c_i)^2), discrete DMPs (P3 eq 5).
  kVonMises,  ///< Gamma_i(phi) = exp(h_i (cos(phi - c_i) - 1)), periodic DMPs (P1 eq 4, P3 eq 7).
};

/// Lower-case name of a kernel ("gaussian", "von_mises"), for files and the command line.
const char* kernel_name(Kernel kernel);

/// Parses a kernel name written by kernel_name(); throws InputError naming `where`, the accepted
/// names and what came.
Kernel parse_kernel(const char* name, const char* where);

/// Activations of all kernels of a basis at one phase. Computed once per phase and shared by every
/// DOF driven by that phase (and by learners: ILWR, RLS, RRILC read `psi` or `normalized`).
struct BasisActivation {
  BasisActivation() = default;
  /// Buffers for `kernels` kernels, zero-initialized.
  explicit BasisActivation(int kernels);

  Eigen::VectorXd psi;         ///< raw kernel values Psi_i (dimensionless, in [0, 1]).
  Eigen::VectorXd normalized;  ///< psi / sum(psi); sums to 1 (all zero if every psi underflows).
  double sum = 0.0;            ///< sum of psi.
  /// Support: psi is exactly 0 outside kernels support_begin, support_begin + 1, ...,
  /// support_begin + support_size - 1 (indices modulo the kernel count). Consumers may skip the
  /// rest; evaluate() sets it (the whole basis unless the evaluation is windowed).
  Eigen::Index support_begin = 0;
  Eigen::Index support_size = 0;
  /// normalized[(support_begin + j) % N] for j < support_size, contiguous (size N).
  Eigen::VectorXd support_normalized;
  /// psi[(support_begin + j) % N] for j < support_size, contiguous (size N).
  Eigen::VectorXd support_psi;
};

/// An immutable set of N kernels: family, centres c_i and widths h_i.
///
/// Stable API (used by the regression and learning modules): evaluate(), activation_matrix(),
/// kernels(), kernel(), centres(), widths().
class Basis {
 public:
  /// Kernels with explicit centres and widths (same size >= 2, widths > 0, finite). For kVonMises
  /// centres are angles in rad; for kGaussian they are phase values. Throws InputError.
  Basis(Kernel kernel, Eigen::VectorXd centres, Eigen::VectorXd widths);

  /// `kernels` von Mises kernels with centres c_i = 2 pi i / N, i = 0..N-1, and one width h chosen
  /// so that neighbouring kernels cross at the value `overlap` (0 < overlap < 1):
  /// h = -ln(overlap) / (1 - cos(pi / N)).
  static Basis von_mises(int kernels, double overlap);

  /// `kernels` Gaussian kernels for the discrete phase x(t) = exp(-alpha_x t / tau): centres
  /// equally spaced in time, c_i = exp(-alpha_x i / (N - 1)), widths h_i = -ln(overlap) / (d_i /
  /// 2)^2 with d_i the distance to the next centre (the last kernel takes the previous width), so
  /// that neighbours cross at `overlap`.
  static Basis gaussian(int kernels, double alpha_x, double overlap);

  Kernel kernel() const { return kernel_; }
  int kernels() const { return static_cast<int>(centres_.size()); }
  const Eigen::VectorXd& centres() const { return centres_; }
  const Eigen::VectorXd& widths() const { return widths_; }

  /// Writes the activations at `phase` (rad for kVonMises, x for kGaussian) into `out`, which must
  /// have been built with kernels() entries. Does not allocate.
  ///
  /// Von Mises kernels use one sin/cos pair and the angle addition
  /// cos(phi - c_i) = cos(phi) cos(c_i) + sin(phi) sin(c_i) with tabulated cos(c_i), sin(c_i).
  /// With equally spaced centres and one width (Basis::von_mises) only the kernels within reach
  /// of phi are evaluated: a kernel whose value is below exp(-50) = 2e-22 (the largest is at least
  /// `overlap`, so it changes normalized activations by less than 1e-20) is set to exactly 0.
  /// Exponentials use a vectorizable exp accurate to a few ulp (see fast_exp()).
  void evaluate(double phase, BasisActivation& out) const;

  /// As evaluate(), but where the evaluation is windowed only `sum` and the support fields
  /// (support_begin, support_size, support_normalized, support_psi) are written; the dense `psi`
  /// and `normalized` keep whatever they held. For consumers that read the support only, such as
  /// a DMP's forcing term. Does not allocate.
  void evaluate_support(double phase, BasisActivation& out) const;

  /// Instruction set of the windowed evaluation: default_simd_path() at construction.
  SimdPath simd_path() const { return simd_path_; }
  /// Selects a path (for comparisons and diagnostics; the bits are the same); throws InputError if
  /// !simd_path_supported(path).
  void set_simd_path(SimdPath path);

  /// Activation matrix T x N for T phases: raw psi, or normalized rows if `normalized`.
  Eigen::MatrixXd activation_matrix(const Eigen::Ref<const Eigen::VectorXd>& phases,
                                    bool normalized) const;

 private:
  void evaluate_impl(double phase, BasisActivation& out, bool dense) const;

  Kernel kernel_;
  Eigen::VectorXd centres_;
  Eigen::VectorXd widths_;
  Eigen::ArrayXd cos_centres_;  // von Mises only
  Eigen::ArrayXd sin_centres_;  // von Mises only
  // Windowed von Mises evaluation (equal spacing and width): kernels i0 - m .. i0 + m around the
  // nearest centre i0, with cos/sin of the offsets o * spacing, o = -m..m.
  int window_half_ = -1;  // m; -1 = evaluate every kernel
  double spacing_rad_ = 0.0;
  double inv_spacing_ = 0.0;
  Eigen::ArrayXd cos_offsets_;
  Eigen::ArrayXd sin_offsets_;
  SimdPath simd_path_ = SimdPath::kPortable;
  // Values and sum of the window for the chosen path (see basis.cpp).
  double (*window_kernel_)(int padded, int width, double h, double c, double s, const double* cos_o,
                           const double* sin_o, double* psi) = nullptr;
  // Values and sum of every kernel, for the chosen path and kernel family.
  double (*dense_kernel_)(Eigen::Index n, double phase, double c, double s, const double* centres,
                          const double* widths, const double* cos_c, const double* sin_c,
                          double* psi) = nullptr;
};

/// exp(x) for |x| <= 708 (clamped beyond; NaN stays NaN), within a few ulp of std::exp; written
/// so that a loop over it vectorizes (no table, no branch). Exposed for tests and learners.
double fast_exp(double x);

/// v[i] = fast_exp(v[i]) for i in [0, n).
void fast_exp_inplace(double* v, Eigen::Index n);

}  // namespace tandem
