#pragma once

#include <Eigen/Core>

#include "tandem/primitives/basis.hpp"
#include "tandem/primitives/rls.hpp"

namespace tandem {

/// Parameters of recursive-regression learning control, RRILC / RRRC (P3 eq 11-15).
struct RecursiveLearningParams {
  /// Q in (0, 1] (P3: 0.99).
  double q = 0.99;
  /// L > 0, learning gain (command units per error unit; P3: 1e-3 surface, 5e-4 stirring).
  double learning_gain = 1e-3;
  /// C >= 0, feedback gain of the current error in the command (eq 12). Set 0 when the feedback
  /// lives elsewhere (e.g. an admittance law, P3 eq 16) and only the feed-forward is wanted.
  double feedback_gain = 0.0;
  /// d >= 0, delay in control ticks between a sample and its update (P3: 3 surface, 7 stirring).
  int delay_samples = 3;
  /// Forgetting factor lambda in (0, 1] of the RLS (P3: 1 surface, 0.992 stirring).
  double forgetting = 1.0;
  /// The covariance is set to this value times I (> 0) at construction and by start_cycle()
  /// (P3: 10).
  double covariance_reset = 10.0;

  /// Throws InputError "recursive.<field> must be ..., got ...".
  void validate() const;
};

/// Recursive regression learning controller for D DOFs driven by one phase (P3 eq 11-15).
///
/// The feed-forward sigma(x) = sum_i w_i Psi_i(x) / sum_i Psi_i(x) (eq 11) is encoded over the
/// DMP's kernels; with Gaussian kernels (discrete phase) this is RRILC, with von Mises kernels
/// (periodic phase) RRRC. Each tick k it
///  1. updates the weights at the delayed sample k - d by RLS (eq 15) with features a(k - d) (the
///     normalized activations) and target Q (sigma(x(k - d)) + C e(k - d) + L e(k)), i.e. eq 14
///     with e(k - d + d) = e(k), the newest error;
///  2. returns the command u(k) = C e(k) + sigma(x(k)) (eq 12) with the updated weights, so the
///     learning acts within the running cycle.
/// The error is e = desired - actual (e.g. F_d - F_m in N); u is added to the commanded position
/// (P3 eq 8, 16, 17). All DOFs share one covariance (same features): O(N^2) per tick plus O(N)
/// per DOF, independent of the trial duration (the phase times it).
class RecursiveLearning {
 public:
  /// @p kernels N >= 1 (as the DMP basis), @p dofs D >= 1. Throws InputError.
  RecursiveLearning(int kernels, int dofs, const RecursiveLearningParams& params);

  /// One control tick: @p activation of the DMP basis at the current phase (the normalized
  /// activations are the RLS features), @p error e(k) (size D). Writes u(k) (size D) into
  /// @p command. Does not allocate.
  void step(const BasisActivation& activation, const Eigen::Ref<const Eigen::VectorXd>& error,
            Eigen::Ref<Eigen::VectorXd> command);

  /// As step(), with the feedback part of the command given by the caller in place of C e (a PI
  /// admittance law, P3 eq 16): the target of the delayed sample is
  /// Q (sigma(x(k - d)) + feedback(k - d) + L e(k)) and the command u(k) = feedback(k) +
  /// sigma(x(k)). feedback_gain is not used. @p command may alias @p feedback. Does not allocate.
  void step(const BasisActivation& activation, const Eigen::Ref<const Eigen::VectorXd>& error,
            const Eigen::Ref<const Eigen::VectorXd>& feedback, Eigen::Ref<Eigen::VectorXd> command);

  /// sigma(x) at @p activation into @p out (size D). Does not allocate.
  void feedforward(const BasisActivation& activation, Eigen::Ref<Eigen::VectorXd> out) const;

  /// Start of a learning cycle: covariance back to covariance_reset * I, weights kept (P3).
  void start_cycle();

  /// End of a discrete trial (RRILC): the last d samples, still waiting for e(k + d), are updated
  /// with the trial's last error in its place, and the delay line is cleared so the next trial
  /// does not mix with this one. Periodic use (RRRC) calls only start_cycle() per period. Does not
  /// allocate.
  void finish_trial();

  /// Weights w, N x D.
  const Eigen::MatrixXd& weights() const { return rls_.weights(); }
  const Rls& regression() const { return rls_; }
  const RecursiveLearningParams& params() const { return params_; }
  int dofs() const { return rls_.outputs(); }
  int kernels() const { return rls_.features(); }

 private:
  // RLS update of the sample in ring slot `slot` with lead error `lead_error`.
  void learn(int slot, const Eigen::Ref<const Eigen::VectorXd>& lead_error);

  RecursiveLearningParams params_;
  Rls rls_;
  Eigen::MatrixXd features_;   // N x (d + 1) ring of normalized activations
  Eigen::MatrixXd errors_;     // D x (d + 1) ring of errors
  Eigen::MatrixXd feedbacks_;  // D x (d + 1) ring of the feedback applied with them
  Eigen::VectorXd sigma_;      // scratch, D
  Eigen::VectorXd target_;     // scratch, D
  int next_slot_ = 0;          // ring slot of the next sample
  int pending_ = 0;            // samples in the ring not yet learned (<= d + 1)
};

/// RRILC: RecursiveLearning with the Gaussian kernels of a discrete DMP.
using Rrilc = RecursiveLearning;
/// RRRC: RecursiveLearning with the von Mises kernels of a periodic DMP.
using Rrrc = RecursiveLearning;

}  // namespace tandem
