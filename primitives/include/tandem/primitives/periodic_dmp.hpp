#pragma once

#include <Eigen/Core>

#include "tandem/primitives/basis.hpp"
#include "tandem/primitives/dmp_integrator.hpp"

namespace tandem {

/// Parameters of a periodic DMP (P1 eq 1-5, P2 eq 1-6). All DOFs share them.
struct PeriodicDmpParams {
  int kernels = 25;             ///< N von Mises kernels, >= 2.
  double kernel_overlap = 0.5;  ///< value at which neighbouring kernels cross, in (0, 1).
  double alpha_z = 48.0;        ///< > 0 (1/rad of phase).
  double beta_z = 12.0;         ///< > 0; alpha_z = 4 beta_z is critically damped.
  DmpIntegrator integrator = DmpIntegrator::kSemiImplicitEuler;

  /// Throws InputError naming the field, the accepted range and the value.
  void validate() const;
};

/// State of a periodic DMP with D DOFs on one phase.
struct PeriodicDmpState {
  Eigen::VectorXd y;       ///< position per DOF (units of the demonstration).
  Eigen::VectorXd z;       ///< scaled velocity per DOF: dy/dt = Omega (z + C).
  double phase_rad = 0.0;  ///< phi in [0, 2 pi).
};

/// Scratch buffers of a step, made once by PeriodicDmp::make_workspace(). After a step,
/// `activation` holds the activations at the phase the step started from as
/// Basis::evaluate_support() leaves them (sum and support; the dense psi and normalized only where
/// nothing is windowed).
struct PeriodicDmpWorkspace {
  BasisActivation activation;
  BasisActivation activation_mid;  ///< RK4 only.
  BasisActivation activation_end;  ///< RK4 only.
  Eigen::VectorXd forcing;         ///< f(phi) per DOF at the start phase.
  Eigen::VectorXd forcing_mid;
  Eigen::VectorXd forcing_end;
};

/// Periodic dynamic movement primitive, D DOFs on one shared phase (P1 eq 1-5, P2 eq 6, P1 eq 15):
///
///   dz/dt   = Omega (alpha_z (beta_z (g - y) - z) + f(phi) + d)
///   dy/dt   = Omega (z + C)
///   dphi/dt = Omega
///   f(phi)  = r sum_i w_i Gamma_i(phi) / sum_i Gamma_i(phi)
///
/// with velocity-level coupling C (P2 eq 6) and acceleration-level coupling d (P1 eq 15), both
/// per DOF. Goal g, frequency Omega, amplitude r and the weights may change between steps.
///
/// To save a DMP store params(), weights() (N x D), goal(), omega_rad_per_s(), amplitude() and
/// the state; the constructor rebuilds it from exactly these.
///
/// Stable API (used by the regression, learning and CLI code): everything public below.
class PeriodicDmp {
 public:
  /// Throws InputError if params are invalid, weights are not kernels x D, goal is not D,
  /// omega is negative or not finite, or amplitude is not finite.
  PeriodicDmp(const PeriodicDmpParams& params, Eigen::MatrixXd weights, Eigen::VectorXd goal,
              double omega_rad_per_s, double amplitude = 1.0);

  const PeriodicDmpParams& params() const { return params_; }
  const Basis& basis() const { return basis_; }
  /// Instruction set of the basis and the step's loops (default: the best the CPU has). Both
  /// paths compute the same bits; selecting one is for comparisons. Throws InputError if the CPU
  /// lacks it.
  void set_simd_path(SimdPath path) { basis_.set_simd_path(path); }
  int dofs() const { return static_cast<int>(goal_.size()); }
  int kernels() const { return params_.kernels; }

  const Eigen::MatrixXd& weights() const { return weights_; }
  const Eigen::VectorXd& goal() const { return goal_; }
  double omega_rad_per_s() const { return omega_rad_per_s_; }
  double amplitude() const { return amplitude_; }

  /// Setters copy into the existing buffers (no allocation); they throw InputError on a size
  /// mismatch or a non-finite / negative value.
  void set_weights(const Eigen::Ref<const Eigen::MatrixXd>& weights);
  /// The weights of one DOF (N kernels): the same as set_weights() with only that column
  /// changed, in O(N). Throws InputError on a bad DOF or size.
  void set_weights_column(int dof, const Eigen::Ref<const Eigen::VectorXd>& weights);
  void set_goal(const Eigen::Ref<const Eigen::VectorXd>& goal);
  void set_omega(double omega_rad_per_s);
  void set_amplitude(double amplitude);

  /// State at position y0 with z = 0 and the given phase (wrapped to [0, 2 pi)).
  PeriodicDmpState initial_state(const Eigen::Ref<const Eigen::VectorXd>& y0,
                                 double phase_rad = 0.0) const;
  PeriodicDmpWorkspace make_workspace() const;

  /// f(phi) per DOF from activations at phi: f = r W^T normalized. No allocation.
  void forcing(const BasisActivation& activation, Eigen::Ref<Eigen::VectorXd> f) const;

  /// dy/dt = Omega z per DOF (without coupling).
  void velocity(const PeriodicDmpState& state, Eigen::Ref<Eigen::VectorXd> yd) const;

  /// One step of dt_s seconds without coupling. No allocation.
  void step(PeriodicDmpState& state, double dt_s, PeriodicDmpWorkspace& ws) const;
  /// One step with velocity coupling C and acceleration coupling d (both D). No allocation.
  void step(PeriodicDmpState& state, double dt_s, PeriodicDmpWorkspace& ws,
            const Eigen::Ref<const Eigen::VectorXd>& coupling_velocity,
            const Eigen::Ref<const Eigen::VectorXd>& coupling_acceleration) const;
  /// As above, but with activations at state.phase_rad computed by the caller (shared with other
  /// DMPs or learners on the same phase); ws.activation is not written.
  void step(PeriodicDmpState& state, double dt_s, PeriodicDmpWorkspace& ws,
            const BasisActivation& activation,
            const Eigen::Ref<const Eigen::VectorXd>& coupling_velocity,
            const Eigen::Ref<const Eigen::VectorXd>& coupling_acceleration) const;

 private:
  void step_impl(PeriodicDmpState& state, double dt_s, PeriodicDmpWorkspace& ws,
                 const BasisActivation& start, const double* coupling_velocity,
                 const double* coupling_acceleration) const;

  PeriodicDmpParams params_;
  Basis basis_;
  Eigen::MatrixXd weights_;
  Eigen::MatrixXd weights_doubled_;  // D x 2N, weights_^T twice side by side: no wrap
  Eigen::VectorXd goal_;
  double omega_rad_per_s_;
  double amplitude_;
};

/// f_d = scale * sum_i w_id normalized_i over the activation's support, with `weights_doubled`
/// the transposed weights twice side by side (D x 2N) so that a support window never wraps; f has
/// D entries. Shared by the DMPs; no allocation. `path` selects the instruction set (the same
/// bits either way, see SimdPath); kAvx2 requires simd_path_supported(SimdPath::kAvx2).
void accumulate_forcing(const Eigen::MatrixXd& weights_doubled, const BasisActivation& activation,
                        double scale, double* f, SimdPath path = SimdPath::kPortable);

}  // namespace tandem
