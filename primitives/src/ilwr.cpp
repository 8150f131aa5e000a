#include "tandem/primitives/ilwr.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "messages.hpp"
#include "simd.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {

namespace {

using detail::throw_size;

// Eq 8, P - P^2 r^2 / (lambda / psi + P r^2) all over lambda, simplifies exactly to
// P / (lambda + P r^2 psi): no division by psi = 0 far from the kernel centre, no cancellation.
// Then eq 7 with the gain psi_i P_i r computed once for all DOFs, and the error of eq 9
// (f_targ - w r, kGivenError = false) or the given one. Column-major weights: DOFs outside.
template <bool kGivenError>
[[gnu::always_inline]] inline void ilwr_step(Eigen::Index n, Eigen::Index dofs, double lambda,
                                             double p_floor, double regressor,
                                             const double* __restrict activations,
                                             const double* __restrict values, double* __restrict p,
                                             double* __restrict gain, double* __restrict weights) {
  const double r2 = regressor * regressor;
  for (Eigen::Index i = 0; i < n; ++i) {
    p[i] = std::max(p[i] / (lambda + r2 * p[i] * activations[i]), p_floor);
  }
  for (Eigen::Index i = 0; i < n; ++i) gain[i] = activations[i] * p[i] * regressor;
  for (Eigen::Index d = 0; d < dofs; ++d) {
    const double v = values[d];
    double* __restrict w = weights + d * n;
    if constexpr (kGivenError) {
      for (Eigen::Index i = 0; i < n; ++i) w[i] += gain[i] * v;
    } else {
      for (Eigen::Index i = 0; i < n; ++i) w[i] += gain[i] * (v - w[i] * regressor);
    }
  }
}

template <bool kGivenError>
void ilwr_step_portable(Eigen::Index n, Eigen::Index dofs, double lambda, double p_floor,
                        double regressor, const double* activations, const double* values,
                        double* p, double* gain, double* weights) {
  ilwr_step<kGivenError>(n, dofs, lambda, p_floor, regressor, activations, values, p, gain,
                         weights);
}

template <bool kGivenError>
TANDEM_TARGET_AVX2 void ilwr_step_avx2(Eigen::Index n, Eigen::Index dofs, double lambda,
                                       double p_floor, double regressor, const double* activations,
                                       const double* values, double* p, double* gain,
                                       double* weights) {
  ilwr_step<kGivenError>(n, dofs, lambda, p_floor, regressor, activations, values, p, gain,
                         weights);
}

}  // namespace

void IlwrParams::validate() const {
  if (!(forgetting > 0.0 && forgetting <= 1.0)) {
    throw InputError("IlwrParams: 'forgetting' must be in (0, 1], got " +
                     format_double(forgetting));
  }
  if (!(initial_p > 0.0) || !std::isfinite(initial_p)) {
    throw InputError("IlwrParams: 'initial_p' must be finite and > 0, got " +
                     format_double(initial_p));
  }
  if (!(p_floor >= 0.0) || !std::isfinite(p_floor)) {
    throw InputError("IlwrParams: 'p_floor' must be finite and >= 0, got " +
                     format_double(p_floor));
  }
}

Ilwr::Ilwr(int kernels, int dofs, IlwrParams params) : params_(params) {
  params_.validate();
  if (kernels <= 0) {
    throw InputError("Ilwr: 'kernels' must be > 0, got " + std::to_string(kernels));
  }
  if (dofs <= 0) {
    throw InputError("Ilwr: 'dofs' must be > 0, got " + std::to_string(dofs));
  }
  weights_ = Eigen::MatrixXd::Zero(kernels, dofs);
  p_ = Eigen::VectorXd::Constant(kernels, params_.initial_p);
  gain_ = Eigen::VectorXd::Zero(kernels);
}

void Ilwr::update(const Eigen::Ref<const Eigen::VectorXd>& activations, double regressor,
                  const Eigen::Ref<const Eigen::VectorXd>& targets) {
  if (activations.size() != p_.size()) {
    throw_size("Ilwr::update", "activations", p_.size(), activations.size());
  }
  if (targets.size() != weights_.cols()) {
    throw_size("Ilwr::update", "targets", weights_.cols(), targets.size());
  }
  run<false>(activations, regressor, targets);
}

void Ilwr::update_with_error(const Eigen::Ref<const Eigen::VectorXd>& activations, double regressor,
                             const Eigen::Ref<const Eigen::VectorXd>& errors) {
  if (activations.size() != p_.size()) {
    throw_size("Ilwr::update_with_error", "activations", p_.size(), activations.size());
  }
  if (errors.size() != weights_.cols()) {
    throw_size("Ilwr::update_with_error", "errors", weights_.cols(), errors.size());
  }
  run<true>(activations, regressor, errors);
}

template <bool kGivenError>
void Ilwr::run(const Eigen::Ref<const Eigen::VectorXd>& activations, double regressor,
               const Eigen::Ref<const Eigen::VectorXd>& values) {
  const auto step = simd_path_ == SimdPath::kAvx2 ? &ilwr_step_avx2<kGivenError>
                                                  : &ilwr_step_portable<kGivenError>;
  step(p_.size(), weights_.cols(), params_.forgetting, params_.p_floor, regressor,
       activations.data(), values.data(), p_.data(), gain_.data(), weights_.data());
}

void Ilwr::set_simd_path(SimdPath path) {
  if (!simd_path_supported(path)) {
    throw InputError(std::string("Ilwr::set_simd_path: this CPU or build cannot run '") +
                     simd_path_name(path) + "'");
  }
  simd_path_ = path;
}

void Ilwr::reset() {
  weights_.setZero();
  p_.setConstant(params_.initial_p);
}

void Ilwr::reset_p(double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InputError("Ilwr::reset_p: value must be finite and > 0, got " + format_double(value));
  }
  p_.setConstant(value);
}

}  // namespace tandem
