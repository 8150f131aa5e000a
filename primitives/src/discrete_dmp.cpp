#include "tandem/primitives/discrete_dmp.hpp"

#include <cassert>
#include <cmath>
#include <string>
#include <utility>

#include "dmp_kernels.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/primitives/periodic_dmp.hpp"

namespace tandem {

namespace {

void check_positive(const char* where, const char* field, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InputError(std::string(where) + ": " + field + " must be finite and > 0, got " +
                     std::to_string(value));
  }
}

void check_size(const char* where, const char* field, Eigen::Index expected, Eigen::Index got) {
  if (expected != got) {
    throw InputError(std::string(where) + ": " + field + " must have " + std::to_string(expected) +
                     " entries, got " + std::to_string(got));
  }
}

}  // namespace

void DiscreteDmpParams::validate() const {
  if (kernels < 2) {
    throw InputError("DiscreteDmpParams: kernels must be >= 2, got " + std::to_string(kernels));
  }
  if (!(kernel_overlap > 0.0 && kernel_overlap < 1.0)) {
    throw InputError("DiscreteDmpParams: kernel_overlap must be in (0, 1), got " +
                     std::to_string(kernel_overlap));
  }
  check_positive("DiscreteDmpParams", "alpha_z", alpha_z);
  check_positive("DiscreteDmpParams", "beta_z", beta_z);
  check_positive("DiscreteDmpParams", "alpha_x", alpha_x);
}

namespace {
const DiscreteDmpParams& validated(const DiscreteDmpParams& params) {
  params.validate();
  return params;
}
}  // namespace

DiscreteDmp::DiscreteDmp(const DiscreteDmpParams& params, Eigen::MatrixXd weights,
                         Eigen::VectorXd start, Eigen::VectorXd goal, double tau_s)
    : params_(validated(params)),
      basis_(Basis::gaussian(params.kernels, params.alpha_x, params.kernel_overlap)),
      weights_(std::move(weights)),
      start_(std::move(start)),
      goal_(std::move(goal)),
      tau_s_(tau_s) {
  if (goal_.size() < 1) throw InputError("DiscreteDmp: goal must have at least one DOF, got 0");
  check_size("DiscreteDmp", "start", goal_.size(), start_.size());
  if (weights_.rows() != params_.kernels || weights_.cols() != goal_.size()) {
    throw InputError("DiscreteDmp: weights must be " + std::to_string(params_.kernels) + " x " +
                     std::to_string(goal_.size()) + " (kernels x DOFs), got " +
                     std::to_string(weights_.rows()) + " x " + std::to_string(weights_.cols()));
  }
  if (!weights_.allFinite() || !goal_.allFinite() || !start_.allFinite()) {
    throw InputError("DiscreteDmp: weights, start and goal must be finite");
  }
  check_positive("DiscreteDmp", "tau_s", tau_s_);
  weights_doubled_.resize(weights_.cols(), 2 * weights_.rows());
  weights_doubled_ << weights_.transpose(), weights_.transpose();
}

void DiscreteDmp::set_weights(const Eigen::Ref<const Eigen::MatrixXd>& weights) {
  if (weights.rows() != weights_.rows() || weights.cols() != weights_.cols()) {
    throw InputError("DiscreteDmp::set_weights: weights must be " +
                     std::to_string(weights_.rows()) + " x " + std::to_string(weights_.cols()) +
                     ", got " + std::to_string(weights.rows()) + " x " +
                     std::to_string(weights.cols()));
  }
  weights_ = weights;
  weights_doubled_.leftCols(weights_.rows()) = weights.transpose();
  weights_doubled_.rightCols(weights_.rows()) = weights.transpose();
}

void DiscreteDmp::set_start(const Eigen::Ref<const Eigen::VectorXd>& start) {
  check_size("DiscreteDmp::set_start", "start", start_.size(), start.size());
  start_ = start;
}

void DiscreteDmp::set_goal(const Eigen::Ref<const Eigen::VectorXd>& goal) {
  check_size("DiscreteDmp::set_goal", "goal", goal_.size(), goal.size());
  goal_ = goal;
}

void DiscreteDmp::set_tau(double tau_s) {
  check_positive("DiscreteDmp::set_tau", "tau_s", tau_s);
  tau_s_ = tau_s;
}

DiscreteDmpState DiscreteDmp::initial_state() const {
  DiscreteDmpState state;
  state.y = start_;
  state.z = Eigen::VectorXd::Zero(goal_.size());
  state.x = 1.0;
  return state;
}

void DiscreteDmp::reset(DiscreteDmpState& state) const {
  assert(state.y.size() == start_.size() && state.z.size() == goal_.size());
  state.y = start_;
  state.z.setZero();
  state.x = 1.0;
}

