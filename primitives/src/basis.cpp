#include "tandem/primitives/basis.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <string>
#include <utility>

#include "simd.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {

namespace {

// Kernels with a windowed evaluation drop values below exp(-kCutoff).
constexpr double kCutoff = 50.0;
constexpr int kMaxWindow = 63;

// exp(x): x = n ln2 + r with n = round(x / ln2) (Cody-Waite split of ln2, |r| <= ln2 / 2), e^r by
// its Taylor polynomial of degree 13 (truncation below 1e-17 relative, Estrin's scheme), 2^n built
// in the exponent bits. Rounding to nearest via the 1.5 * 2^52 shift keeps it branch-free and
// vectorizable.
// kClamp = false drops the clamp for callers whose arguments are known to lie in [-708, 708]; the
// result is then the same.
template <bool kClamp = true>
inline double exp_kernel(double x) {
  constexpr double kLog2e = 1.4426950408889634;
  constexpr double kLn2Hi = 6.93147180369123816490e-01;
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kShift = 6755399441055744.0;
  // Written as selects (not std::min/max) so that loops over it if-convert and vectorize.
  if constexpr (kClamp) {
    x = x < -708.0 ? -708.0 : x;  // NaN compares false and passes through
    x = x > 708.0 ? 708.0 : x;
  }
  const double kd = x * kLog2e + kShift;
  const double n = kd - kShift;
  const double r = (x - n * kLn2Hi) - n * kLn2Lo;
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(kd);
  const double scale = std::bit_cast<double>((bits << 52) + (std::uint64_t{1023} << 52));
  // Estrin's scheme: the same polynomial with a dependency depth of 4 instead of 13.
  const double r2 = r * r;
  const double r4 = r2 * r2;
  const double r8 = r4 * r4;
  const double q0 = 1.0 + r;
  const double q1 = 0.5 + r * (1.0 / 6.0);
  const double q2 = 1.0 / 24.0 + r * (1.0 / 120.0);
  const double q3 = 1.0 / 720.0 + r * (1.0 / 5040.0);
  const double q4 = 1.0 / 40320.0 + r * (1.0 / 362880.0);
  const double q5 = 1.0 / 3628800.0 + r * (1.0 / 39916800.0);
  const double q6 = 1.0 / 479001600.0 + r * (1.0 / 6227020800.0);
  const double s0 = q0 + r2 * q1;
  const double s1 = q2 + r2 * q3;
  const double s2 = q4 + r2 * q5;
  const double t0 = s0 + r4 * s1;
  const double t1 = s2 + r4 * q6;
  const double p = t0 + r8 * t1;
  return p * scale;
}

// sin and cos of |d| <= 0.5 by Taylor polynomials (truncation below 1e-16 relative) with
// constant coefficients (multiplications only: no division in the dependency chain).
inline void small_sincos(double d, double& s, double& c) {
  // Estrin's scheme in d^2 (short dependency chains).
  const double d2 = d * d;
  const double d4 = d2 * d2;
  const double d8 = d4 * d4;
  const double s0 = 1.0 - d2 * (1.0 / 6.0);
  const double s1 = 1.0 / 120.0 - d2 * (1.0 / 5040.0);
  const double s2 = 1.0 / 362880.0 - d2 * (1.0 / 39916800.0);
  const double s3 = 1.0 / 6227020800.0;
  s = d * ((s0 + d4 * s1) + d8 * (s2 + d4 * s3));
  const double c0 = 1.0 - d2 * 0.5;
  const double c1 = 1.0 / 24.0 - d2 * (1.0 / 720.0);
  const double c2 = 1.0 / 40320.0 - d2 * (1.0 / 3628800.0);
  const double c3 = 1.0 / 479001600.0 - d2 * (1.0 / 87178291200.0);
  c = (c0 + d4 * c1) + d8 * (c2 + d4 * c3);
}

// Windowed von Mises values: psi_j = exp(h (c cos_o[j] + s sin_o[j] - 1)) for j < padded (the
// tables have one padding entry; psi[width] is then set to 0), returned with their sum. kPadded > 0
// fixes the count at compile time so that the loop unrolls. The arguments lie in [-2h, 0] (up to
// rounding), so kClamp = false is exact for h <= kNoClampWidth. Only additions and multiplications
// in a fixed order: every instruction set computes the same bits.
constexpr double kNoClampWidth = 350.0;

// v[0] + ... + v[N-1] as a balanced tree of additions (fixed order).
template <int N>
[[gnu::always_inline]] inline double pairwise_sum(const double* v) {
  if constexpr (N == 1) {
    return v[0];
  } else {
    return pairwise_sum<N / 2>(v) + pairwise_sum<N - N / 2>(v + N / 2);
  }
}

template <int kPadded, bool kClamp>
[[gnu::always_inline]] inline double window_values(int padded_runtime, int width, double h,
                                                   double c, double s,
                                                   const double* __restrict cos_o,
                                                   const double* __restrict sin_o,
                                                   double* __restrict psi) {
  const int padded = kPadded > 0 ? kPadded : padded_runtime;
  for (int j = 0; j < padded; ++j) {
    psi[j] = exp_kernel<kClamp>(h * (c * cos_o[j] + s * sin_o[j] - 1.0));
  }
  if (padded > width) psi[width] = 0.0;
  if constexpr (kPadded > 0) {
    return pairwise_sum<kPadded>(psi);  // log2 depth: the sum is on the step's critical path
  } else {
    double sum_even = 0.0;
    double sum_odd = 0.0;
    for (int j = 0; j < padded; j += 2) {
      sum_even += psi[j];
      sum_odd += psi[j + 1];
    }
    return sum_even + sum_odd;
  }
}

using WindowKernel = double (*)(int padded, int width, double h, double c, double s,
                                const double* cos_o, const double* sin_o, double* psi);

template <int kPadded, bool kClamp>
double window_portable(int padded, int width, double h, double c, double s, const double* cos_o,
                       const double* sin_o, double* psi) {
  return window_values<kPadded, kClamp>(padded, width, h, c, s, cos_o, sin_o, psi);
}

// The same source compiled for 4-wide AVX2 registers (see simd.hpp): equal bits.
template <int kPadded, bool kClamp>
TANDEM_TARGET_AVX2 double window_avx2(int padded, int width, double h, double c, double s,
                                      const double* cos_o, const double* sin_o, double* psi) {
  return window_values<kPadded, kClamp>(padded, width, h, c, s, cos_o, sin_o, psi);
}

template <int kPadded, bool kAvx2>
WindowKernel window_kernel_for(bool clamp) {
  if constexpr (kAvx2) {
    return clamp ? &window_avx2<kPadded, true> : &window_avx2<kPadded, false>;
  } else {
    return clamp ? &window_portable<kPadded, true> : &window_portable<kPadded, false>;
  }
}

// Kernel for `padded` values (even): an unrolled instance up to 16, the generic loop beyond.
template <bool kAvx2>
WindowKernel select_window_kernel(int padded, bool clamp) {
  switch (padded) {
    case 2:
      return window_kernel_for<2, kAvx2>(clamp);
    case 4:
      return window_kernel_for<4, kAvx2>(clamp);
    case 6:
      return window_kernel_for<6, kAvx2>(clamp);
    case 8:
      return window_kernel_for<8, kAvx2>(clamp);
    case 10:
      return window_kernel_for<10, kAvx2>(clamp);
    case 12:
      return window_kernel_for<12, kAvx2>(clamp);
    case 14:
      return window_kernel_for<14, kAvx2>(clamp);
    case 16:
      return window_kernel_for<16, kAvx2>(clamp);
    default:
      return window_kernel_for<0, kAvx2>(clamp);
  }
}

// Every kernel (no window): Gaussian psi_i = exp(-h_i (x - c_i)^2) or von Mises psi_i =
// exp(h_i (c cos c_i + s sin c_i - 1)), returned with their sum (four partial sums in a fixed
// order). Arguments are unbounded here (any phase), so exp keeps its clamp.
template <bool kGaussian>
[[gnu::always_inline]] inline double dense_values(Eigen::Index n, double phase, double c, double s,
                                                  const double* __restrict centres,
                                                  const double* __restrict widths,
                                                  const double* __restrict cos_c,
                                                  const double* __restrict sin_c,
                                                  double* __restrict psi) {
  for (Eigen::Index i = 0; i < n; ++i) {
    double argument;
    if constexpr (kGaussian) {
      const double d = phase - centres[i];
      argument = -widths[i] * (d * d);
    } else {
      argument = widths[i] * (c * cos_c[i] + s * sin_c[i] - 1.0);
    }
    psi[i] = exp_kernel(argument);
  }
  double partial[4] = {0.0, 0.0, 0.0, 0.0};
  Eigen::Index i = 0;
  for (; i + 4 <= n; i += 4) {
    for (int k = 0; k < 4; ++k) partial[k] += psi[i + k];
  }
  for (int k = 0; i < n; ++i, ++k) partial[k] += psi[i];
  return (partial[0] + partial[1]) + (partial[2] + partial[3]);
}

using DenseKernel = double (*)(Eigen::Index n, double phase, double c, double s,
                               const double* centres, const double* widths, const double* cos_c,
                               const double* sin_c, double* psi);

template <bool kGaussian>
double dense_portable(Eigen::Index n, double phase, double c, double s, const double* centres,
                      const double* widths, const double* cos_c, const double* sin_c, double* psi) {
  return dense_values<kGaussian>(n, phase, c, s, centres, widths, cos_c, sin_c, psi);
}

template <bool kGaussian>
TANDEM_TARGET_AVX2 double dense_avx2(Eigen::Index n, double phase, double c, double s,
                                     const double* centres, const double* widths,
                                     const double* cos_c, const double* sin_c, double* psi) {
  return dense_values<kGaussian>(n, phase, c, s, centres, widths, cos_c, sin_c, psi);
}

void check_count_and_overlap(const char* where, int kernels, double overlap) {
  if (kernels < 2) {
    throw InputError(std::string(where) + ": kernels must be >= 2, got " + std::to_string(kernels));
  }
  if (!(overlap > 0.0 && overlap < 1.0)) {
    throw InputError(std::string(where) + ": overlap must be in (0, 1), got " +
                     std::to_string(overlap));
  }
}

}  // namespace

