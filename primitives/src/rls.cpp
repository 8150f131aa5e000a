#include "tandem/primitives/rls.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include "messages.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {

using detail::throw_size;

void RlsParams::validate() const {
  if (!(forgetting > 0.0 && forgetting <= 1.0)) {
    throw InputError("RlsParams: 'forgetting' must be in (0, 1], got " + format_double(forgetting));
  }
  if (!(initial_covariance > 0.0) || !std::isfinite(initial_covariance)) {
    throw InputError("RlsParams: 'initial_covariance' must be finite and > 0, got " +
                     format_double(initial_covariance));
  }
}

Rls::Rls(int features, int outputs, RlsParams params) : params_(params) {
  params_.validate();
  if (features <= 0) {
    throw InputError("Rls: 'features' must be > 0, got " + std::to_string(features));
  }
  if (outputs <= 0) {
    throw InputError("Rls: 'outputs' must be > 0, got " + std::to_string(outputs));
  }
  weights_ = Eigen::MatrixXd::Zero(features, outputs);
  covariance_ = params_.initial_covariance * Eigen::MatrixXd::Identity(features, features);
  p_a_ = Eigen::VectorXd::Zero(features);
  gain_ = Eigen::VectorXd::Zero(features);
  nonzero_ = Eigen::Matrix<Eigen::Index, Eigen::Dynamic, 1>::Zero(features);
}

void Rls::update(const Eigen::Ref<const Eigen::VectorXd>& features,
                 const Eigen::Ref<const Eigen::VectorXd>& targets) {
  if (features.size() != covariance_.rows()) {
    throw_size("Rls::update", "features", covariance_.rows(), features.size());
  }
  if (targets.size() != weights_.cols()) {
    throw_size("Rls::update", "targets", weights_.cols(), targets.size());
  }
  using Pair = Eigen::Array2d;
  using PairMap = Eigen::Map<Pair>;
  using ConstPairMap = Eigen::Map<const Pair>;
  const Eigen::Index n = covariance_.rows();
  const Eigen::Index even = n & ~Eigen::Index{1};
  const double* a = features.data();
  double* P = covariance_.data();
  double* pa = p_a_.data();
  double* k = gain_.data();
  Eigen::Index* nonzero = nonzero_.data();

  // Zero features contribute exactly nothing to P a, a^T P a and W^T a (for finite P, W).
  Eigen::Index count = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    nonzero[count] = j;
    count += a[j] != 0.0 ? 1 : 0;
  }
  // P a, two columns per pass, two rows per packet.
  p_a_.setZero();
  Eigen::Index q = 0;
  for (; q + 2 <= count; q += 2) {
    const double a0 = a[nonzero[q]], a1 = a[nonzero[q + 1]];
    const double* c0 = P + nonzero[q] * n;
    const double* c1 = P + nonzero[q + 1] * n;
    for (Eigen::Index i = 0; i < even; i += 2) {
      PairMap(pa + i) += ConstPairMap(c0 + i) * a0 + ConstPairMap(c1 + i) * a1;
    }
    if (even != n) pa[even] += c0[even] * a0 + c1[even] * a1;
  }
  if (q < count) {
    const double a0 = a[nonzero[q]];
    const double* c0 = P + nonzero[q] * n;
    for (Eigen::Index i = 0; i < even; i += 2) PairMap(pa + i) += ConstPairMap(c0 + i) * a0;
    if (even != n) pa[even] += c0[even] * a0;
  }
  double quadratic = 0.0;  // a^T P a
  for (q = 0; q < count; ++q) quadratic += a[nonzero[q]] * pa[nonzero[q]];
  const double lambda = params_.forgetting;
  const double inv_denominator = 1.0 / (lambda + quadratic);
  gain_ = p_a_ * inv_denominator;
  // w_d <- w_d + k (t_d - w_d^T a), output by output.
  for (Eigen::Index d = 0; d < weights_.cols(); ++d) {
    const double* w = weights_.col(d).data();
    double prediction = 0.0;
    for (q = 0; q < count; ++q) prediction += w[nonzero[q]] * a[nonzero[q]];
    weights_.col(d) += gain_ * (targets[d] - prediction);
  }
  // P <- (P - k (P a)^T) / lambda on the lower triangle, in 2 x 2 blocks; each block of the
  // strictly lower part is also stored transposed into the upper part, so P stays exactly
  // symmetric at half the arithmetic.
  const double inv_lambda = 1.0 / lambda;
  for (Eigen::Index j = 0; j < even; j += 2) {
    double* c0 = P + j * n;
    double* c1 = c0 + n;
    const double pa0 = pa[j], pa1 = pa[j + 1];
    const Pair diagonal = inv_lambda * (ConstPairMap(c0 + j) - ConstPairMap(k + j) * pa0);
    PairMap(c0 + j) = diagonal;
    c1[j] = diagonal[1];
    c1[j + 1] = inv_lambda * (c1[j + 1] - k[j + 1] * pa1);
    for (Eigen::Index i = j + 2; i < even; i += 2) {
      const Pair k_i = ConstPairMap(k + i);
      const Pair x0 = inv_lambda * (ConstPairMap(c0 + i) - k_i * pa0);
      const Pair x1 = inv_lambda * (ConstPairMap(c1 + i) - k_i * pa1);
      PairMap(c0 + i) = x0;
      PairMap(c1 + i) = x1;
      PairMap(P + i * n + j) = Pair(x0[0], x1[0]);
      PairMap(P + (i + 1) * n + j) = Pair(x0[1], x1[1]);
    }
  }
  if (even != n) {  // last row of an odd size, mirrored into the last column
    const Eigen::Index last = even;
    for (Eigen::Index j = 0; j <= last; ++j) {
      const double value = inv_lambda * (P[last + j * n] - k[last] * pa[j]);
      P[last + j * n] = value;
      P[j + last * n] = value;
    }
  }
}

void Rls::predict(const Eigen::Ref<const Eigen::VectorXd>& features,
                  Eigen::Ref<Eigen::VectorXd> out) const {
  if (features.size() != covariance_.rows()) {
    throw_size("Rls::predict", "features", covariance_.rows(), features.size());
  }
  if (out.size() != weights_.cols()) {
    throw_size("Rls::predict", "out", weights_.cols(), out.size());
  }
  out.noalias() = weights_.transpose() * features;
}

void Rls::reset_covariance(double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InputError("Rls::reset_covariance: value must be finite and > 0, got " +
                     format_double(value));
  }
  covariance_.setIdentity();
  covariance_ *= value;
}

void Rls::reset() {
  weights_.setZero();
  reset_covariance(params_.initial_covariance);
}

}  // namespace tandem
