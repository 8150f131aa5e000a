#include "tandem/primitives/dmp_fit.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

#include "tandem/primitives/batch_lwr.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {

namespace {

void check_dt(const char* where, double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw InputError(std::string(where) + ": dt_s must be finite and > 0, got " +
                     std::to_string(dt_s));
  }
}

void check_samples(const char* where, const Eigen::Ref<const Eigen::MatrixXd>& samples,
                   Eigen::Index min_rows) {
  if (samples.rows() < min_rows || samples.cols() < 1) {
    throw InputError(std::string(where) + ": samples must be at least " + std::to_string(min_rows) +
                     " x 1 (time steps x DOFs), got " + std::to_string(samples.rows()) + " x " +
                     std::to_string(samples.cols()));
  }
  if (!samples.allFinite()) {
    throw InputError(std::string(where) + ": samples must be finite");
  }
}

Eigen::MatrixXd moving_average(const Eigen::Ref<const Eigen::MatrixXd>& y, bool circular,
                               int half) {
  const Eigen::Index n = y.rows();
  if (half == 0) return y;
  Eigen::MatrixXd out(n, y.cols());
  for (Eigen::Index t = 0; t < n; ++t) {
    Eigen::Index k = half;
    if (!circular) k = std::min<Eigen::Index>({k, t, n - 1 - t});
    out.row(t).setZero();
    for (Eigen::Index j = -k; j <= k; ++j) {
      Eigen::Index idx = t + j;
      if (circular) idx = ((idx % n) + n) % n;
      out.row(t) += y.row(idx);
    }
    out.row(t) /= static_cast<double>(2 * k + 1);
  }
  return out;
}

}  // namespace

DemoDerivatives differentiate_samples(const Eigen::Ref<const Eigen::MatrixXd>& samples, double dt_s,
                                      bool circular, int smoothing_half_width) {
  check_dt("differentiate_samples", dt_s);
  check_samples("differentiate_samples", samples, circular ? 3 : 4);
  if (smoothing_half_width < 0) {
    throw InputError("differentiate_samples: smoothing_half_width must be >= 0, got " +
                     std::to_string(smoothing_half_width));
  }
  const Eigen::Index n = samples.rows();
  if (circular && 2 * smoothing_half_width + 1 > n) {
    throw InputError("differentiate_samples: smoothing window of " +
                     std::to_string(2 * smoothing_half_width + 1) + " samples is longer than the " +
                     std::to_string(n) + " samples");
  }
  const Eigen::MatrixXd y = moving_average(samples, circular, smoothing_half_width);
  DemoDerivatives out;
  out.velocity.resize(n, y.cols());
  out.acceleration.resize(n, y.cols());
  const double inv2dt = 0.5 / dt_s;
  const double invdt2 = 1.0 / (dt_s * dt_s);
  for (Eigen::Index t = 1; t + 1 < n; ++t) {
    out.velocity.row(t) = (y.row(t + 1) - y.row(t - 1)) * inv2dt;
    out.acceleration.row(t) = (y.row(t + 1) - 2.0 * y.row(t) + y.row(t - 1)) * invdt2;
  }
  if (circular) {
    out.velocity.row(0) = (y.row(1) - y.row(n - 1)) * inv2dt;
    out.acceleration.row(0) = (y.row(1) - 2.0 * y.row(0) + y.row(n - 1)) * invdt2;
    out.velocity.row(n - 1) = (y.row(0) - y.row(n - 2)) * inv2dt;
    out.acceleration.row(n - 1) = (y.row(0) - 2.0 * y.row(n - 1) + y.row(n - 2)) * invdt2;
  } else {
    out.velocity.row(0) = (-3.0 * y.row(0) + 4.0 * y.row(1) - y.row(2)) * inv2dt;
    out.acceleration.row(0) =
        (2.0 * y.row(0) - 5.0 * y.row(1) + 4.0 * y.row(2) - y.row(3)) * invdt2;
    out.velocity.row(n - 1) = (3.0 * y.row(n - 1) - 4.0 * y.row(n - 2) + y.row(n - 3)) * inv2dt;
    out.acceleration.row(n - 1) =
        (2.0 * y.row(n - 1) - 5.0 * y.row(n - 2) + 4.0 * y.row(n - 3) - y.row(n - 4)) * invdt2;
  }
  return out;
}