const char* kernel_name(Kernel kernel) {
  switch (kernel) {
    case Kernel::kGaussian:
      return "gaussian";
    case Kernel::kVonMises:
      return "von_mises";
  }
  return "unknown";
}

Kernel parse_kernel(const char* name, const char* where) {
  if (std::strcmp(name, "gaussian") == 0) return Kernel::kGaussian;
  if (std::strcmp(name, "von_mises") == 0) return Kernel::kVonMises;
  throw InputError(std::string(where) + ": kernel must be 'gaussian' or 'von_mises', got '" + name +
                   "'");
}

BasisActivation::BasisActivation(int kernels)
    : psi(Eigen::VectorXd::Zero(kernels)),
      normalized(Eigen::VectorXd::Zero(kernels)),
      support_size(kernels),
      support_normalized(Eigen::VectorXd::Zero(kernels)),
      support_psi(Eigen::VectorXd::Zero(kernels)) {}

Basis::Basis(Kernel kernel, Eigen::VectorXd centres, Eigen::VectorXd widths)
    : kernel_(kernel), centres_(std::move(centres)), widths_(std::move(widths)) {
  if (centres_.size() < 2) {
    throw InputError("Basis: kernels must be >= 2, got " + std::to_string(centres_.size()));
  }
  if (widths_.size() != centres_.size()) {
    throw InputError("Basis: widths must have one entry per centre (" +
                     std::to_string(centres_.size()) + "), got " + std::to_string(widths_.size()));
  }
  for (Eigen::Index i = 0; i < widths_.size(); ++i) {
    if (!(widths_[i] > 0.0) || !std::isfinite(widths_[i])) {
      throw InputError("Basis: width " + std::to_string(i) + " must be finite and > 0, got " +
                       std::to_string(widths_[i]));
    }
    if (!std::isfinite(centres_[i])) {
      throw InputError("Basis: centre " + std::to_string(i) + " must be finite");
    }
  }
  if (kernel_ == Kernel::kVonMises) {
    cos_centres_ = centres_.array().cos();
    sin_centres_ = centres_.array().sin();
    const Eigen::Index n = centres_.size();
    const double spacing = 2.0 * std::numbers::pi / static_cast<double>(n);
    bool uniform = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      uniform = uniform && std::abs(centres_[i] - centres_[0] - spacing * i) <= 1e-12 &&
                widths_[i] == widths_[0];
    }
    const double h = widths_[0];
    // Smallest m whose excluded kernels, at least (m + 0.5) spacings away, are below e^-cutoff.
    int m = 0;
    while (m < kMaxWindow / 2 - 1 && (m + 0.5) * spacing < std::numbers::pi &&
           h * (1.0 - std::cos((m + 0.5) * spacing)) < kCutoff) {
      ++m;
    }
    if (uniform && spacing <= 1.0 && 2 * m + 1 < n &&
        h * (1.0 - std::cos((m + 0.5) * spacing)) >= kCutoff) {
      window_half_ = m;
      spacing_rad_ = spacing;
      inv_spacing_ = 1.0 / spacing;
      cos_offsets_.resize(2 * m + 2);  // one padding entry, see evaluate()
      sin_offsets_.resize(2 * m + 2);
      for (int o = -m; o <= m + 1; ++o) {
        cos_offsets_[o + m] = std::cos(o * spacing);
        sin_offsets_[o + m] = std::sin(o * spacing);
      }
    }
  }
  set_simd_path(default_simd_path());
}

