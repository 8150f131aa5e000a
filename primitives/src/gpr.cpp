#include "tandem/primitives/gpr.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include "messages.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {

namespace {

constexpr const char* kWhere = "GaussianProcessRegression";
constexpr double kMinSignalVariance = 1e-3;
constexpr double kMaxSignalVariance = 1e3;
constexpr double kMaxNoiseVariance = 10.0;
constexpr double kLengthScaleRange = 1e2;  // length scales within [1/100, 100] input std


void check_positive(const char* name, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InputError(std::string("GprParams: '") + name + "' must be finite and > 0, got " +
                     format_double(value));
  }
}

void check_finite(const Eigen::Ref<const Eigen::MatrixXd>& m, const char* name) {
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      if (!std::isfinite(m(i, j))) {
        throw InputError(std::string(kWhere) + ": " + name + "(" + std::to_string(i) + ", " +
                         std::to_string(j) + ") must be finite, got " + format_double(m(i, j)));
      }
    }
  }
}

// Log-space parameter vector (log l_1..log l_q, log sf2, log sn2) and back.
Eigen::VectorXd pack(const GprHyperparameters& h) {
  const Eigen::Index q = h.length_scales.size();
  Eigen::VectorXd theta(q + 2);
  theta.head(q) = h.length_scales.array().log().matrix();
  theta[q] = std::log(h.signal_variance);
  theta[q + 1] = std::log(h.noise_variance);
  return theta;
}

GprHyperparameters unpack(const Eigen::VectorXd& theta) {
  const Eigen::Index q = theta.size() - 2;
  GprHyperparameters h;
  h.length_scales = theta.head(q).array().exp().matrix();
  h.signal_variance = std::exp(theta[q]);
  h.noise_variance = std::exp(theta[q + 1]);
  return h;
}

}  // namespace

void GprParams::validate() const {
  check_positive("initial_length_scale_factor", initial_length_scale_factor);
  check_positive("initial_signal_variance", initial_signal_variance);
  check_positive("initial_noise_variance", initial_noise_variance);
  check_positive("min_noise_variance", min_noise_variance);
  if (max_iterations < 1) {
    throw InputError("GprParams: 'max_iterations' must be >= 1, got " +
                     std::to_string(max_iterations));
  }
  if (starts < 1) {
    throw InputError("GprParams: 'starts' must be >= 1, got " + std::to_string(starts));
  }
}

GaussianProcessRegression::GaussianProcessRegression(
    const Eigen::Ref<const Eigen::MatrixXd>& inputs,
    const Eigen::Ref<const Eigen::MatrixXd>& outputs, GprParams params)
    : params_(params) {
  params_.validate();
  if (inputs.rows() == 0 || inputs.cols() == 0) {
    throw InputError(std::string(kWhere) +
                     ": inputs must have at least one row and one column, got " +
                     std::to_string(inputs.rows()) + " x " + std::to_string(inputs.cols()));
  }
  if (outputs.cols() == 0 || outputs.rows() != inputs.rows()) {
    throw InputError(std::string(kWhere) + ": outputs must have " + std::to_string(inputs.rows()) +
                     " rows (one per input row) and at least one column, got " +
                     std::to_string(outputs.rows()) + " x " + std::to_string(outputs.cols()));
  }
  check_finite(inputs, "inputs");
  check_finite(outputs, "outputs");
  inputs_ = inputs;
  const double n = static_cast<double>(inputs.rows());

  out_mean_ = outputs.colwise().mean();
  out_scale_ = ((outputs.rowwise() - out_mean_).colwise().squaredNorm() / n).cwiseSqrt();
  for (Eigen::Index j = 0; j < out_scale_.size(); ++j) {
    if (!(out_scale_[j] > 0.0)) out_scale_[j] = 1.0;
  }
  targets_ = (outputs.rowwise() - out_mean_).array().rowwise() / out_scale_.array();

  const Eigen::RowVectorXd in_mean = inputs.colwise().mean();
  input_scale_ = ((inputs.rowwise() - in_mean).colwise().squaredNorm() / n).cwiseSqrt().transpose();
  for (Eigen::Index d = 0; d < input_scale_.size(); ++d) {
    if (!(input_scale_[d] > 0.0)) input_scale_[d] = 1.0;
  }

  initial_.length_scales =
      params_.initial_length_scale_factor *
      (params_.ard ? input_scale_ : Eigen::VectorXd::Constant(1, input_scale_.mean()));
  initial_.signal_variance = params_.initial_signal_variance;
  initial_.noise_variance = std::max(params_.initial_noise_variance, params_.min_noise_variance);

  hyper_ = initial_;
  if (params_.optimize) {
    double best = -std::numeric_limits<double>::infinity();
    double factor = 1.0;
    for (int s = 0; s < params_.starts; ++s) {
      // Starts: length scales times 1, 1/3, 3, 1/9, 9, ...
      if (s > 0) factor = (s % 2 == 1) ? std::pow(3.0, -(s + 1) / 2) : std::pow(3.0, s / 2);
      GprHyperparameters start = initial_;
      start.length_scales *= factor;
      const GprHyperparameters candidate = optimize(start);
      const double value = log_marginal_likelihood(candidate);
      if (value > best) {
        best = value;
        hyper_ = candidate;
      }
    }
  }

  Eigen::MatrixXd k = signal_covariance(hyper_);
  k.diagonal().array() += hyper_.noise_variance;
  llt_.compute(k);
  if (llt_.info() != Eigen::Success) {
    throw InputError(std::string(kWhere) +
                     ": the training covariance is not positive definite; expected distinct "
                     "inputs or a larger 'min_noise_variance', got " +
                     format_double(hyper_.noise_variance));
  }
  alpha_ = llt_.solve(targets_);
  log_marginal_likelihood_ = log_marginal_likelihood(hyper_);
}

