#include "tandem/primitives/frequency.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "messages.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {

namespace {

constexpr const char* kWhere = "extract_frequency";

// Periods a record must hold for the oscillators to settle within the first pass over it (see
// run()) and for the median over cycles to leave out a few disturbed ones. Measured on three
// harmonics with 5 % noise, 0.3 to 3.5 Hz, from the default guesses, with a fractional last
// period: within 1 % from 10 periods, within 0.1 % from 16, up to 2 % with 8.
constexpr int kMinPeriods = 10;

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
  Eigen::VectorXd phases;  // per sample, of the second pass
  Eigen::VectorXd omegas;  // per sample, of the second pass
  std::vector<Eigen::Index> wraps;
  double residual_rms = 0.0;    // RMS of e over the second pass
  double base_rad_per_s = 0.0;  // median over the whole cycles of their mean frequency
  double spread = 0.0;  // interquartile range of the cycles' mean frequencies / their median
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

// The @p q quantile (0 <= q <= 1) of sorted @p values, linearly interpolated.
double quantile(const std::vector<double>& sorted, double q) {
  assert(!sorted.empty());
  const double position = q * static_cast<double>(sorted.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  const double fraction = position - static_cast<double>(below);
  return (1.0 - fraction) * sorted[below] + fraction * sorted[above];
}

// Feeds the record to the oscillator twice: backwards, to let it settle from its initial
// frequency, then, with its state mirrored in time at the first sample, forwards, which is
// recorded. Every sample is so seen by a settled oscillator (a run that only discards a settling
// head measures the tail of a non-stationary record), and the turn at the first sample leaves no
// phase jump (looping the record would put one at the seam: measured, a half-period seam moved the
// estimate by up to 18 % on 12 to 16 periods). Keeps the history of the oscillator that carries the
// base frequency at the end (the base of a pool may change during the run).
template <typename Oscillator>
Run run(Oscillator& oscillator, const Eigen::VectorXd& normalized, double dt_s) {
  const Eigen::Index n = normalized.size();
  const Eigen::Index m = count(oscillator);
  for (Eigen::Index k = n - 1; k >= 0; --k) oscillator.step(normalized[k], dt_s);
  oscillator.mirror_phase();
  Eigen::MatrixXd phases(m, n);
  Eigen::MatrixXd omegas(m, n);
  double sum_sq = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    oscillator.step(normalized[k], dt_s);
    for (Eigen::Index i = 0; i < m; ++i) {
      phases(i, k) = phase_of(oscillator, i);
      omegas(i, k) = omega_of(oscillator, i);
    }
    sum_sq += oscillator.error() * oscillator.error();
  }
  const Eigen::Index b = base(oscillator);
  Run result{phases.row(b).transpose(), omegas.row(b).transpose(), {}, 0.0, 0.0, 0.0};
  // A wrap is a drop of the phase by more than pi between two samples.
  for (Eigen::Index k = 1; k < n; ++k) {
    if (result.phases[k] < result.phases[k - 1] - std::numbers::pi) result.wraps.push_back(k);
  }
  result.residual_rms = std::sqrt(sum_sq / static_cast<double>(n));
  // The base frequency of the record is the median over its cycles of the cycle's mean
  // frequency: the mean over a cycle removes the ripple the coupling term puts on omega within a
  // cycle; the median leaves out the few cycles where a phase jump (a turn in a walk) pulls the
  // oscillator away, which a mean over the record would not.
  std::vector<double> cycle_means;
  for (std::size_t i = 1; i < result.wraps.size(); ++i) {
    const Eigen::Index begin = result.wraps[i - 1];
    cycle_means.push_back(result.omegas.segment(begin, result.wraps[i] - begin).mean());
  }
  if (!cycle_means.empty()) {
    std::sort(cycle_means.begin(), cycle_means.end());
    result.base_rad_per_s = quantile(cycle_means, 0.5);
    result.spread = (quantile(cycle_means, 0.75) - quantile(cycle_means, 0.25)) /
                    std::abs(result.base_rad_per_s);
  }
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

// @p value rounded to @p digits decimals, for messages.
std::string rounded(double value, int digits) {
  const double scale = std::pow(10.0, digits);
  return format_double(std::round(value * scale) / scale);
}

// A run counts if its base oscillator cycled at a positive frequency and had settled: the mean
// frequencies of its cycles scatter by a few percent once locked (interquartile range 3 to 5 % of
// the median on the gait recordings, under 1 % on generated signals), while an oscillator still
// drifting from its initial frequency spans a range (68 % measured, with a median that is no
// frequency of the record).
constexpr double kMaxCycleSpread = 0.15;

// A run counts only if it also models the record: the RMS of its error over the measured pass,
// in units of the record's RMS, at most this (three quarters of the variance explained). Locked
// runs leave 0.15 to 0.36 on the gait recordings and under 0.1 on generated signals with 5 %
// noise; runs that never locked (a record too short for the gains, the oscillators still
// sweeping) leave 0.88 to 1.
constexpr double kMaxResidual = 0.5;

bool cycled(const Run& r) {
  return r.wraps.size() >= 2 && r.base_rad_per_s > 0.0 && std::isfinite(r.base_rad_per_s);
}

bool usable(const Run& r) {
  return cycled(r) && r.spread <= kMaxCycleSpread && r.residual_rms <= kMaxResidual;
}

// Among the runs that model the signal about as well as the best one, the highest base
// frequency: a subharmonic lock reconstructs the signal too, a harmonic lock does not. Null if
// no run has a whole cycle.
const Run* choose(const std::vector<Run>& runs) {
  double best_residual = std::numeric_limits<double>::infinity();
  for (const Run& r : runs) {
    if (usable(r)) best_residual = std::min(best_residual, r.residual_rms);
  }
  const Run* chosen = nullptr;
  for (const Run& r : runs) {
    if (!usable(r) || r.residual_rms > 1.1 * best_residual) continue;
    if (chosen == nullptr || r.base_rad_per_s > chosen->base_rad_per_s) chosen = &r;
  }
  return chosen;
}

std::vector<Run> run_guesses(FrequencyMethod method, const FrequencyExtractionParams& params,
                             const std::vector<double>& guesses_hz,
                             const Eigen::VectorXd& normalized, double dt_s) {
  std::vector<Run> runs;
  runs.reserve(guesses_hz.size());
  for (const double guess : guesses_hz) {
    runs.push_back(run_method(method, params, guess, normalized, dt_s));
  }
  return runs;
}

// Autocorrelation of the normalized samples (zero mean, unit variance) at @p lag samples, each
// product sum divided by its number of terms (unbiased).
double autocorrelation(const Eigen::VectorXd& x, Eigen::Index lag) {
  const Eigen::Index overlap = x.size() - lag;
  return x.head(overlap).dot(x.tail(overlap)) / static_cast<double>(overlap);
}

// The largest autocorrelation over the whole lags within 10 % of @p lag (the oscillators' estimate
// of a period is that close once they lock) and the lag where it is.
std::pair<double, Eigen::Index> autocorrelation_peak(const Eigen::VectorXd& x, double lag) {
  const auto low = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(std::floor(0.9 * lag)));
  const auto high = static_cast<Eigen::Index>(std::ceil(1.1 * lag));
  std::pair<double, Eigen::Index> best{-std::numeric_limits<double>::infinity(), low};
  for (Eigen::Index l = low; l <= high && l < x.size(); ++l) {
    const double r = autocorrelation(x, l);
    if (r > best.first) best = {r, l};
  }
  return best;
}

// A record repeats after one period of its base frequency; one locked onto the k-th harmonic
// repeats only after k of the oscillator's periods. When the autocorrelation peak near k periods
// exceeds the one near one period by more than kHarmonicMargin, returns k (2 or 3) and the lag of
// that peak; else 1. For y = a sin(w t) + b sin(2 w t) the autocorrelations at the harmonic's
// period and at the base period are (b^2 - a^2) / (a^2 + b^2) and 1: the margin flags a harmonic
// lock while the base line carries more than 1.5 % of the power (a = 0.15 b is caught, a = 0.1 b
// is not). At the base period of the gait recordings the peaks near two and three periods are
// 0.02 to 0.13 lower than the one near one period (non-stationary walking), never higher. Lags
// past half the record are not tried (too few products).
constexpr double kHarmonicMargin = 0.03;

struct HarmonicCheck {
  int order = 1;
  double r_one = 0.0;          // autocorrelation peak near one period
  double r_order = 0.0;        // near `order` periods
  Eigen::Index lag_order = 0;  // lag of that peak [samples]
};

HarmonicCheck check_harmonic(const Eigen::VectorXd& normalized, double omega_rad_per_s,
                             double dt_s) {
  const double period = 2.0 * std::numbers::pi / (omega_rad_per_s * dt_s);  // samples
  const double half = 0.5 * static_cast<double>(normalized.size());
  HarmonicCheck check;
  check.r_one = autocorrelation_peak(normalized, period).first;
  check.r_order = check.r_one;
  for (int k = 2; k <= 3 && 1.1 * k * period < half; ++k) {
    const auto [r, lag] = autocorrelation_peak(normalized, k * period);
    if (r > check.r_one + kHarmonicMargin && r > check.r_order) {
      check = {k, check.r_one, r, lag};
    }
  }
  return check;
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

  const std::string where = std::string(kWhere) + " (" + method_name(method) + ")";
  const double duration_s = dt_s * static_cast<double>(n);
  // Zero stands for "as given" when there are no guesses.
  const std::vector<double> guesses =
      params.guesses_hz.empty() ? std::vector<double>{0.0} : params.guesses_hz;
  std::vector<Run> runs = run_guesses(method, params, guesses, normalized, dt_s);
  const Run* chosen = choose(runs);
  const auto require_settled = [&](const Run* r, const std::vector<Run>& all) {
    if (r == nullptr) {
      std::size_t most_wraps = 0;
      const Run* best = nullptr;
      for (const Run& each : all) {
        most_wraps = std::max(most_wraps, each.wraps.size());
        if (cycled(each) && (best == nullptr || each.residual_rms < best->residual_rms)) {
          best = &each;
        }
      }
      if (best == nullptr) {
        throw InputError(where + ": the oscillator phase wrapped " + std::to_string(most_wraps) +
                         " time(s) over " + std::to_string(n) + " samples (" +
                         rounded(duration_s, 2) + " s); expected a demonstration of at least " +
                         std::to_string(kMinPeriods) + " periods");
      }
      throw InputError(where + ": the oscillators did not lock onto the record of " +
                       rounded(duration_s, 2) + " s (the best run leaves " +
                       rounded(best->residual_rms, 2) + " of its RMS unexplained, at most " +
                       rounded(kMaxResidual, 2) + " expected, with cycle frequencies " +
                       rounded(100.0 * best->spread, 0) + " % apart, at most " +
                       rounded(100.0 * kMaxCycleSpread, 0) +
                       " % expected); expected a periodic demonstration of at least " +
                       std::to_string(kMinPeriods) + " periods");
    }
    const double base_hz = r->base_rad_per_s / (2.0 * std::numbers::pi);
    const double periods = duration_s * base_hz;
    if (periods < static_cast<double>(kMinPeriods)) {
      throw InputError(where + ": the record holds " + rounded(periods, 1) + " periods of the " +
                       rounded(base_hz, 4) + " Hz found (" + rounded(duration_s, 2) +
                       " s); expected at least " + std::to_string(kMinPeriods) + " periods (" +
                       rounded(kMinPeriods / base_hz, 2) + " s) for the oscillators to settle");
    }
  };
  require_settled(chosen, runs);
  // A lock onto a harmonic (its line the strongest, the base line too weak to pull an oscillator)
  // is caught by the autocorrelation, and the oscillators start again at the base frequency it
  // points to; if they still lock onto the harmonic, the record is refused.
  const HarmonicCheck check = check_harmonic(normalized, chosen->base_rad_per_s, dt_s);
  if (check.order > 1) {
    const double harmonic_hz = chosen->base_rad_per_s / (2.0 * std::numbers::pi);
    const double base_hz = 1.0 / (static_cast<double>(check.lag_order) * dt_s);
    runs = run_guesses(method, params, {base_hz}, normalized, dt_s);
    chosen = choose(runs);
    require_settled(chosen, runs);
    if (check_harmonic(normalized, chosen->base_rad_per_s, dt_s).order > 1) {
      throw InputError(
          where + ": the oscillators lock onto " + rounded(harmonic_hz, 4) +
          " Hz, but the record repeats only after " + std::to_string(check.order) +
          " of its periods (autocorrelation " + rounded(check.r_one, 2) + " at one, " +
          rounded(check.r_order, 2) + " at " + std::to_string(check.order) +
          "): it is a harmonic of " + rounded(base_hz, 4) +
          " Hz, whose line is too weak for the oscillators to hold; expected a record whose base "
          "frequency carries a line of its own");
    }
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
  estimate.frequency_rad_per_s = chosen->base_rad_per_s;
  estimate.frequency_hz = estimate.frequency_rad_per_s / (2.0 * std::numbers::pi);
  estimate.frequency_spread = (period.maxCoeff() - period.minCoeff()) / period.mean();
  estimate.phase_rad = phases[n - 1];
  return estimate;
}

}  // namespace tandem