DiscreteDmpWorkspace DiscreteDmp::make_workspace() const {
  DiscreteDmpWorkspace ws;
  ws.activation = BasisActivation(params_.kernels);
  ws.activation_mid = BasisActivation(params_.kernels);
  ws.activation_end = BasisActivation(params_.kernels);
  ws.forcing = Eigen::VectorXd::Zero(goal_.size());
  ws.forcing_mid = Eigen::VectorXd::Zero(goal_.size());
  ws.forcing_end = Eigen::VectorXd::Zero(goal_.size());
  return ws;
}

void DiscreteDmp::forcing(double x, const BasisActivation& activation,
                          Eigen::Ref<Eigen::VectorXd> f) const {
  assert(f.size() == goal_.size() && activation.normalized.size() == weights_.rows());
  accumulate_forcing(weights_doubled_, activation, x, f.data(), basis_.simd_path());
  if (params_.amplitude_scaling) f.array() *= goal_.array() - start_.array();
}

void DiscreteDmp::velocity(const DiscreteDmpState& state, Eigen::Ref<Eigen::VectorXd> yd) const {
  yd = state.z / tau_s_;
}

void DiscreteDmp::step(DiscreteDmpState& state, double dt_s, DiscreteDmpWorkspace& ws) const {
  basis_.evaluate(state.x, ws.activation);
  step_impl(state, dt_s, ws, ws.activation, nullptr, nullptr);
}

void DiscreteDmp::step(DiscreteDmpState& state, double dt_s, DiscreteDmpWorkspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& coupling_velocity,
                       const Eigen::Ref<const Eigen::VectorXd>& coupling_acceleration) const {
  basis_.evaluate(state.x, ws.activation);
  step(state, dt_s, ws, ws.activation, coupling_velocity, coupling_acceleration);
}

void DiscreteDmp::step(DiscreteDmpState& state, double dt_s, DiscreteDmpWorkspace& ws,
                       const BasisActivation& activation,
                       const Eigen::Ref<const Eigen::VectorXd>& coupling_velocity,
                       const Eigen::Ref<const Eigen::VectorXd>& coupling_acceleration) const {
  assert(coupling_velocity.size() == goal_.size() && coupling_acceleration.size() == goal_.size());
  step_impl(state, dt_s, ws, activation, coupling_velocity.data(), coupling_acceleration.data());
}

void DiscreteDmp::step_impl(DiscreteDmpState& state, double dt_s, DiscreteDmpWorkspace& ws,
                            const BasisActivation& start, const double* coupling_velocity,
                            const double* coupling_acceleration) const {
  assert(state.y.size() == goal_.size() && state.z.size() == goal_.size());
  const Eigen::Index dofs = goal_.size();
  const double inv_tau = 1.0 / tau_s_;
  const double az = params_.alpha_z;
  const double bz = params_.beta_z;
  const double* g = goal_.data();
  double* y = state.y.data();
  double* z = state.z.data();
  forcing(state.x, start, ws.forcing);
  const double* f0 = ws.forcing.data();

  if (params_.integrator == DmpIntegrator::kSemiImplicitEuler) {
    const double h = dt_s * inv_tau;
    detail::euler_step(basis_.simd_path(), dofs, h, az, bz, g, f0, coupling_velocity,
                       coupling_acceleration, y, z);
    state.x *= std::exp(-params_.alpha_x * h);
  } else {
    const double decay_half = std::exp(-0.5 * params_.alpha_x * dt_s * inv_tau);
    const double x_mid = state.x * decay_half;
    const double x_end = x_mid * decay_half;
    basis_.evaluate(x_mid, ws.activation_mid);
    basis_.evaluate(x_end, ws.activation_end);
    forcing(x_mid, ws.activation_mid, ws.forcing_mid);
    forcing(x_end, ws.activation_end, ws.forcing_end);
    const double* fm = ws.forcing_mid.data();
    const double* f1 = ws.forcing_end.data();
    const double h = dt_s;
    for (Eigen::Index d = 0; d < dofs; ++d) {
      const double c = coupling_velocity != nullptr ? coupling_velocity[d] : 0.0;
      const double a = coupling_acceleration != nullptr ? coupling_acceleration[d] : 0.0;
      const auto dy = [&](double zz) { return inv_tau * (zz + c); };
      const auto dz = [&](double yy, double zz, double ff) {
        return inv_tau * (az * (bz * (g[d] - yy) - zz) + ff + a);
      };
      const double k1y = dy(z[d]);
      const double k1z = dz(y[d], z[d], f0[d]);
      const double k2y = dy(z[d] + 0.5 * h * k1z);
      const double k2z = dz(y[d] + 0.5 * h * k1y, z[d] + 0.5 * h * k1z, fm[d]);
      const double k3y = dy(z[d] + 0.5 * h * k2z);
      const double k3z = dz(y[d] + 0.5 * h * k2y, z[d] + 0.5 * h * k2z, fm[d]);
      const double k4y = dy(z[d] + h * k3z);
      const double k4z = dz(y[d] + h * k3y, z[d] + h * k3z, f1[d]);
      y[d] += h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
      z[d] += h / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z);
    }
    state.x = x_end;
  }
}

}  // namespace tandem