double GaussianProcessRegression::kernel(const Eigen::Ref<const Eigen::VectorXd>& a,
                                         const Eigen::Ref<const Eigen::VectorXd>& b,
                                         const GprHyperparameters& hyper) const {
  double r2 = 0.0;
  const bool shared = hyper.length_scales.size() == 1;
  for (Eigen::Index d = 0; d < a.size(); ++d) {
    const double l = shared ? hyper.length_scales[0] : hyper.length_scales[d];
    const double u = (a[d] - b[d]) / l;
    r2 += u * u;
  }
  return hyper.signal_variance * std::exp(-0.5 * r2);
}

Eigen::MatrixXd GaussianProcessRegression::signal_covariance(
    const GprHyperparameters& hyper) const {
  const Eigen::Index n = inputs_.rows();
  Eigen::MatrixXd k(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    k(j, j) = hyper.signal_variance;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      k(i, j) = kernel(inputs_.row(i).transpose(), inputs_.row(j).transpose(), hyper);
      k(j, i) = k(i, j);
    }
  }
  return k;
}

double GaussianProcessRegression::log_marginal_likelihood(const GprHyperparameters& hyper,
                                                          Eigen::VectorXd* gradient) const {
  const Eigen::Index n = inputs_.rows();
  const Eigen::Index m = targets_.cols();
  const Eigen::Index q = hyper.length_scales.size();
  const Eigen::MatrixXd kf = signal_covariance(hyper);
  Eigen::MatrixXd k = kf;
  k.diagonal().array() += hyper.noise_variance;
  const Eigen::LLT<Eigen::MatrixXd> llt(k);
  if (llt.info() != Eigen::Success) {
    if (gradient != nullptr) *gradient = Eigen::VectorXd::Zero(q + 2);
    return -std::numeric_limits<double>::infinity();
  }
  const Eigen::MatrixXd alpha = llt.solve(targets_);
  const double log_det = 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  const double md = static_cast<double>(m);
  const double value = -0.5 * targets_.cwiseProduct(alpha).sum() - 0.5 * md * log_det -
                       0.5 * md * static_cast<double>(n) * std::log(2.0 * std::numbers::pi);
  if (gradient != nullptr) {
    // d lml / d theta = 1/2 tr(W dK/d theta), W = alpha alpha^T - m K^-1 (summed over outputs).
    const Eigen::MatrixXd w =
        alpha * alpha.transpose() - md * llt.solve(Eigen::MatrixXd::Identity(n, n));
    const Eigen::MatrixXd wk = w.cwiseProduct(kf);
    gradient->resize(q + 2);
    gradient->setZero();
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) {
        if (i == j) continue;
        for (Eigen::Index d = 0; d < inputs_.cols(); ++d) {
          const Eigen::Index l = q == 1 ? 0 : d;
          const double u = (inputs_(i, d) - inputs_(j, d)) / hyper.length_scales[l];
          (*gradient)[l] += 0.5 * wk(i, j) * u * u;
        }
      }
    }
    (*gradient)[q] = 0.5 * wk.sum();
    (*gradient)[q + 1] = 0.5 * hyper.noise_variance * w.trace();
  }
  return value;
}