void Basis::set_simd_path(SimdPath path) {
  if (!simd_path_supported(path)) {
    throw InputError(std::string("Basis::set_simd_path: this CPU or build cannot run '") +
                     simd_path_name(path) + "'");
  }
  simd_path_ = path;
  const bool gaussian = kernel_ == Kernel::kGaussian;
  if (path == SimdPath::kAvx2) {
    dense_kernel_ = gaussian ? &dense_avx2<true> : &dense_avx2<false>;
  } else {
    dense_kernel_ = gaussian ? &dense_portable<true> : &dense_portable<false>;
  }
  if (window_half_ < 0) return;
  const int padded = (2 * window_half_ + 2) & ~1;
  const bool clamp = !(widths_[0] <= kNoClampWidth);
  window_kernel_ = path == SimdPath::kAvx2 ? select_window_kernel<true>(padded, clamp)
                                           : select_window_kernel<false>(padded, clamp);
}

double fast_exp(double x) { return exp_kernel(x); }

void fast_exp_inplace(double* v, Eigen::Index n) {
  for (Eigen::Index i = 0; i < n; ++i) v[i] = exp_kernel(v[i]);
}

Basis Basis::von_mises(int kernels, double overlap) {
  check_count_and_overlap("Basis::von_mises", kernels, overlap);
  const double n = static_cast<double>(kernels);
  Eigen::VectorXd centres(kernels);
  for (int i = 0; i < kernels; ++i) centres[i] = 2.0 * std::numbers::pi * i / n;
  const double h = -std::log(overlap) / (1.0 - std::cos(std::numbers::pi / n));
  return Basis(Kernel::kVonMises, std::move(centres), Eigen::VectorXd::Constant(kernels, h));
}

