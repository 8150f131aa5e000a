#pragma once

#include <Eigen/Core>

namespace tandem {

/// Parameters of sampled iterative learning control (P3 eq 9-10).
struct IlcParams {
  /// Number M of grid points over the trial's progress s in [0, 1] (>= 2). The learned signal is
  /// stored at s_k = k / (M - 1): trials are timed by the phase, so they may differ in duration.
  int samples = 200;
  /// Q, the constant robustness filter, in (0, 1] (P3 uses 0.99).
  double q = 0.99;
  /// L, the learning gain, > 0 (command units per error unit).
  double learning_gain = 1e-3;
  /// C, the current-iteration feedback gain, >= 0. 0 gives standard ILC (eq 9); > 0 gives
  /// current-iteration ILC (eq 10), which also applies C e_{l+1}(k) within the trial.
  double feedback_gain = 0.0;
  /// d >= 0, the lead in grid points of the error used for learning, e_l(k + d).
  int delay_samples = 1;

  /// Throws InputError "ilc.<field> must be ..., got ...".
  void validate() const;
};

/// Iterative learning control on a phase grid (P3 eq 9-10), one object per arm with D DOFs.
///
/// Trial l applies u_l(s) = C e_l(s) + s_{l-1}(s) and, after the trial, learns
///   s_l(k) = Q (u_l(k) + L e_l(k + d)),   k = 0 .. M-1,
/// where u_l(k) and e_l(k) are the applied command and the error at grid point k. With C = 0 this
/// is u_{l+1}(k) = Q (u_l(k) + L e_l(k + d)) (eq 9). The error is e = desired - actual (e.g.
/// F_d - F_m in N); u is added to the commanded position (P3 eq 8). Samples falling on one grid
/// point are averaged; grid points a trial skipped are linearly interpolated from their
/// neighbours; e_l(k + d) beyond the end of the trial is taken as e_l(M - 1).
class Ilc {
 public:
  /// @p dofs D >= 1. Throws InputError for invalid parameters.
  Ilc(int dofs, const IlcParams& params);

  /// One control tick of the running trial at progress @p progress (clamped to [0, 1]; e.g.
  /// 1 - x for a discrete DMP phase x, or t / T_trial). @p error e (size D). Writes the command
  /// u = C e + s(progress) into @p command (size D) and records u and e for finish_trial(). Does
  /// not allocate.
  void step(double progress, const Eigen::Ref<const Eigen::VectorXd>& error,
            Eigen::Ref<Eigen::VectorXd> command);

  /// As step(), with the feedback part of the command given by the caller in place of C e (a PI
  /// admittance law, P3 eq 16): writes u = @p feedback + s(progress) into @p command and records
  /// u and e, so that the next trial learns s_l(k) = Q (u_l(k) + L e_l(k + d)) with the feedback
  /// the trial applied (eq 10, 13). feedback_gain is not used. Does not allocate.
  void step(double progress, const Eigen::Ref<const Eigen::VectorXd>& error,
            const Eigen::Ref<const Eigen::VectorXd>& feedback, Eigen::Ref<Eigen::VectorXd> command);

  /// The learned feed-forward s(progress), linearly interpolated on the grid. Does not allocate.
  void feedforward(double progress, Eigen::Ref<Eigen::VectorXd> out) const;

  /// Ends the trial: applies the learning law to the recorded samples and clears them. A trial
  /// without any step() leaves the feed-forward unchanged. Does not allocate.
  void finish_trial();

  /// Learned feed-forward at the grid points, M x D.
  const Eigen::MatrixXd& feedforward_samples() const { return feedforward_; }
  const IlcParams& params() const { return params_; }
  int dofs() const { return static_cast<int>(feedforward_.cols()); }
  /// Number of finished trials.
  int trials() const { return trials_; }
  /// Forgets everything learned.
  void reset();

 private:
  int grid_index(double progress) const;
  // Fills unvisited grid rows of `values` by linear interpolation between visited ones.
  void fill_unvisited(Eigen::MatrixXd& values) const;

  IlcParams params_;
  Eigen::MatrixXd feedforward_;  // s_l, M x D
  Eigen::MatrixXd command_sum_;  // sum of u over the samples of each grid point
  Eigen::MatrixXd error_sum_;    // sum of e
  Eigen::VectorXi counts_;
  int trials_ = 0;
};

}  // namespace tandem
