#pragma once

#include <Eigen/Core>

#include "tandem/primitives/basis.hpp"
#include "tandem/primitives/ilwr.hpp"
#include "tandem/primitives/periodic_dmp.hpp"

namespace tandem {

/// How a periodic DMP adapts its path to keep a desired contact force (P1 III-IV).
enum class ForceAdaptationMethod {
  /// Change the reference: y_ref = y0 + s (int k_p (F0 - F) dt + k_d (F0 - F)) (eq 10-13) and
  /// learn it with the DMP's ILWR through the learning target of eq 6.
  kVelocityResolved,
  /// Replace the ILWR error by e = s k_l (F0 - F) (eq 14).
  kDirect,
  /// Replace the ILWR error by the forcing-term change that moves the path by the displacement
  /// delta = s k_l (F0 - F): e = delta'' / Omega^2 + alpha_z delta' / Omega + alpha_z beta_z delta
  /// (eq 16, see ForceAdaptation).
  kDiff,
};

/// "velocity_resolved", "direct" or "diff".
const char* force_adaptation_method_name(ForceAdaptationMethod method);
/// Parses a name written by force_adaptation_method_name(); throws InputError naming `where`, the
/// accepted names and what came.
ForceAdaptationMethod parse_force_adaptation_method(const char* name, const char* where);

/// Parameters of ForceAdaptation. Forces are the pressing force along the adapted DOF in N
/// (positive when pressing).
struct ForceAdaptationParams {
  ForceAdaptationMethod method = ForceAdaptationMethod::kDirect;
  /// Index of the adapted DMP DOF (the pressing direction), in [0, D).
  int dof = 0;
  /// s = +1 if moving the DOF towards + presses harder, -1 if towards - does (e.g. z up, pressing
  /// down on a table).
  double pressing_sign = 1.0;
  /// k_p > 0 of eq 10 in m / (N s) (velocity-resolved).
  double force_gain_m_per_n_s = 1e-3;
  /// k_d >= 0 of eq 12-13 in m / N (velocity-resolved).
  double derivative_gain_m_per_n = 0.0;
  /// k_l > 0 of Direct (eq 14), in forcing-term units per N.
  double direct_gain_per_n = 1.0;
  /// k_l > 0 of Diff (eq 16), in m / N: the path displacement per N of force error; 1 / k_env
  /// would correct the whole error at once, about half of it is a robust choice.
  double diff_gain_m_per_n = 1e-3;
  /// k_fb >= 0 of the acceleration-level feedback d(F) = s k_fb (F0 - F) (eq 15), forcing-term
  /// units per N; see acceleration_feedback().
  double feedback_gain = 0.0;
  /// Time constant >= 0 (s) of the first-order low-pass on the finite-difference derivatives
  /// (Diff: delta', delta''; velocity-resolved: y_ref', y_ref''); 0 disables it.
  double derivative_filter_s = 0.0;
  /// ILWR forgetting factor lambda in (0, 1].
  double forgetting = 1.0;
  /// ILWR initial P_i (> 0).
  double initial_p = 1.0;
  /// Lower bound on every P_i (>= 0; > 0 for Direct and Diff, which stop adapting when P_i -> 0,
  /// P1 IV).
  double p_floor = 0.1;

  /// Throws InputError "force_adaptation.<field> must be ..., got ...".
  void validate() const;
};

/// Online force adaptation of one DOF of a periodic DMP (P1 III-IV), one object per arm.
///
/// Each control tick, after measuring the force and before stepping the DMP, call step(): it
/// updates the DOF's weights through per-kernel ILWR (eq 7-8, the ILWR's own P recursion with
/// forgetting and floor) and writes them into the DMP (PeriodicDmp::set_weights, no allocation).
///  - kVelocityResolved: the reference y_ref = y0 + s (int k_p (F0 - F) dt + k_d (F0 - F)) (eq 13)
///    starts at the DMP position of the first step; its derivatives are finite differences over
///    dt (optionally low-passed); f_targ follows eq 6 and is the ILWR target (eq 9).
///  - kDirect: eq 7 with the error e = s k_l (F0 - F) (eq 14) in place of eq 9.
///  - kDiff: eq 7 with e = delta'' / Omega^2 + alpha_z delta' / Omega + alpha_z beta_z delta,
///    delta = s k_l (F0 - F): the change of the eq 6 target that moves the path by delta, so that
///    the DMP's double integration of f no longer delays the correction (eq 16). The paper writes
///    delta' and delta'' through the robot velocity and acceleration of the simulated elastic
///    environment (k_2 y' with k_2 y_bar = k_l k_env (y0 - y)); here they are finite differences
///    of delta from the measured force, which equal that model for a still surface and also hold
///    for a moving or sloped one.
/// The other DOFs' weights are not touched (they are read back from the DMP each step, so another
/// learner such as Coaching may adapt them).
class ForceAdaptation {
 public:
  /// Throws InputError for invalid parameters or a DOF index outside the DMP.
  ForceAdaptation(const PeriodicDmp& dmp, const ForceAdaptationParams& params);

  /// One tick of dt_s seconds: @p activation of dmp's basis at @p state.phase_rad, the desired
  /// and measured pressing forces in N. Updates and writes dmp's weights. No allocation.
  void step(PeriodicDmp& dmp, const PeriodicDmpState& state, const BasisActivation& activation,
            double desired_force_n, double measured_force_n, double dt_s);

  /// d(F) = s k_fb (F0 - F) (eq 15), to add to the acceleration coupling of the adapted DOF.
  double acceleration_feedback(double desired_force_n, double measured_force_n) const;

  /// The ILWR error e_j of the last step (Direct, Diff) or f_targ - f (velocity-resolved).
  double last_error() const { return last_error_; }
  /// Velocity-resolved: the current reference y_ref (units of the DOF); otherwise 0.
  double reference() const { return reference_; }
  const Ilwr& regression() const { return ilwr_; }
  const ForceAdaptationParams& params() const { return params_; }

 private:
  ForceAdaptationParams params_;
  Ilwr ilwr_;               // one DOF: the adapted column of the DMP weights
  Eigen::VectorXd target_;  // 1, ILWR target (velocity-resolved) or error e_j (Direct, Diff)
  bool started_ = false;
  double start_ = 0.0;         // y0
  double integral_ = 0.0;      // int k_p (F0 - F) dt
  double reference_ = 0.0;     // y_ref
  double signal_ = 0.0;        // last delta (Diff) or y_ref (velocity-resolved)
  double rate_ = 0.0;          // filtered first derivative
  double acceleration_ = 0.0;  // filtered second derivative
  double last_error_ = 0.0;
};

}  // namespace tandem
