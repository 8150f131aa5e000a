#pragma once

#include <Eigen/Core>
#include <vector>

#include "tandem/primitives/afo.hpp"

namespace tandem {

/// How extract_frequency() finds the base frequency.
enum class FrequencyMethod {
  kAfoPool,     ///< pool of adaptive frequency oscillators (Gams 2009)
  kAfoFourier,  ///< one adaptive frequency oscillator with an adaptive Fourier series (Petric 2011)
};

/// Parameters of the offline frequency extraction.
struct FrequencyExtractionParams {
  /// Oscillator used by FrequencyMethod::kAfoFourier.
  AdaptiveFourierOscillatorParams fourier;
  /// Pool used by FrequencyMethod::kAfoPool.
  AfoPoolParams pool;
  /// Guesses of the base frequency [Hz], each > 0, tried in turn. For a guess g the Fourier
  /// oscillator starts at g; the pool starts at (k + 1/2) g, k = 0..5, with its coupling and
  /// learning rate multiplied by g / (1 Hz). The other fields of `fourier` and `pool` are kept.
  /// Among the runs whose RMS error e over the recorded pass is within 10 % of the smallest, the
  /// one with the highest base frequency wins (a run locked onto a subharmonic reconstructs the
  /// signal as well; one locked onto a harmonic does not). Empty: one run with `fourier` and
  /// `pool` as given. The default grid, 0.25 to 4 Hz in steps of sqrt(2), leaves every base
  /// frequency in that range within 19 % of a guess.
  std::vector<double> guesses_hz = {0.25, 0.3536, 0.5, 0.7071, 1.0, 1.4142, 2.0, 2.8284, 4.0};

  /// Throws InputError naming the offending field.
  void validate() const;
};

/// Result of extract_frequency().
struct FrequencyEstimate {
  /// Base frequency [Hz] of the whole record: the median over the oscillator's cycles of its mean
  /// frequency in each cycle (robust to the few cycles a phase jump, such as a turn in a walk,
  /// disturbs; a non-stationary record gives its typical frequency, not the one at its end).
  double frequency_hz = 0.0;
  /// Base frequency [rad/s].
  double frequency_rad_per_s = 0.0;
  /// Oscillator phase at the last sample [rad], in [0, 2 pi).
  double phase_rad = 0.0;
  /// The last full period of the demonstration: samples [period_begin, period_end). It ends at
  /// the last wrap of the oscillator phase through 2 pi and is round(2 pi / (omega dt)) samples
  /// long, omega the mean frequency between the last two wraps (clipped at sample 0).
  Eigen::Index period_begin = 0;
  Eigen::Index period_end = 0;
  /// (max - min) / mean of the oscillator frequency over that period: small once converged and on
  /// a stationary signal.
  double frequency_spread = 0.0;
};

/// Base frequency of a periodic demonstration and one period cut out of it for fitting.
///
/// The samples (uniform step @p dt_s [s]) are centred and scaled to unit RMS, so the oscillator
/// gains do not depend on the signal's units, then fed sample by sample to the oscillator chosen
/// by @p method, once per guess (see FrequencyExtractionParams::guesses_hz): backwards over the
/// record to settle, then, its state mirrored in time, forwards, and the forward pass is measured.
/// If the record repeats only after 2 or 3 periods of the frequency found (its autocorrelation is
/// higher there by more than 0.03: the oscillators locked onto a harmonic whose line is the
/// strongest), the oscillators start again at the base frequency the autocorrelation gives.
///
/// Throws InputError if dt_s is not finite and > 0, if there are fewer than 3 samples, if a sample
/// is not finite (naming its index), if the samples are constant, if the oscillator phase did not
/// wrap twice in any run, if no run locked onto the record (a run counts if it leaves at most half
/// of the record's RMS unexplained and the mean frequencies of its cycles are within 15 %,
/// interquartile, of their median), if the record holds fewer than 10 periods of the frequency
/// found (the message gives the periods and the duration needed), or if the oscillators still lock
/// onto a harmonic when started at the base frequency (the message names both frequencies).
FrequencyEstimate extract_frequency(const Eigen::Ref<const Eigen::VectorXd>& samples, double dt_s,
                                    FrequencyMethod method,
                                    const FrequencyExtractionParams& params);
/// extract_frequency() with the default FrequencyExtractionParams.
FrequencyEstimate extract_frequency(const Eigen::Ref<const Eigen::VectorXd>& samples, double dt_s,
                                    FrequencyMethod method);

}  // namespace tandem