DiscreteDmpFit fit_discrete_dmp(const DiscreteDmpParams& params,
                                const Eigen::Ref<const Eigen::MatrixXd>& samples, double dt_s,
                                const DmpFitOptions& options) {
  params.validate();
  check_dt("fit_discrete_dmp", dt_s);
  check_samples("fit_discrete_dmp", samples, 4);
  const Eigen::Index n = samples.rows();
  const Eigen::Index dofs = samples.cols();
  const Eigen::VectorXd start = samples.row(0).transpose();
  const Eigen::VectorXd goal = samples.row(n - 1).transpose();
  const double tau_s = static_cast<double>(n - 1) * dt_s;

  DemoDerivatives der = differentiate_samples(samples, dt_s, false, options.smoothing_half_width);
  Eigen::MatrixXd targets(n, dofs);
  for (Eigen::Index d = 0; d < dofs; ++d) {
    targets.col(d) = tau_s * tau_s * der.acceleration.col(d) -
                     params.alpha_z * (params.beta_z * (goal[d] - samples.col(d).array()).matrix() -
                                       tau_s * der.velocity.col(d));
  }
  Eigen::VectorXd phase(n);
  for (Eigen::Index t = 0; t < n; ++t) {
    phase[t] = std::exp(-params.alpha_x * static_cast<double>(t) * dt_s / tau_s);
  }
  Eigen::MatrixXd scaled = targets;
  if (params.amplitude_scaling) {
    const double range = (samples.colwise().maxCoeff() - samples.colwise().minCoeff()).maxCoeff();
    for (Eigen::Index d = 0; d < dofs; ++d) {
      const double amplitude = goal[d] - start[d];
      if (!(std::abs(amplitude) > 1e-9 * std::max(range, 1.0))) {
        throw InputError("fit_discrete_dmp: DOF " + std::to_string(d) +
                         " ends where it starts (g - y0 = " + std::to_string(amplitude) +
                         "); amplitude_scaling needs g != y0, set amplitude_scaling = false");
      }
      scaled.col(d) /= amplitude;
    }
  }
  const Basis basis = Basis::gaussian(params.kernels, params.alpha_x, params.kernel_overlap);
  const Eigen::MatrixXd activations = basis.activation_matrix(phase, false);
  Eigen::MatrixXd weights = batch_lwr(activations, phase, scaled);
  return DiscreteDmpFit{DiscreteDmp(params, std::move(weights), start, goal, tau_s), std::move(der),
                        std::move(targets)};
}

PeriodicDmpFit fit_periodic_dmp(const PeriodicDmpParams& params,
                                const Eigen::Ref<const Eigen::MatrixXd>& samples, double dt_s,
                                double omega_rad_per_s, const DmpFitOptions& options) {
  params.validate();
  check_dt("fit_periodic_dmp", dt_s);
  check_samples("fit_periodic_dmp", samples, 3);
  if (!(omega_rad_per_s > 0.0) || !std::isfinite(omega_rad_per_s)) {
    throw InputError("fit_periodic_dmp: omega_rad_per_s must be finite and > 0, got " +
                     std::to_string(omega_rad_per_s));
  }
  const Eigen::Index n = samples.rows();
  const Eigen::Index dofs = samples.cols();
  const Eigen::VectorXd goal = samples.colwise().mean().transpose();
  DemoDerivatives der = differentiate_samples(samples, dt_s, true, options.smoothing_half_width);
  const double inv_omega = 1.0 / omega_rad_per_s;
  Eigen::MatrixXd targets(n, dofs);
  for (Eigen::Index d = 0; d < dofs; ++d) {
    targets.col(d) = inv_omega * inv_omega * der.acceleration.col(d) -
                     params.alpha_z * (params.beta_z * (goal[d] - samples.col(d).array()).matrix() -
                                       inv_omega * der.velocity.col(d));
  }
  Eigen::VectorXd phase(n);
  for (Eigen::Index t = 0; t < n; ++t) phase[t] = omega_rad_per_s * static_cast<double>(t) * dt_s;
  const Basis basis = Basis::von_mises(params.kernels, params.kernel_overlap);
  const Eigen::MatrixXd activations = basis.activation_matrix(phase, false);
  Eigen::MatrixXd weights = batch_lwr(activations, Eigen::VectorXd::Ones(n), targets);
  PeriodicDmp dmp(params, std::move(weights), goal, omega_rad_per_s, 1.0);
  PeriodicDmpState state = dmp.initial_state(samples.row(0).transpose(), 0.0);
  state.z = der.velocity.row(0).transpose() * inv_omega;
  return PeriodicDmpFit{std::move(dmp), std::move(state), std::move(der), std::move(targets)};
}

void periodic_learning_target(const PeriodicDmp& dmp, const Eigen::Ref<const Eigen::VectorXd>& y,
                              const Eigen::Ref<const Eigen::VectorXd>& yd,
                              const Eigen::Ref<const Eigen::VectorXd>& ydd,
                              Eigen::Ref<Eigen::VectorXd> target) {
  assert(y.size() == dmp.dofs() && yd.size() == dmp.dofs() && ydd.size() == dmp.dofs() &&
         target.size() == dmp.dofs());
  const double inv_omega = 1.0 / dmp.omega_rad_per_s();
  const double az = dmp.params().alpha_z;
  const double bz = dmp.params().beta_z;
  target = inv_omega * inv_omega * ydd - az * (bz * (dmp.goal() - y) - inv_omega * yd);
}

}  // namespace tandem
