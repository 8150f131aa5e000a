#include "tandem/primitives/periodic_dmp.hpp"

#include <cassert>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "dmp_kernels.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double wrap_phase(double phase_rad) {
  if (phase_rad >= 0.0 && phase_rad < kTwoPi) return phase_rad;
  const double wrapped = std::fmod(phase_rad, kTwoPi);
  return wrapped < 0.0 ? wrapped + kTwoPi : wrapped;
}

void check_omega(const char* where, double omega_rad_per_s) {
  if (!(omega_rad_per_s >= 0.0) || !std::isfinite(omega_rad_per_s)) {
    throw InputError(std::string(where) + ": omega_rad_per_s must be finite and >= 0, got " +
                     std::to_string(omega_rad_per_s));
  }
}

void check_amplitude(const char* where, double amplitude) {
  if (!std::isfinite(amplitude)) {
    throw InputError(std::string(where) + ": amplitude must be finite, got " +
                     std::to_string(amplitude));
  }
}

}  // namespace

void accumulate_forcing(const Eigen::MatrixXd& weights_doubled, const BasisActivation& activation,
                        double scale, double* f, SimdPath path) {
  assert(weights_doubled.cols() == 2 * activation.normalized.size());
  const Eigen::Index dofs = weights_doubled.rows();
  if (path == SimdPath::kAvx2) {
    detail::dispatch_dofs(dofs, [&]<int kDofs>() {
      detail::forcing_loop_avx2<kDofs>(dofs, weights_doubled.data(), activation, scale, f);
    });
  } else {
    detail::dispatch_dofs(dofs, [&]<int kDofs>() {
      detail::forcing_loop<kDofs>(dofs, weights_doubled.data(), activation, scale, f);
    });
  }
}

void PeriodicDmpParams::validate() const {
  if (kernels < 2) {
    throw InputError("PeriodicDmpParams: kernels must be >= 2, got " + std::to_string(kernels));
  }
  if (!(kernel_overlap > 0.0 && kernel_overlap < 1.0)) {
    throw InputError("PeriodicDmpParams: kernel_overlap must be in (0, 1), got " +
                     std::to_string(kernel_overlap));
  }
  if (!(alpha_z > 0.0) || !std::isfinite(alpha_z)) {
    throw InputError("PeriodicDmpParams: alpha_z must be > 0, got " + std::to_string(alpha_z));
  }
  if (!(beta_z > 0.0) || !std::isfinite(beta_z)) {
    throw InputError("PeriodicDmpParams: beta_z must be > 0, got " + std::to_string(beta_z));
  }
}

namespace {
const PeriodicDmpParams& validated(const PeriodicDmpParams& params) {
  params.validate();
  return params;
}
}  // namespace

PeriodicDmp::PeriodicDmp(const PeriodicDmpParams& params, Eigen::MatrixXd weights,
                         Eigen::VectorXd goal, double omega_rad_per_s, double amplitude)
    : params_(validated(params)),
      basis_(Basis::von_mises(params.kernels, params.kernel_overlap)),
      weights_(std::move(weights)),
      goal_(std::move(goal)),
      omega_rad_per_s_(omega_rad_per_s),
      amplitude_(amplitude) {
  if (goal_.size() < 1) throw InputError("PeriodicDmp: goal must have at least one DOF, got 0");
  if (weights_.rows() != params_.kernels || weights_.cols() != goal_.size()) {
    throw InputError("PeriodicDmp: weights must be " + std::to_string(params_.kernels) + " x " +
                     std::to_string(goal_.size()) + " (kernels x DOFs), got " +
                     std::to_string(weights_.rows()) + " x " + std::to_string(weights_.cols()));
  }
  if (!weights_.allFinite() || !goal_.allFinite()) {
    throw InputError("PeriodicDmp: weights and goal must be finite");
  }
  check_omega("PeriodicDmp", omega_rad_per_s_);
  check_amplitude("PeriodicDmp", amplitude_);
  weights_doubled_.resize(weights_.cols(), 2 * weights_.rows());
  weights_doubled_ << weights_.transpose(), weights_.transpose();
}

void PeriodicDmp::set_weights(const Eigen::Ref<const Eigen::MatrixXd>& weights) {
  if (weights.rows() != weights_.rows() || weights.cols() != weights_.cols()) {
    throw InputError("PeriodicDmp::set_weights: weights must be " +
                     std::to_string(weights_.rows()) + " x " + std::to_string(weights_.cols()) +
                     ", got " + std::to_string(weights.rows()) + " x " +
                     std::to_string(weights.cols()));
  }
  weights_ = weights;
  weights_doubled_.leftCols(weights_.rows()) = weights.transpose();
  weights_doubled_.rightCols(weights_.rows()) = weights.transpose();
}

void PeriodicDmp::set_weights_column(int dof, const Eigen::Ref<const Eigen::VectorXd>& weights) {
  if (dof < 0 || dof >= weights_.cols() || weights.size() != weights_.rows()) {
    throw InputError("PeriodicDmp::set_weights_column: dof must be in [0, " +
                     std::to_string(weights_.cols()) + ") with " + std::to_string(weights_.rows()) +
                     " weights, got dof " + std::to_string(dof) + " with " +
                     std::to_string(weights.size()));
  }
  const Eigen::Index n = weights_.rows();
  weights_.col(dof) = weights;
  weights_doubled_.row(dof).head(n) = weights.transpose();
  weights_doubled_.row(dof).tail(n) = weights.transpose();
}

