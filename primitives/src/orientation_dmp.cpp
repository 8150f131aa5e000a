#include "tandem/primitives/orientation_dmp.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "tandem/primitives/batch_lwr.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {

namespace {

void check_positive(const char* where, const char* field, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InputError(std::string(where) + ": " + field + " must be finite and > 0, got " +
                     std::to_string(value));
  }
}

void check_unit(const char* where, const char* field, const Eigen::Quaterniond& q) {
  const double norm = q.coeffs().norm();
  if (!(std::abs(norm - 1.0) <= 1e-6)) {
    throw InputError(std::string(where) + ": " + field +
                     " must be a unit quaternion (|norm - 1| <= 1e-6), got norm " +
                     std::to_string(norm));
  }
}

const OrientationDmpParams& validated(const OrientationDmpParams& params) {
  params.validate();
  return params;
}

}  // namespace

void OrientationDmpParams::validate() const {
  if (kernels < 2) {
    throw InputError("OrientationDmpParams: kernels must be >= 2, got " + std::to_string(kernels));
  }
  if (!(kernel_overlap > 0.0 && kernel_overlap < 1.0)) {
    throw InputError("OrientationDmpParams: kernel_overlap must be in (0, 1), got " +
                     std::to_string(kernel_overlap));
  }
  check_positive("OrientationDmpParams", "alpha_z", alpha_z);
  check_positive("OrientationDmpParams", "beta_z", beta_z);
  check_positive("OrientationDmpParams", "alpha_x", alpha_x);
}

Eigen::Vector3d quaternion_log(const Eigen::Quaterniond& q) {
  double w = q.w();
  Eigen::Vector3d v = q.vec();
  if (w < 0.0) {
    w = -w;
    v = -v;
  }
  const double s = v.norm();
  if (s < 1e-12) return v / std::max(w, 1e-300);  // sin(a)/a -> 1: log ~ v / w
  return std::atan2(s, w) / s * v;
}

Eigen::Quaterniond quaternion_exp(const Eigen::Vector3d& r) {
  const double a = r.norm();
  if (a < 1e-12) return Eigen::Quaterniond(1.0, r.x(), r.y(), r.z()).normalized();
  const double k = std::sin(a) / a;
  return Eigen::Quaterniond(std::cos(a), k * r.x(), k * r.y(), k * r.z());
}

OrientationDmp::OrientationDmp(const OrientationDmpParams& params, Eigen::MatrixXd weights,
                               const Eigen::Quaterniond& start, const Eigen::Quaterniond& goal,
                               double tau_s)
    : params_(validated(params)),
      basis_(Basis::gaussian(params.kernels, params.alpha_x, params.kernel_overlap)),
      weights_(std::move(weights)),
      start_(start),
      goal_(goal),
      tau_s_(tau_s) {
  if (weights_.rows() != params_.kernels || weights_.cols() != 3) {
    throw InputError("OrientationDmp: weights must be " + std::to_string(params_.kernels) +
                     " x 3 (kernels x axes), got " + std::to_string(weights_.rows()) + " x " +
                     std::to_string(weights_.cols()));
  }
  if (!weights_.allFinite()) throw InputError("OrientationDmp: weights must be finite");
  check_unit("OrientationDmp", "start", start_);
  check_unit("OrientationDmp", "goal", goal_);
  start_.normalize();
  goal_.normalize();
  check_positive("OrientationDmp", "tau_s", tau_s_);
}

void OrientationDmp::set_goal(const Eigen::Quaterniond& goal) {
  check_unit("OrientationDmp::set_goal", "goal", goal);
  goal_ = goal.normalized();
}

void OrientationDmp::set_tau(double tau_s) {
  check_positive("OrientationDmp::set_tau", "tau_s", tau_s);
  tau_s_ = tau_s;
}

OrientationDmpState OrientationDmp::initial_state() const {
  OrientationDmpState state;
  state.q_WB = start_;
  return state;
}

OrientationDmpWorkspace OrientationDmp::make_workspace() const {
  OrientationDmpWorkspace ws;
  ws.activation = BasisActivation(params_.kernels);
  return ws;
}

Eigen::Vector3d OrientationDmp::angular_velocity_W(const OrientationDmpState& state) const {
  return state.eta_W / tau_s_;
}

