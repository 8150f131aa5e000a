#include "tandem/primitives/force_adaptation.hpp"

#include <cassert>
#include <cmath>
#include <cstring>
#include <string>

#include "learning_checks.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {

namespace lc = learning_checks;

const char* force_adaptation_method_name(ForceAdaptationMethod method) {
  switch (method) {
    case ForceAdaptationMethod::kVelocityResolved:
      return "velocity_resolved";
    case ForceAdaptationMethod::kDirect:
      return "direct";
    case ForceAdaptationMethod::kDiff:
      return "diff";
  }
  return "unknown";
}

ForceAdaptationMethod parse_force_adaptation_method(const char* name, const char* where) {
  for (const ForceAdaptationMethod m :
       {ForceAdaptationMethod::kVelocityResolved, ForceAdaptationMethod::kDirect,
        ForceAdaptationMethod::kDiff}) {
    if (std::strcmp(name, force_adaptation_method_name(m)) == 0) return m;
  }
  throw InputError(std::string(where) +
                   ": expected a force adaptation method (velocity_resolved, direct, diff), got '" +
                   name + "'");
}

void ForceAdaptationParams::validate() const {
  lc::require_at_least("force_adaptation.dof", dof, 0);
  if (pressing_sign != 1.0 && pressing_sign != -1.0) {
    lc::fail("force_adaptation.pressing_sign", "+1 or -1", pressing_sign);
  }
  lc::require_positive("force_adaptation.force_gain_m_per_n_s", force_gain_m_per_n_s);
  lc::require_non_negative("force_adaptation.derivative_gain_m_per_n", derivative_gain_m_per_n);
  lc::require_positive("force_adaptation.direct_gain_per_n", direct_gain_per_n);
  lc::require_positive("force_adaptation.diff_gain_m_per_n", diff_gain_m_per_n);
  lc::require_non_negative("force_adaptation.feedback_gain", feedback_gain);
  lc::require_non_negative("force_adaptation.derivative_filter_s", derivative_filter_s);
  lc::require_range("force_adaptation.forgetting", forgetting, 0.0, true, 1.0, false);
  lc::require_positive("force_adaptation.initial_p", initial_p);
  if (method == ForceAdaptationMethod::kVelocityResolved) {
    lc::require_non_negative("force_adaptation.p_floor", p_floor);
  } else {
    lc::require_range(
        std::string("force_adaptation.p_floor (") + force_adaptation_method_name(method) + ")",
        p_floor, 0.0, true, INFINITY, true);
  }
}

namespace {
IlwrParams to_ilwr(const ForceAdaptationParams& params) {
  params.validate();
  IlwrParams out;
  out.forgetting = params.forgetting;
  out.initial_p = params.initial_p;
  out.p_floor = params.p_floor;
  return out;
}
int checked_dof(const PeriodicDmp& dmp, const ForceAdaptationParams& params) {
  if (params.dof >= dmp.dofs()) {
    lc::fail("force_adaptation.dof", "< the DMP's DOFs (" + std::to_string(dmp.dofs()) + ")",
             params.dof);
  }
  return params.dof;
}
}  // namespace

ForceAdaptation::ForceAdaptation(const PeriodicDmp& dmp, const ForceAdaptationParams& params)
    : params_(params), ilwr_(dmp.kernels(), 1, to_ilwr(params)), target_(Eigen::VectorXd::Zero(1)) {
  ilwr_.weights().col(0) = dmp.weights().col(checked_dof(dmp, params));
}

double ForceAdaptation::acceleration_feedback(double desired_force_n,
                                              double measured_force_n) const {
  return params_.pressing_sign * params_.feedback_gain * (desired_force_n - measured_force_n);
}

void ForceAdaptation::step(PeriodicDmp& dmp, const PeriodicDmpState& state,
                           const BasisActivation& activation, double desired_force_n,
                           double measured_force_n, double dt_s) {
  assert(activation.psi.size() == dmp.kernels() && dt_s > 0.0);
  const int dof = params_.dof;
  const double s = params_.pressing_sign;
  const double force_error = desired_force_n - measured_force_n;
  const double r = dmp.amplitude();

  // Finite-difference derivatives of `signal`, low-passed with time constant derivative_filter_s.
  const auto differentiate = [&](double signal) {
    const double a = dt_s / (dt_s + params_.derivative_filter_s);
    const double rate = started_ ? (signal - signal_) / dt_s : 0.0;
    const double acceleration = started_ ? (rate - rate_) / dt_s : 0.0;
    const double new_rate = rate_ + a * (rate - rate_);
    acceleration_ += a * (acceleration - acceleration_);
    // The second derivative above uses the filtered rate of the previous tick.
    rate_ = new_rate;
    signal_ = signal;
  };

  if (params_.method == ForceAdaptationMethod::kVelocityResolved) {
    if (!started_) start_ = state.y[dof];
    integral_ += params_.force_gain_m_per_n_s * force_error * dt_s;
    reference_ = start_ + s * (integral_ + params_.derivative_gain_m_per_n * force_error);
    differentiate(reference_);
    started_ = true;
    const double omega = dmp.omega_rad_per_s();
    const double alpha_z = dmp.params().alpha_z, beta_z = dmp.params().beta_z;
    // P1 eq 6 with y_ref, y_ref', y_ref''.
    target_[0] = acceleration_ / (omega * omega) -
                 alpha_z * (beta_z * (dmp.goal()[dof] - reference_) - rate_ / omega);
    last_error_ = target_[0] - r * ilwr_.weights().col(0).dot(activation.normalized);
    ilwr_.update(activation.psi, r, target_);
  } else {
    double error = 0.0;
    if (params_.method == ForceAdaptationMethod::kDirect) {
      error = s * params_.direct_gain_per_n * force_error;
    } else {
      const double delta = s * params_.diff_gain_m_per_n * force_error;
      differentiate(delta);
      started_ = true;
      const double omega = dmp.omega_rad_per_s();
      const double alpha_z = dmp.params().alpha_z, beta_z = dmp.params().beta_z;
      error = acceleration_ / (omega * omega) + alpha_z * rate_ / omega + alpha_z * beta_z * delta;
    }
    last_error_ = error;
    // eq 7 with e_j replaced: the ILWR advances P_i (eq 8, forgetting, floor); the weights then
    // take w_i + psi_i P_i r e_j instead of its own error f_targ - w_i r.
    target_[0] = error;
    ilwr_.update_with_error(activation.psi, r, target_);
  }
  // Other DOFs keep what the DMP has now (another learner, e.g. coaching, may adapt them).
  dmp.set_weights_column(dof, ilwr_.weights().col(0));
}

}  // namespace tandem