Basis Basis::gaussian(int kernels, double alpha_x, double overlap) {
  check_count_and_overlap("Basis::gaussian", kernels, overlap);
  if (!(alpha_x > 0.0)) {
    throw InputError("Basis::gaussian: alpha_x must be > 0, got " + std::to_string(alpha_x));
  }
  Eigen::VectorXd centres(kernels);
  for (int i = 0; i < kernels; ++i) {
    centres[i] = std::exp(-alpha_x * i / static_cast<double>(kernels - 1));
  }
  Eigen::VectorXd widths(kernels);
  for (int i = 0; i + 1 < kernels; ++i) {
    const double half = 0.5 * (centres[i] - centres[i + 1]);
    widths[i] = -std::log(overlap) / (half * half);
  }
  widths[kernels - 1] = widths[kernels - 2];
  return Basis(Kernel::kGaussian, std::move(centres), std::move(widths));
}

void Basis::evaluate(double phase, BasisActivation& out) const { evaluate_impl(phase, out, true); }

void Basis::evaluate_support(double phase, BasisActivation& out) const {
  evaluate_impl(phase, out, false);
}

void Basis::evaluate_impl(double phase, BasisActivation& out, bool dense) const {
  assert(out.psi.size() == centres_.size() && out.normalized.size() == centres_.size());
  const Eigen::Index n = centres_.size();
  double* psi = out.psi.data();
  // The windowed path needs a finite phase within 2^50 spacings (rounding by the shift trick);
  // anything else (NaN, inf, huge) takes the generic path, whose result is then NaN or exact.
  if (window_half_ >= 0 && std::abs((phase - centres_[0]) * inv_spacing_) < 1e15) {
    // Nearest centre k (unwrapped), offset d = phi - c_k in [-spacing / 2, spacing / 2].
    // Round to nearest by the 1.5 * 2^52 shift (std::floor is a library call without SSE4.1).
    constexpr double kRound = 6755399441055744.0;
    const double u = (phase - centres_[0]) * inv_spacing_;
    const double k = (u + kRound) - kRound;
    const double d = (phase - centres_[0]) - k * spacing_rad_;
    double s = 0.0;
    double c = 0.0;
    small_sincos(d, s, c);
    const int m = window_half_;
    const int width = 2 * m + 1;
    const double h = widths_[0];
    const int padded = (width + 1) & ~1;
    // Straight into support_psi: it has kernels() >= padded entries (width < kernels()).
    double* values = out.support_psi.data();
    const double sum =
        window_kernel_(padded, width, h, c, s, cos_offsets_.data(), sin_offsets_.data(), values);
    const double inv = sum > 0.0 ? 1.0 / sum : 0.0;
    double* window = out.support_normalized.data();
    for (int j = 0; j < width; ++j) window[j] = values[j] * inv;
    double* normalized = out.normalized.data();
    // First kernel of the window; phases of a running DMP are wrapped to [0, 2 pi), so the
    // remainder (an integer division, long latency) is needed only for other phases.
    Eigen::Index first = static_cast<Eigen::Index>(k) - m;
    if (first < 0 && first >= -n) {
      first += n;
    } else if (first < 0 || first >= n) {
      first %= n;
      if (first < 0) first += n;
    }
    if (dense) {
      out.psi.setZero();
      out.normalized.setZero();
      const Eigen::Index head = std::min<Eigen::Index>(width, n - first);
      for (Eigen::Index j = 0; j < head; ++j) {
        psi[first + j] = values[j];
        normalized[first + j] = window[j];
      }
      for (Eigen::Index j = head; j < width; ++j) {
        psi[j - head] = values[j];
        normalized[j - head] = window[j];
      }
    }
    out.sum = sum;
    out.support_begin = first;
    out.support_size = width;
  } else {
    double c = 0.0;
    double s = 0.0;
    if (kernel_ == Kernel::kVonMises) {
      c = std::cos(phase);
      s = std::sin(phase);
    }
    // Straight into the support (all kernels); the dense arrays are copies of it.
    double* values = out.support_psi.data();
    out.sum = dense_kernel_(n, phase, c, s, centres_.data(), widths_.data(), cos_centres_.data(),
                            sin_centres_.data(), values);
    out.support_begin = 0;
    out.support_size = n;
    const double inv = out.sum > 0.0 ? 1.0 / out.sum : 0.0;
    out.support_normalized = out.support_psi * inv;
    if (dense) {
      out.psi = out.support_psi;
      out.normalized = out.support_normalized;
    }
  }
}

Eigen::MatrixXd Basis::activation_matrix(const Eigen::Ref<const Eigen::VectorXd>& phases,
                                         bool normalized) const {
  Eigen::MatrixXd a(phases.size(), kernels());
  BasisActivation act(kernels());
  for (Eigen::Index t = 0; t < phases.size(); ++t) {
    evaluate(phases[t], act);
    a.row(t) = normalized ? act.normalized.transpose() : act.psi.transpose();
  }
  return a;
}

}  // namespace tandem