void OrientationDmp::step(OrientationDmpState& state, double dt_s,
                          OrientationDmpWorkspace& ws) const {
  step(state, dt_s, ws, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
}

void OrientationDmp::step(OrientationDmpState& state, double dt_s, OrientationDmpWorkspace& ws,
                          const Eigen::Vector3d& coupling_velocity,
                          const Eigen::Vector3d& coupling_acceleration) const {
  basis_.evaluate(state.x, ws.activation);
  ws.forcing.noalias() = weights_.transpose() * ws.activation.normalized;
  ws.forcing *= state.x;
  const double h = dt_s / tau_s_;
  const Eigen::Vector3d error = 2.0 * quaternion_log(goal_ * state.q_WB.conjugate());
  state.eta_W += h * (params_.alpha_z * (params_.beta_z * error - state.eta_W) + ws.forcing +
                      coupling_acceleration);
  state.q_WB = quaternion_exp(0.5 * h * (state.eta_W + coupling_velocity)) * state.q_WB;
  state.q_WB.normalize();
  state.x *= std::exp(-params_.alpha_x * h);
}

OrientationDmpFit fit_orientation_dmp(const OrientationDmpParams& params,
                                      const Eigen::Ref<const Eigen::MatrixXd>& quaternions_wxyz,
                                      double dt_s) {
  params.validate();
  check_positive("fit_orientation_dmp", "dt_s", dt_s);
  const Eigen::Index n = quaternions_wxyz.rows();
  if (n < 4 || quaternions_wxyz.cols() != 4) {
    throw InputError(
        "fit_orientation_dmp: quaternions must be at least 4 x 4 (time steps x w,x,y,z), got " +
        std::to_string(n) + " x " + std::to_string(quaternions_wxyz.cols()));
  }
  std::vector<Eigen::Quaterniond> q(static_cast<std::size_t>(n));
  for (Eigen::Index t = 0; t < n; ++t) {
    const auto row = quaternions_wxyz.row(t);
    Eigen::Quaterniond qt(row(0), row(1), row(2), row(3));
    const double norm = qt.coeffs().norm();
    if (!(std::abs(norm - 1.0) <= 1e-6)) {
      throw InputError("fit_orientation_dmp: row " + std::to_string(t) +
                       " must be a unit quaternion (|norm - 1| <= 1e-6), got norm " +
                       std::to_string(norm));
    }
    qt.normalize();
    if (t > 0 && qt.coeffs().dot(q[static_cast<std::size_t>(t - 1)].coeffs()) < 0.0) {
      qt.coeffs() = -qt.coeffs();
    }
    q[static_cast<std::size_t>(t)] = qt;
  }
  const auto at = [&](Eigen::Index t) -> const Eigen::Quaterniond& {
    return q[static_cast<std::size_t>(t)];
  };
  Eigen::MatrixXd omega(n, 3);
  for (Eigen::Index t = 1; t + 1 < n; ++t) {
    omega.row(t) =
        (2.0 * quaternion_log(at(t + 1) * at(t - 1).conjugate()) / (2.0 * dt_s)).transpose();
  }
  omega.row(0) = (2.0 * quaternion_log(at(1) * at(0).conjugate()) / dt_s).transpose();
  omega.row(n - 1) = (2.0 * quaternion_log(at(n - 1) * at(n - 2).conjugate()) / dt_s).transpose();
  const DemoDerivatives domega = differentiate_samples(omega, dt_s, false, 0);

  const Eigen::Quaterniond start = at(0);
  const Eigen::Quaterniond goal = at(n - 1);
  const double tau_s = static_cast<double>(n - 1) * dt_s;
  Eigen::MatrixXd targets(n, 3);
  Eigen::VectorXd phase(n);
  for (Eigen::Index t = 0; t < n; ++t) {
    const Eigen::Vector3d error = 2.0 * quaternion_log(goal * at(t).conjugate());
    targets.row(t) = (tau_s * tau_s * domega.velocity.row(t).transpose() -
                      params.alpha_z * (params.beta_z * error - tau_s * omega.row(t).transpose()))
                         .transpose();
    phase[t] = std::exp(-params.alpha_x * static_cast<double>(t) * dt_s / tau_s);
  }
  const Basis basis = Basis::gaussian(params.kernels, params.alpha_x, params.kernel_overlap);
  Eigen::MatrixXd weights = batch_lwr(basis.activation_matrix(phase, false), phase, targets);
  return OrientationDmpFit{OrientationDmp(params, std::move(weights), start, goal, tau_s),
                           std::move(omega), std::move(targets)};
}

}  // namespace tandem