GprHyperparameters GaussianProcessRegression::optimize(GprHyperparameters start) const {
  const Eigen::Index q = start.length_scales.size();
  Eigen::VectorXd lower(q + 2);
  Eigen::VectorXd upper(q + 2);
  for (Eigen::Index l = 0; l < q; ++l) {
    const double reference = q == 1 ? input_scale_.mean() : input_scale_[l];
    lower[l] = std::log(reference / kLengthScaleRange);
    upper[l] = std::log(reference * kLengthScaleRange);
  }
  lower[q] = std::log(kMinSignalVariance);
  upper[q] = std::log(kMaxSignalVariance);
  lower[q + 1] = std::log(params_.min_noise_variance);
  upper[q + 1] = std::log(std::max(kMaxNoiseVariance, params_.min_noise_variance));

  Eigen::VectorXd theta = pack(start).cwiseMax(lower).cwiseMin(upper);
  Eigen::VectorXd gradient;
  double value = log_marginal_likelihood(unpack(theta), &gradient);
  if (!std::isfinite(value)) return unpack(theta);
  // iRprop- in log space: each parameter moves by its own step in the direction of its gradient
  // sign; the step grows while the sign holds and halves when it flips. This copes with the very
  // different curvatures of length scales and noise. The best point seen is kept, and a step into
  // a non-positive-definite covariance is undone with all steps halved.
  constexpr double kGrow = 1.2;
  constexpr double kShrink = 0.5;
  constexpr double kMaxStep = 1.0;
  constexpr double kMinStep = 1e-9;
  constexpr double kStopStep = 1e-7;
  Eigen::VectorXd steps = Eigen::VectorXd::Constant(theta.size(), 0.1);
  Eigen::VectorXd previous = Eigen::VectorXd::Zero(theta.size());
  Eigen::VectorXd best_theta = theta;
  double best_value = value;
  Eigen::VectorXd trial_gradient;
  for (int iteration = 0; iteration < params_.max_iterations; ++iteration) {
    Eigen::VectorXd trial = theta;
    for (Eigen::Index i = 0; i < theta.size(); ++i) {
      const double product = gradient[i] * previous[i];
      if (product > 0.0) {
        steps[i] = std::min(steps[i] * kGrow, kMaxStep);
      } else if (product < 0.0) {
        steps[i] = std::max(steps[i] * kShrink, kMinStep);
        gradient[i] = 0.0;
      }
      if (gradient[i] > 0.0) trial[i] += steps[i];
      if (gradient[i] < 0.0) trial[i] -= steps[i];
    }
    trial = trial.cwiseMax(lower).cwiseMin(upper);
    const double trial_value = log_marginal_likelihood(unpack(trial), &trial_gradient);
    if (!std::isfinite(trial_value)) {
      steps *= kShrink;
      previous.setZero();
      continue;
    }
    previous = gradient;
    theta = trial;
    gradient = trial_gradient;
    if (trial_value > best_value) {
      best_value = trial_value;
      best_theta = theta;
    }
    if (steps.maxCoeff() < kStopStep) break;
  }
  return unpack(best_theta);
}

void GaussianProcessRegression::check_query(const Eigen::Ref<const Eigen::VectorXd>& x,
                                            Eigen::Index out_size, const char* what) const {
  if (x.size() != inputs_.cols()) {
    throw InputError(std::string(kWhere) + "::predict: x must have size " +
                     std::to_string(inputs_.cols()) + ", got " + std::to_string(x.size()));
  }
  if (out_size != targets_.cols()) {
    throw InputError(std::string(kWhere) + "::predict: " + what + " must have size " +
                     std::to_string(targets_.cols()) + ", got " + std::to_string(out_size));
  }
  if (!x.allFinite()) {
    throw InputError(std::string(kWhere) + "::predict: x must be finite");
  }
}

void GaussianProcessRegression::predict(const Eigen::Ref<const Eigen::VectorXd>& x,
                                        Eigen::Ref<Eigen::VectorXd> mean) const {
  check_query(x, mean.size(), "mean");
  const Eigen::Index n = inputs_.rows();
  Eigen::VectorXd k_star(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    k_star[i] = kernel(inputs_.row(i).transpose(), x, hyper_);
  }
  mean = (out_mean_.array() + out_scale_.array() * (k_star.transpose() * alpha_).array())
             .transpose()
             .matrix();
}

void GaussianProcessRegression::predict(const Eigen::Ref<const Eigen::VectorXd>& x,
                                        Eigen::Ref<Eigen::VectorXd> mean,
                                        Eigen::Ref<Eigen::VectorXd> variance) const {
  check_query(x, variance.size(), "variance");
  predict(x, mean);
  const Eigen::Index n = inputs_.rows();
  Eigen::VectorXd k_star(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    k_star[i] = kernel(inputs_.row(i).transpose(), x, hyper_);
  }
  const Eigen::VectorXd v = llt_.matrixL().solve(k_star);
  const double latent = std::max(0.0, hyper_.signal_variance - v.squaredNorm());
  variance = (latent * out_scale_.array().square()).transpose().matrix();
}

Eigen::VectorXd GaussianProcessRegression::predict(
    const Eigen::Ref<const Eigen::VectorXd>& x) const {
  Eigen::VectorXd mean(targets_.cols());
  predict(x, mean);
  return mean;
}

}  // namespace tandem