void PeriodicDmp::set_goal(const Eigen::Ref<const Eigen::VectorXd>& goal) {
  if (goal.size() != goal_.size()) {
    throw InputError("PeriodicDmp::set_goal: goal must have " + std::to_string(goal_.size()) +
                     " entries, got " + std::to_string(goal.size()));
  }
  goal_ = goal;
}

void PeriodicDmp::set_omega(double omega_rad_per_s) {
  check_omega("PeriodicDmp::set_omega", omega_rad_per_s);
  omega_rad_per_s_ = omega_rad_per_s;
}

void PeriodicDmp::set_amplitude(double amplitude) {
  check_amplitude("PeriodicDmp::set_amplitude", amplitude);
  amplitude_ = amplitude;
}

PeriodicDmpState PeriodicDmp::initial_state(const Eigen::Ref<const Eigen::VectorXd>& y0,
                                            double phase_rad) const {
  if (y0.size() != goal_.size()) {
    throw InputError("PeriodicDmp::initial_state: y0 must have " + std::to_string(goal_.size()) +
                     " entries, got " + std::to_string(y0.size()));
  }
  PeriodicDmpState state;
  state.y = y0;
  state.z = Eigen::VectorXd::Zero(goal_.size());
  state.phase_rad = wrap_phase(phase_rad);
  return state;
}

PeriodicDmpWorkspace PeriodicDmp::make_workspace() const {
  PeriodicDmpWorkspace ws;
  ws.activation = BasisActivation(params_.kernels);
  ws.activation_mid = BasisActivation(params_.kernels);
  ws.activation_end = BasisActivation(params_.kernels);
  ws.forcing = Eigen::VectorXd::Zero(goal_.size());
  ws.forcing_mid = Eigen::VectorXd::Zero(goal_.size());
  ws.forcing_end = Eigen::VectorXd::Zero(goal_.size());
  return ws;
}

void PeriodicDmp::forcing(const BasisActivation& activation, Eigen::Ref<Eigen::VectorXd> f) const {
  assert(f.size() == goal_.size() && activation.normalized.size() == weights_.rows());
  accumulate_forcing(weights_doubled_, activation, amplitude_, f.data(), basis_.simd_path());
}

void PeriodicDmp::velocity(const PeriodicDmpState& state, Eigen::Ref<Eigen::VectorXd> yd) const {
  yd = omega_rad_per_s_ * state.z;
}

void PeriodicDmp::step(PeriodicDmpState& state, double dt_s, PeriodicDmpWorkspace& ws) const {
  basis_.evaluate_support(state.phase_rad, ws.activation);
  step_impl(state, dt_s, ws, ws.activation, nullptr, nullptr);
}

void PeriodicDmp::step(PeriodicDmpState& state, double dt_s, PeriodicDmpWorkspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& coupling_velocity,
                       const Eigen::Ref<const Eigen::VectorXd>& coupling_acceleration) const {
  basis_.evaluate_support(state.phase_rad, ws.activation);
  step(state, dt_s, ws, ws.activation, coupling_velocity, coupling_acceleration);
}

void PeriodicDmp::step(PeriodicDmpState& state, double dt_s, PeriodicDmpWorkspace& ws,
                       const BasisActivation& activation,
                       const Eigen::Ref<const Eigen::VectorXd>& coupling_velocity,
                       const Eigen::Ref<const Eigen::VectorXd>& coupling_acceleration) const {
  assert(coupling_velocity.size() == goal_.size() && coupling_acceleration.size() == goal_.size());
  step_impl(state, dt_s, ws, activation, coupling_velocity.data(), coupling_acceleration.data());
}

void PeriodicDmp::step_impl(PeriodicDmpState& state, double dt_s, PeriodicDmpWorkspace& ws,
                            const BasisActivation& start, const double* coupling_velocity,
                            const double* coupling_acceleration) const {
  assert(state.y.size() == goal_.size() && state.z.size() == goal_.size());
  const Eigen::Index dofs = goal_.size();
  const double omega = omega_rad_per_s_;
  const double az = params_.alpha_z;
  const double bz = params_.beta_z;
  const double* g = goal_.data();
  double* y = state.y.data();
  double* z = state.z.data();
  forcing(start, ws.forcing);
  const double* f0 = ws.forcing.data();

  if (params_.integrator == DmpIntegrator::kSemiImplicitEuler) {
    const double h = dt_s * omega;
    detail::euler_step(basis_.simd_path(), dofs, h, az, bz, g, f0, coupling_velocity,
                       coupling_acceleration, y, z);
  } else {
    basis_.evaluate_support(wrap_phase(state.phase_rad + 0.5 * omega * dt_s), ws.activation_mid);
    basis_.evaluate_support(wrap_phase(state.phase_rad + omega * dt_s), ws.activation_end);
    forcing(ws.activation_mid, ws.forcing_mid);
    forcing(ws.activation_end, ws.forcing_end);
    const double* fm = ws.forcing_mid.data();
    const double* f1 = ws.forcing_end.data();
    const double h = dt_s;
    for (Eigen::Index d = 0; d < dofs; ++d) {
      const double c = coupling_velocity != nullptr ? coupling_velocity[d] : 0.0;
      const double a = coupling_acceleration != nullptr ? coupling_acceleration[d] : 0.0;
      const auto dy = [&](double zz) { return omega * (zz + c); };
      const auto dz = [&](double yy, double zz, double ff) {
        return omega * (az * (bz * (g[d] - yy) - zz) + ff + a);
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
  }
  state.phase_rad = wrap_phase(state.phase_rad + omega * dt_s);
}

}  // namespace tandem
