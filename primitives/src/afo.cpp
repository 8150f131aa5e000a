#include "tandem/primitives/afo.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "messages.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double wrap_phase(double phi) {
  phi = std::fmod(phi, kTwoPi);
  return phi < 0.0 ? phi + kTwoPi : phi;
}

void check_positive(const char* where, const char* name, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InputError(std::string(where) + ": '" + name + "' must be finite and > 0, got " +
                     format_double(value));
  }
}

void check_step(const char* where, double y, double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw InputError(std::string(where) + ": dt_s must be finite and > 0, got " +
                     format_double(dt_s));
  }
  if (!std::isfinite(y)) {
    throw InputError(std::string(where) + ": sample must be finite, got " + format_double(y));
  }
}

}  // namespace

void AdaptiveFourierOscillatorParams::validate() const {
  const char* where = "AdaptiveFourierOscillatorParams";
  check_positive(where, "coupling", coupling);
  check_positive(where, "learning_rate", learning_rate);
  check_positive(where, "initial_frequency_rad_per_s", initial_frequency_rad_per_s);
  if (harmonics < 1) {
    throw InputError(std::string(where) + ": 'harmonics' must be >= 1, got " +
                     std::to_string(harmonics));
  }
  if (!std::isfinite(initial_phase_rad)) {
    throw InputError(std::string(where) + ": 'initial_phase_rad' must be finite, got " +
                     format_double(initial_phase_rad));
  }
}

AdaptiveFourierOscillator::AdaptiveFourierOscillator(AdaptiveFourierOscillatorParams params)
    : params_(params) {
  params_.validate();
  const Eigen::Index m = params_.harmonics + 1;
  alpha_ = Eigen::VectorXd::Zero(m);
  beta_ = Eigen::VectorXd::Zero(m);
  cos_ = Eigen::VectorXd::Zero(m);
  sin_ = Eigen::VectorXd::Zero(m);
  reset();
}

void AdaptiveFourierOscillator::reset() {
  phi_ = wrap_phase(params_.initial_phase_rad);
  omega_ = params_.initial_frequency_rad_per_s;
  error_ = 0.0;
  alpha_.setZero();
  beta_.setZero();
}

void AdaptiveFourierOscillator::mirror_phase() {
  phi_ = wrap_phase(-phi_);
  beta_ = -beta_;
}

double AdaptiveFourierOscillator::frequency_hz() const { return omega_ / kTwoPi; }

void AdaptiveFourierOscillator::step(double y, double dt_s) {
  check_step("AdaptiveFourierOscillator::step", y, dt_s);
  const Eigen::Index m = alpha_.size();
  // cos(c phi), sin(c phi) by the angle-addition recurrence: two trigonometric calls per step.
  const double c1 = std::cos(phi_);
  const double s1 = std::sin(phi_);
  cos_[0] = 1.0;
  sin_[0] = 0.0;
  for (Eigen::Index c = 1; c < m; ++c) {
    cos_[c] = cos_[c - 1] * c1 - sin_[c - 1] * s1;
    sin_[c] = sin_[c - 1] * c1 + cos_[c - 1] * s1;
  }
  const double y_hat = alpha_.dot(cos_) + beta_.dot(sin_);
  error_ = y - y_hat;
  const double coupling_term = params_.coupling * error_ * s1;
  const double rate = params_.learning_rate * error_ * dt_s;
  alpha_ += rate * cos_;
  beta_ += rate * sin_;
  phi_ = wrap_phase(phi_ + dt_s * (omega_ - coupling_term));
  omega_ -= dt_s * coupling_term;
}

double AdaptiveFourierOscillator::evaluate(double phase_rad) const {
  double value = 0.0;
  for (Eigen::Index c = 0; c < alpha_.size(); ++c) {
    const double angle = static_cast<double>(c) * phase_rad;
    value += alpha_[c] * std::cos(angle) + beta_[c] * std::sin(angle);
  }
  return value;
}

void AfoPoolParams::validate() const {
  const char* where = "AfoPoolParams";
  check_positive(where, "coupling", coupling);
  check_positive(where, "learning_rate", learning_rate);
  if (initial_frequencies_rad_per_s.size() == 0) {
    throw InputError(std::string(where) +
                     ": 'initial_frequencies_rad_per_s' must hold at least one frequency, got 0");
  }
  for (Eigen::Index i = 0; i < initial_frequencies_rad_per_s.size(); ++i) {
    const double w = initial_frequencies_rad_per_s[i];
    if (!(w > 0.0) || !std::isfinite(w)) {
      throw InputError(std::string(where) + ": 'initial_frequencies_rad_per_s[" +
                       std::to_string(i) + "]' must be finite and > 0, got " + format_double(w));
    }
  }
  if (!(amplitude_fraction >= 0.0 && amplitude_fraction <= 1.0)) {
    throw InputError(std::string(where) + ": 'amplitude_fraction' must be in [0, 1], got " +
                     format_double(amplitude_fraction));
  }
}

AfoPool::AfoPool(AfoPoolParams params) : params_(std::move(params)) {
  params_.validate();
  const Eigen::Index n = params_.initial_frequencies_rad_per_s.size();
  phis_ = Eigen::VectorXd::Zero(n);
  omegas_ = params_.initial_frequencies_rad_per_s;
  alphas_ = Eigen::VectorXd::Zero(n);
}

void AfoPool::reset() {
  phis_.setZero();
  omegas_ = params_.initial_frequencies_rad_per_s;
  alphas_.setZero();
  offset_ = 0.0;
  error_ = 0.0;
}

void AfoPool::mirror_phase() {
  for (Eigen::Index i = 0; i < phis_.size(); ++i) phis_[i] = wrap_phase(-phis_[i]);
}

double AfoPool::frequency_hz() const { return frequency_rad_per_s() / kTwoPi; }

double AfoPool::reconstruction() const {
  return offset_ + alphas_.dot(phis_.array().cos().matrix());
}

int AfoPool::base_index() const {
  const double threshold = params_.amplitude_fraction * alphas_.cwiseAbs().maxCoeff();
  int best = 0;
  double best_omega = 0.0;
  bool found = false;
  for (Eigen::Index i = 0; i < omegas_.size(); ++i) {
    if (omegas_[i] > 0.0 && std::abs(alphas_[i]) >= threshold &&
        (!found || omegas_[i] < best_omega)) {
      best = static_cast<int>(i);
      best_omega = omegas_[i];
      found = true;
    }
  }
  return best;
}

void AfoPool::step(double y, double dt_s) {
  check_step("AfoPool::step", y, dt_s);
  const Eigen::Index n = omegas_.size();
  double y_hat = offset_;
  for (Eigen::Index i = 0; i < n; ++i) {
    y_hat += alphas_[i] * std::cos(phis_[i]);
  }
  error_ = y - y_hat;
  const double k_e = params_.coupling * error_;
  const double eta_e_dt = params_.learning_rate * error_ * dt_s;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double s = std::sin(phis_[i]);
    const double c = std::cos(phis_[i]);
    alphas_[i] += eta_e_dt * c;
    phis_[i] = wrap_phase(phis_[i] + dt_s * (omegas_[i] - k_e * s));
    omegas_[i] -= dt_s * k_e * s;
  }
  offset_ += eta_e_dt;
}

}  // namespace tandem
