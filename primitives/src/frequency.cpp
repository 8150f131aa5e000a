#include "tandem/primitives/frequency.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "messages.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {

namespace {


constexpr const char* kWhere = "extract_frequency";

const char* method_name(FrequencyMethod method) {
  switch (method) {
    case FrequencyMethod::kAfoPool:
      return "afo-pool";
    case FrequencyMethod::kAfoFourier:
      return "afo-fourier";
  }
  return "unknown";
}

// One run of an oscillator over the normalized samples.
struct Run {
  Eigen::VectorXd phases;  // per sample
  Eigen::VectorXd omegas;  // per sample
  std::vector<Eigen::Index> wraps;
  double residual_rms = 0.0;  // RMS of e over the last quarter of the samples
};

// The phase and frequency of oscillator i of a pool, or of the single oscillator.
double phase_of(const AfoPool& pool, Eigen::Index i) { return pool.phases_rad()[i]; }
double omega_of(const AfoPool& pool, Eigen::Index i) { return pool.frequencies_rad_per_s()[i]; }
Eigen::Index count(const AfoPool& pool) { return pool.size(); }
Eigen::Index base(const AfoPool& pool) { return pool.base_index(); }
double phase_of(const AdaptiveFourierOscillator& afo, Eigen::Index) { return afo.phase_rad(); }
double omega_of(const AdaptiveFourierOscillator& afo, Eigen::Index) {
  return afo.frequency_rad_per_s();
}
Eigen::Index count(const AdaptiveFourierOscillator&) { return 1; }
Eigen::Index base(const AdaptiveFourierOscillator&) { return 0; }

// Records every oscillator's phase and frequency, then keeps the history of the oscillator that
// carries the base frequency at the end (the base of a pool may change during the run).
template <typename Oscillator>
Run run(Oscillator& oscillator, const Eigen::VectorXd& normalized, double dt_s) {
  const Eigen::Index n = normalized.size();
  const Eigen::Index m = count(oscillator);
  Eigen::MatrixXd phases(m, n);
  Eigen::MatrixXd omegas(m, n);
  const Eigen::Index tail_begin = n - std::max<Eigen::Index>(1, n / 4);
  double sum_sq = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    oscillator.step(normalized[k], dt_s);
    for (Eigen::Index i = 0; i < m; ++i) {
      phases(i, k) = phase_of(oscillator, i);
      omegas(i, k) = omega_of(oscillator, i);
    }
    if (k >= tail_begin) sum_sq += oscillator.error() * oscillator.error();
  }
  const Eigen::Index b = base(oscillator);
  Run result{phases.row(b).transpose(), omegas.row(b).transpose(), {}, 0.0};
  // A wrap is a drop of the phase by more than pi between two samples.
  for (Eigen::Index k = 1; k < n; ++k) {
    if (result.phases[k] < result.phases[k - 1] - std::numbers::pi) result.wraps.push_back(k);
  }
  result.residual_rms = std::sqrt(sum_sq / static_cast<double>(n - tail_begin));
  return result;
}

Run run_method(FrequencyMethod method, const FrequencyExtractionParams& params, double guess_hz,
               const Eigen::VectorXd& normalized, double dt_s) {
  if (method == FrequencyMethod::kAfoPool) {
    AfoPoolParams pool_params = params.pool;
    if (guess_hz > 0.0) {
      // The pool's gains scale with the guess (the defaults suit 1 Hz): a slow signal needs a
      // gentler coupling (measured: the pool missed 0.3 Hz with the 1 Hz gains).
      pool_params.coupling *= guess_hz;
      pool_params.learning_rate *= guess_hz;
      pool_params.initial_frequencies_rad_per_s =
          2.0 * std::numbers::pi * guess_hz *
          (Eigen::VectorXd::LinSpaced(6, 0.0, 5.0).array() + 0.5);
    }
    AfoPool pool(pool_params);
    return run(pool, normalized, dt_s);
  }
  AdaptiveFourierOscillatorParams fourier_params = params.fourier;
  if (guess_hz > 0.0) {
    fourier_params.initial_frequency_rad_per_s = 2.0 * std::numbers::pi * guess_hz;
  }
  AdaptiveFourierOscillator oscillator(fourier_params);
  return run(oscillator, normalized, dt_s);
}

}  // namespace

void FrequencyExtractionParams::validate() const {
  fourier.validate();
  pool.validate();
  for (std::size_t i = 0; i < guesses_hz.size(); ++i) {
    if (!(guesses_hz[i] > 0.0) || !std::isfinite(guesses_hz[i])) {
      throw InputError("FrequencyExtractionParams: 'guesses_hz[" + std::to_string(i) +
                       "]' must be finite and > 0, got " + format_double(guesses_hz[i]));
    }
  }
}

