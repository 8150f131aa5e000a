#pragma once

#include <Eigen/Core>

#include "tandem/primitives/basis.hpp"
#include "tandem/primitives/dmp_integrator.hpp"

namespace tandem {

/// Parameters of a discrete (point-to-point) DMP (P3 eq 1-5). All DOFs share them.
struct DiscreteDmpParams {
  int kernels = 25;             ///< N Gaussian kernels, >= 2.
  double kernel_overlap = 0.5;  ///< value at which neighbouring kernels cross, in (0, 1).
  double alpha_z = 48.0;        ///< > 0.
  double beta_z = 12.0;         ///< > 0; alpha_z = 4 beta_z is critically damped.
  double alpha_x = 2.0;         ///< > 0; phase decay, x(tau) = exp(-alpha_x).
  /// Scale the forcing term by (g - y0) per DOF, so that changing goal or start scales the
  /// movement; false uses P3 eq 4 as written (f = x sum w Psi / sum Psi).
  bool amplitude_scaling = true;
  DmpIntegrator integrator = DmpIntegrator::kSemiImplicitEuler;

  /// Throws InputError naming the field, the accepted range and the value.
  void validate() const;
};

/// State of a discrete DMP with D DOFs on one phase.
struct DiscreteDmpState {
  Eigen::VectorXd y;  ///< position per DOF (units of the demonstration).
  Eigen::VectorXd z;  ///< scaled velocity per DOF: tau dy/dt = z + C.
  double x = 1.0;     ///< phase, decays from 1 towards 0.
};

/// Scratch buffers of a step, made once by DiscreteDmp::make_workspace(). After a step,
/// `activation` holds the kernel activations at the phase the step started from.
struct DiscreteDmpWorkspace {
  BasisActivation activation;
  BasisActivation activation_mid;  ///< RK4 only.
  BasisActivation activation_end;  ///< RK4 only.
  Eigen::VectorXd forcing;
  Eigen::VectorXd forcing_mid;
  Eigen::VectorXd forcing_end;
};

/// Discrete dynamic movement primitive, D DOFs on one shared phase (P3 eq 1-5; eq 1 read with
/// beta_z (g - y), the published "(g - z)" being a typo):
///
///   tau dz/dt = alpha_z (beta_z (g - y) - z) + f(x) + d
///   tau dy/dt = z + C
///   tau dx/dt = -alpha_x x
///   f(x)      = x (g - y0) sum_i w_i Psi_i(x) / sum_i Psi_i(x)   ((g - y0) only with
///                                                                  amplitude_scaling)
///
/// with velocity coupling C and acceleration coupling d, both per DOF. The phase is integrated
/// exactly (x <- x exp(-alpha_x dt / tau)), so a rollout's phase matches the fit's phase for any
/// dt. Goal, start, tau and the weights may change between steps.
///
/// To save a DMP store params(), weights() (N x D), start(), goal(), tau_s() and the state; the
/// constructor rebuilds it from exactly these.
///
/// Stable API (used by the regression, learning and CLI code): everything public below.
class DiscreteDmp {
 public:
  /// Throws InputError if params are invalid, weights are not kernels x D, start/goal are not
  /// D, or tau is not finite and > 0.
  DiscreteDmp(const DiscreteDmpParams& params, Eigen::MatrixXd weights, Eigen::VectorXd start,
              Eigen::VectorXd goal, double tau_s);

  const DiscreteDmpParams& params() const { return params_; }
  const Basis& basis() const { return basis_; }
  /// Instruction set of the basis and the step's loops (default: the best the CPU has). Both
  /// paths compute the same bits; selecting one is for comparisons. Throws InputError if the CPU
  /// lacks it.
  void set_simd_path(SimdPath path) { basis_.set_simd_path(path); }
  int dofs() const { return static_cast<int>(goal_.size()); }
  int kernels() const { return params_.kernels; }

  const Eigen::MatrixXd& weights() const { return weights_; }
  const Eigen::VectorXd& start() const { return start_; }
  const Eigen::VectorXd& goal() const { return goal_; }
  double tau_s() const { return tau_s_; }

  /// Setters copy into the existing buffers (no allocation); they throw InputError on a size
  /// mismatch or a bad value.
  void set_weights(const Eigen::Ref<const Eigen::MatrixXd>& weights);
  void set_start(const Eigen::Ref<const Eigen::VectorXd>& start);
  void set_goal(const Eigen::Ref<const Eigen::VectorXd>& goal);
  void set_tau(double tau_s);

  /// State at start() with z = 0 and x = 1.
  DiscreteDmpState initial_state() const;
  /// Writes the initial state into `state`, made by initial_state() (y and z of D DOFs): no
  /// allocation, for restarting a movement inside a control loop.
  void reset(DiscreteDmpState& state) const;
  DiscreteDmpWorkspace make_workspace() const;

  /// f(x) per DOF from activations at x. No allocation.
  void forcing(double x, const BasisActivation& activation, Eigen::Ref<Eigen::VectorXd> f) const;

  /// dy/dt = z / tau per DOF (without coupling).
  void velocity(const DiscreteDmpState& state, Eigen::Ref<Eigen::VectorXd> yd) const;

  /// One step of dt_s seconds without coupling. No allocation.
  void step(DiscreteDmpState& state, double dt_s, DiscreteDmpWorkspace& ws) const;
  /// One step with velocity coupling C and acceleration coupling d (both D). No allocation.
  void step(DiscreteDmpState& state, double dt_s, DiscreteDmpWorkspace& ws,
            const Eigen::Ref<const Eigen::VectorXd>& coupling_velocity,
            const Eigen::Ref<const Eigen::VectorXd>& coupling_acceleration) const;
  /// As above, with activations at state.x computed by the caller (shared); ws.activation is not
  /// written.
  void step(DiscreteDmpState& state, double dt_s, DiscreteDmpWorkspace& ws,
            const BasisActivation& activation,
            const Eigen::Ref<const Eigen::VectorXd>& coupling_velocity,
            const Eigen::Ref<const Eigen::VectorXd>& coupling_acceleration) const;

 private:
  void step_impl(DiscreteDmpState& state, double dt_s, DiscreteDmpWorkspace& ws,
                 const BasisActivation& start, const double* coupling_velocity,
                 const double* coupling_acceleration) const;

  DiscreteDmpParams params_;
  Basis basis_;
  Eigen::MatrixXd weights_;
  Eigen::MatrixXd weights_doubled_;  // D x 2N, weights_^T twice side by side: no wrap
  Eigen::VectorXd start_;
  Eigen::VectorXd goal_;
  double tau_s_;
};

}  // namespace tandem
