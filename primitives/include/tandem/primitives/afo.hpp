#pragma once

#include <Eigen/Core>
#include <numbers>

namespace tandem {

/// Parameters of one adaptive frequency oscillator with an adaptive Fourier series (Petric 2011).
struct AdaptiveFourierOscillatorParams {
  /// Coupling strength K of the phase and frequency adaptation [1/s per unit of signal]. The
  /// defaults suit signals of unit amplitude (extract_frequency() normalizes to unit RMS); larger
  /// K adapts faster but makes the frequency estimate noisier.
  double coupling = 5.0;
  /// Learning rate eta of the Fourier coefficients [1/s].
  double learning_rate = 1.0;
  /// Number M of harmonics of the series (>= 1); coefficients c = 0..M.
  int harmonics = 10;
  /// Initial frequency omega(0) [rad/s], > 0; the oscillator locks onto a component near it.
  double initial_frequency_rad_per_s = 6.283185307179586;
  /// Initial phase phi(0) [rad].
  double initial_phase_rad = 0.0;

  /// Throws InputError naming the offending field.
  void validate() const;
};

/// One adaptive frequency oscillator with an adaptive Fourier series (Righetti/Buchli AFO,
/// Petric 2011), integrated by explicit Euler:
///   y_hat = sum_{c=0..M} alpha_c cos(c phi) + beta_c sin(c phi),   e = y - y_hat,
///   phi'   = omega - K e sin(phi),   omega' = -K e sin(phi),
///   alpha_c' = eta cos(c phi) e,     beta_c'  = eta sin(c phi) e.
/// After convergence omega is the base frequency of y, phi its phase and the series reconstructs
/// one period of y as a function of phi.
class AdaptiveFourierOscillator {
 public:
  explicit AdaptiveFourierOscillator(AdaptiveFourierOscillatorParams params = {});

  /// Advances by @p dt_s [s] (> 0) with the sample @p y. No allocation.
  void step(double y, double dt_s);

  /// Base frequency omega [rad/s].
  double frequency_rad_per_s() const { return omega_; }
  /// Base frequency [Hz].
  double frequency_hz() const;
  /// Phase phi [rad], wrapped to [0, 2 pi).
  double phase_rad() const { return phi_; }
  /// Error e = y - y_hat of the last step (before its update).
  double error() const { return error_; }
  /// Fourier series at the current phase.
  double reconstruction() const { return evaluate(phi_); }
  /// Fourier series at @p phase_rad.
  double evaluate(double phase_rad) const;
  /// alpha_c, c = 0..M (alpha_0 is the offset).
  const Eigen::VectorXd& cosine_coefficients() const { return alpha_; }
  /// beta_c, c = 0..M (beta_0 stays 0).
  const Eigen::VectorXd& sine_coefficients() const { return beta_; }
  const AdaptiveFourierOscillatorParams& params() const { return params_; }

  /// Mirrors the state in time, phi -> -phi and beta_c -> -beta_c (omega and alpha_c kept), so
  /// that the series that reconstructed y(t) reconstructs y(-t): after a record played backwards,
  /// the oscillator goes on forwards from its first sample without a phase jump.
  void mirror_phase();

  /// Back to the initial frequency and phase with zero coefficients.
  void reset();

 private:
  AdaptiveFourierOscillatorParams params_;
  double phi_ = 0.0;
  double omega_ = 0.0;
  double error_ = 0.0;
  Eigen::VectorXd alpha_;
  Eigen::VectorXd beta_;
  Eigen::VectorXd cos_;  // cos(c phi) of the current step
  Eigen::VectorXd sin_;  // sin(c phi) of the current step
};

/// Parameters of a pool of adaptive frequency oscillators (Gams 2009).
struct AfoPoolParams {
  /// Coupling strength K [1/s per unit of signal]; defaults suit signals of unit amplitude.
  double coupling = 5.0;
  /// Learning rate eta of the amplitudes and the offset [1/s].
  double learning_rate = 1.0;
  /// Initial frequencies [rad/s], one per oscillator (all > 0, at least one). Each oscillator
  /// locks onto a frequency component near its start, so the result depends on this spread: two
  /// oscillators on one component share its amplitude and beat, a component between two
  /// oscillators may stay uncaptured. Spacing them as (k + 1/2) times a guess of the base
  /// frequency, k = 0..5, worked for guesses from 25 % below to 25 % above the true base
  /// frequency in the tests. The default is that spread for a guess of 1 Hz.
  Eigen::VectorXd initial_frequencies_rad_per_s =
      Eigen::VectorXd::LinSpaced(6, std::numbers::pi, 11.0 * std::numbers::pi);
  /// An oscillator counts for the base frequency if |alpha_i| >= this fraction of the largest
  /// |alpha|, in [0, 1].
  double amplitude_fraction = 0.2;

  /// Throws InputError naming the offending field.
  void validate() const;
};

/// Pool of adaptive frequency phase oscillators with a shared feedback loop (Gams 2009):
///   y_hat = alpha_0 + sum_i alpha_i cos(phi_i),   e = y - y_hat,
///   phi_i' = omega_i - K e sin(phi_i),   omega_i' = -K e sin(phi_i),
///   alpha_i' = eta cos(phi_i) e,   alpha_0' = eta e.
/// Each oscillator takes one frequency component out of the signal; the base frequency is the
/// lowest positive frequency among the oscillators with a significant amplitude, and the base
/// phase is that oscillator's phase.
class AfoPool {
 public:
  explicit AfoPool(AfoPoolParams params = {});

  /// Advances by @p dt_s [s] (> 0) with the sample @p y. No allocation.
  void step(double y, double dt_s);

  /// Index of the oscillator that carries the base frequency.
  int base_index() const;
  /// Base frequency [rad/s].
  double frequency_rad_per_s() const { return omegas_[base_index()]; }
  /// Base frequency [Hz].
  double frequency_hz() const;
  /// Phase of the base oscillator [rad], in [0, 2 pi).
  double phase_rad() const { return phis_[base_index()]; }
  /// Error e = y - y_hat of the last step.
  double error() const { return error_; }
  /// y_hat at the current phases.
  double reconstruction() const;
  const Eigen::VectorXd& frequencies_rad_per_s() const { return omegas_; }
  const Eigen::VectorXd& phases_rad() const { return phis_; }
  const Eigen::VectorXd& amplitudes() const { return alphas_; }
  double offset() const { return offset_; }
  int size() const { return static_cast<int>(omegas_.size()); }
  const AfoPoolParams& params() const { return params_; }

  /// Mirrors the phases in time, phi_i -> -phi_i (frequencies and amplitudes kept): the cosines
  /// that reconstructed y(t) reconstruct y(-t), so after a record played backwards the pool goes
  /// on forwards from its first sample without a phase jump.
  void mirror_phase();

  /// Back to the initial frequencies, zero phases, amplitudes and offset.
  void reset();

 private:
  AfoPoolParams params_;
  Eigen::VectorXd phis_;
  Eigen::VectorXd omegas_;
  Eigen::VectorXd alphas_;
  double offset_ = 0.0;
  double error_ = 0.0;
};

}  // namespace tandem