FrequencyEstimate extract_frequency(const Eigen::Ref<const Eigen::VectorXd>& samples, double dt_s,
                                    FrequencyMethod method) {
  const FrequencyExtractionParams params;
  return extract_frequency(samples, dt_s, method, params);
}

FrequencyEstimate extract_frequency(const Eigen::Ref<const Eigen::VectorXd>& samples, double dt_s,
                                    FrequencyMethod method,
                                    const FrequencyExtractionParams& params) {
  params.validate();
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw InputError(std::string(kWhere) + ": dt_s must be finite and > 0, got " +
                     format_double(dt_s));
  }
  const Eigen::Index n = samples.size();
  if (n < 3) {
    throw InputError(std::string(kWhere) + ": expected at least 3 samples, got " +
                     std::to_string(n));
  }
  for (Eigen::Index k = 0; k < n; ++k) {
    if (!std::isfinite(samples[k])) {
      throw InputError(std::string(kWhere) + ": sample " + std::to_string(k) +
                       " must be finite, got " + format_double(samples[k]));
    }
  }
  const double mean = samples.mean();
  const double rms = std::sqrt((samples.array() - mean).square().mean());
  if (!(rms > 0.0)) {
    throw InputError(std::string(kWhere) + ": samples are constant (" + format_double(mean) +
                     "); expected a periodic signal");
  }
  const Eigen::VectorXd normalized = (samples.array() - mean) / rms;

  // Zero stands for "as given" when there are no guesses.
  const std::vector<double> guesses =
      params.guesses_hz.empty() ? std::vector<double>{0.0} : params.guesses_hz;
  std::vector<Run> runs;
  runs.reserve(guesses.size());
  std::size_t most_wraps = 0;
  double best_residual = std::numeric_limits<double>::infinity();
  for (const double guess : guesses) {
    runs.push_back(run_method(method, params, guess, normalized, dt_s));
    const Run& r = runs.back();
    most_wraps = std::max(most_wraps, r.wraps.size());
    if (r.wraps.size() >= 2 && r.omegas[n - 1] > 0.0 && std::isfinite(r.omegas[n - 1])) {
      best_residual = std::min(best_residual, r.residual_rms);
    }
  }
  if (!std::isfinite(best_residual)) {
    throw InputError(std::string(kWhere) + " (" + method_name(method) + "): the oscillator phase " +
                     "wrapped " + std::to_string(most_wraps) + " time(s) over " +
                     std::to_string(n) + " samples (" +
                     format_double(dt_s * static_cast<double>(n)) +
                     " s); expected a demonstration of several periods");
  }
  // Among the runs that model the signal about as well as the best one, the highest base
  // frequency: a subharmonic lock reconstructs the signal too, a harmonic lock does not.
  const Run* chosen = nullptr;
  for (const Run& r : runs) {
    if (r.wraps.size() < 2 || !(r.omegas[n - 1] > 0.0) || !std::isfinite(r.omegas[n - 1])) {
      continue;
    }
    if (r.residual_rms > 1.1 * best_residual) continue;
    if (chosen == nullptr || r.omegas[n - 1] > chosen->omegas[n - 1]) chosen = &r;
  }
  const Eigen::VectorXd& phases = chosen->phases;
  const Eigen::VectorXd& omegas = chosen->omegas;
  const std::vector<Eigen::Index>& wraps = chosen->wraps;

  // The period ends at the last wrap of the phase; its length follows the mean frequency between
  // the last two wraps, which is steadier than the wrap-to-wrap time (the coupling term makes the
  // phase rate jitter, most for slow signals).
  const Eigen::Index last = wraps.back();
  const Eigen::Index previous = wraps[wraps.size() - 2];
  const double omega = omegas.segment(previous, last - previous).mean();
  const auto length =
      static_cast<Eigen::Index>(std::lround(2.0 * std::numbers::pi / (omega * dt_s)));
  FrequencyEstimate estimate;
  estimate.period_end = last;
  estimate.period_begin = std::max<Eigen::Index>(0, last - length);
  const auto period =
      omegas.segment(estimate.period_begin, estimate.period_end - estimate.period_begin);
  estimate.frequency_rad_per_s = period.mean();
  estimate.frequency_hz = estimate.frequency_rad_per_s / (2.0 * std::numbers::pi);
  estimate.frequency_spread =
      (period.maxCoeff() - period.minCoeff()) / estimate.frequency_rad_per_s;
  estimate.phase_rad = phases[n - 1];
  return estimate;
}

}  // namespace tandem
