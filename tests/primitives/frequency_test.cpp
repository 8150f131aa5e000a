#include "tandem/primitives/frequency.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "input_error_message.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

constexpr double kDt = 0.002;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

// A demonstration in arbitrary units: offset 50, amplitude 100, three harmonics, noise 5 (5 % of
// the base amplitude), seeded.
Eigen::VectorXd demonstration(double f0_hz, double periods, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 5.0);
  const int n = static_cast<int>(periods / f0_hz / kDt);
  Eigen::VectorXd y(n);
  const double w = kTwoPi * f0_hz;
  for (int k = 0; k < n; ++k) {
    const double t = k * kDt;
    y[k] = 50.0 +
           100.0 * (std::sin(w * t) + 0.5 * std::sin(2.0 * w * t + 0.3) +
                    0.25 * std::sin(3.0 * w * t + 1.1)) +
           noise(rng);
  }
  return y;
}

struct Case {
  FrequencyMethod method;
  double f0_hz;
  double guess_hz;
};

// One run from the given guess (no guess grid).
FrequencyExtractionParams params_for(const Case& c) {
  FrequencyExtractionParams params;
  params.guesses_hz.clear();
  params.fourier.initial_frequency_rad_per_s = kTwoPi * c.guess_hz;
  params.pool.initial_frequencies_rad_per_s =
      kTwoPi * c.guess_hz * (Eigen::VectorXd::LinSpaced(6, 0.0, 5.0).array() + 0.5);
  return params;
}

class Extraction : public ::testing::TestWithParam<Case> {};

// 25 periods: the frequency (mean over the last period) is within 0.5 %, and the cut-out period
// is the last one and has the right length. Its length is 2 pi / (omega dt) rounded, so it matches
// T / dt within the frequency error (0.5 %) plus rounding; 2 samples of margin.
TEST_P(Extraction, FindsBaseFrequencyAndCutsOnePeriod) {
  const Case c = GetParam();
  const Eigen::VectorXd y = demonstration(c.f0_hz, 25.0, 7);
  const FrequencyEstimate estimate = extract_frequency(y, kDt, c.method, params_for(c));
  EXPECT_NEAR(estimate.frequency_hz / c.f0_hz, 1.0, 0.005);
  EXPECT_DOUBLE_EQ(estimate.frequency_rad_per_s, kTwoPi * estimate.frequency_hz);
  EXPECT_LT(estimate.frequency_spread, 0.01);
  const double period_samples = 1.0 / c.f0_hz / kDt;
  const auto length = static_cast<double>(estimate.period_end - estimate.period_begin);
  EXPECT_NEAR(length, period_samples, 0.005 * period_samples + 2.0);
  // The last full period: it ends less than one period before the end of the data.
  EXPECT_LE(estimate.period_end, y.size());
  EXPECT_GT(static_cast<double>(estimate.period_end),
            static_cast<double>(y.size()) - period_samples - 2.0);
  EXPECT_GE(estimate.phase_rad, 0.0);
  EXPECT_LT(estimate.phase_rad, kTwoPi);
  // One period of a periodic signal: the samples just before its start and just before its end
  // agree up to noise (sigma 5, difference sigma 7; 40 is a 5.7-sigma bound on a 175 amplitude).
  EXPECT_NEAR(y[estimate.period_begin], y[estimate.period_end - 1], 40.0);
}

// The default guess grid (0.25 to 4 Hz) finds base frequencies across the range without a
// guess from the caller; same bounds (measured within 0.11 % for 0.27 to 3.5 Hz).
TEST_P(Extraction, DefaultGuessGridNeedsNoGuess) {
  const Case c = GetParam();
  for (const double f0_hz : {0.3, c.f0_hz, 2.2, 3.5}) {
    const Eigen::VectorXd y = demonstration(f0_hz, 25.0, 8);
    const FrequencyEstimate estimate = extract_frequency(y, kDt, c.method);
    EXPECT_NEAR(estimate.frequency_hz / f0_hz, 1.0, 0.005) << "f0 " << f0_hz;
    const double period_samples = 1.0 / f0_hz / kDt;
    const auto length = static_cast<double>(estimate.period_end - estimate.period_begin);
    EXPECT_NEAR(length, period_samples, 0.005 * period_samples + 2.0) << "f0 " << f0_hz;
  }
}

INSTANTIATE_TEST_SUITE_P(BothMethods, Extraction,
                         ::testing::Values(Case{FrequencyMethod::kAfoFourier, 0.8, 1.0},
                                           Case{FrequencyMethod::kAfoFourier, 1.3, 1.0},
                                           Case{FrequencyMethod::kAfoPool, 0.8, 1.0},
                                           Case{FrequencyMethod::kAfoPool, 1.3, 1.2}));

// Scaling and shifting the demonstration does not change the result: the samples are normalized.
TEST(Extraction, IndependentOfUnits) {
  const Eigen::VectorXd y = demonstration(0.8, 25.0, 11);
  const Eigen::VectorXd scaled = (y.array() * 0.001 - 3.0).matrix();
  const FrequencyEstimate a = extract_frequency(y, kDt, FrequencyMethod::kAfoPool);
  const FrequencyEstimate b = extract_frequency(scaled, kDt, FrequencyMethod::kAfoPool);
  // Normalization leaves rounding differences of order 1e-16 relative in the input, which the
  // oscillators do not amplify beyond 1e-9 over 15625 steps.
  EXPECT_NEAR(a.frequency_hz, b.frequency_hz, 1e-9);
  EXPECT_EQ(a.period_begin, b.period_begin);
  EXPECT_EQ(a.period_end, b.period_end);
}

using test::message_of;

TEST(Extraction, BadInputNamesTheProblem) {
  const Eigen::VectorXd y = demonstration(1.0, 10.0, 3);
  const auto fourier = FrequencyMethod::kAfoFourier;
  EXPECT_EQ(message_of([&] { extract_frequency(y, 0.0, fourier); }),
            "extract_frequency: dt_s must be finite and > 0, got 0");
  EXPECT_EQ(message_of([&] { extract_frequency(y.head(2), kDt, fourier); }),
            "extract_frequency: expected at least 3 samples, got 2");
  Eigen::VectorXd broken = y;
  broken[17] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(message_of([&] { extract_frequency(broken, kDt, fourier); }),
            "extract_frequency: sample 17 must be finite, got nan");
  EXPECT_EQ(
      message_of([&] { extract_frequency(Eigen::VectorXd::Constant(100, 2.5), kDt, fourier); }),
      "extract_frequency: samples are constant (2.5); expected a periodic signal");
  // Half a period (250 samples at 2 ms, 1 Hz): the phase wraps at most once.
  const std::string short_message =
      message_of([&] { extract_frequency(y.head(250), kDt, FrequencyMethod::kAfoPool); });
  EXPECT_NE(short_message.find("extract_frequency (afo-pool): the oscillator phase wrapped"),
            std::string::npos)
      << short_message;
  EXPECT_NE(short_message.find("over 250 samples (0.5 s); expected a demonstration of at least "
                               "10 periods"),
            std::string::npos)
      << short_message;
  FrequencyExtractionParams params;
  params.guesses_hz = {1.0, -2.0};
  EXPECT_EQ(message_of([&] { extract_frequency(y, kDt, fourier, params); }),
            "FrequencyExtractionParams: 'guesses_hz[1]' must be finite and > 0, got -2");
  params.guesses_hz = {1.0};
  params.fourier.harmonics = 0;
  EXPECT_EQ(message_of([&] { extract_frequency(y, kDt, fourier, params); }),
            "AdaptiveFourierOscillatorParams: 'harmonics' must be >= 1, got 0");
}

// A record of fewer than 10 periods is refused for both methods, with the periods it holds and
// the duration it needs, not answered with a frequency the oscillators had no time to settle on.
TEST(Extraction, RefusesRecordsTooShortToSettle) {
  // 6.5 periods of 0.8 Hz: 8.125 s. The frequency the message quotes is the unsettled one, so only
  // its wording and the record's duration are checked exactly.
  const Eigen::VectorXd y = demonstration(0.8, 6.5, 5);
  for (const FrequencyMethod method : {FrequencyMethod::kAfoPool, FrequencyMethod::kAfoFourier}) {
    const std::string message = message_of([&] { extract_frequency(y, kDt, method); });
    const std::string name = method == FrequencyMethod::kAfoPool ? "afo-pool" : "afo-fourier";
    EXPECT_NE(message.find("extract_frequency (" + name + "): the record holds "),
              std::string::npos)
        << message;
    EXPECT_NE(message.find(" Hz found (8.12 s); expected at least 10 periods ("), std::string::npos)
        << message;
    EXPECT_NE(message.find(" s) for the oscillators to settle"), std::string::npos) << message;
  }
  // 12 periods are accepted (measured within 0.01 %; 0.5 % as in the tests above).
  const Eigen::VectorXd enough = demonstration(0.8, 12.0, 5);
  for (const FrequencyMethod method : {FrequencyMethod::kAfoPool, FrequencyMethod::kAfoFourier}) {
    EXPECT_NEAR(extract_frequency(enough, kDt, method).frequency_hz / 0.8, 1.0, 0.005);
  }
}

// The 2nd harmonic is the strongest line; the base line has 0.3 or 0.15 of its amplitude (8 % and
// 2.2 % of the power; 5 % noise). The answer is the base frequency or a refusal naming the
// harmonic, never the harmonic. Measured: the pool finds the base in all four cases (within
// 0.17 %); the Fourier oscillator finds it with 0.3 at 0.8 Hz, and in the other three cases locks
// onto the harmonic again when started at the base and is refused. 0.5 % as in the tests above.
TEST(Extraction, HarmonicStrongestLineGivesBaseOrRefuses) {
  int answered = 0;
  for (const double base_amplitude : {0.3, 0.15}) {
    for (const double f0_hz : {0.6, 0.8}) {
      std::mt19937_64 rng(21);
      std::normal_distribution<double> noise(0.0, 5.0);
      const int n = static_cast<int>(25.0 / f0_hz / kDt);
      Eigen::VectorXd y(n);
      for (int k = 0; k < n; ++k) {
        const double phase = kTwoPi * f0_hz * k * kDt;
        y[k] =
            100.0 * (base_amplitude * std::sin(phase) + std::sin(2.0 * phase + 0.3)) + noise(rng);
      }
      for (const FrequencyMethod method :
           {FrequencyMethod::kAfoPool, FrequencyMethod::kAfoFourier}) {
        const std::string where = "base " + std::to_string(base_amplitude) + ", f0 " +
                                  std::to_string(f0_hz) + ", method " +
                                  std::to_string(static_cast<int>(method));
        try {
          const FrequencyEstimate estimate = extract_frequency(y, kDt, method);
          EXPECT_NEAR(estimate.frequency_hz / f0_hz, 1.0, 0.005) << where;
          ++answered;
        } catch (const InputError& e) {
          const std::string message = e.what();
          EXPECT_NE(message.find("but the record repeats only after 2 of its periods"),
                    std::string::npos)
              << where << ": " << message;
          EXPECT_NE(message.find("it is a harmonic of "), std::string::npos) << message;
        }
      }
    }
  }
  // Not all refused: the pool holds the base line in every case.
  EXPECT_GE(answered, 4);
}

// A record that ends half a period out of step with its start (the worst seam, were the record
// looped to let the oscillators settle) is measured as well as any: the settling pass runs
// backwards and the measured pass starts from its mirrored state, without a phase jump. 1 %, the
// bound 10 periods are required for; measured 0.77 % (pool, 10.5 periods), 0.16 % (12.5).
TEST(Extraction, HalfPeriodEndNeedsNoSettling) {
  for (const double periods : {10.5, 12.5}) {
    const Eigen::VectorXd y = demonstration(1.3, periods, 9);
    for (const FrequencyMethod method : {FrequencyMethod::kAfoPool, FrequencyMethod::kAfoFourier}) {
      EXPECT_NEAR(extract_frequency(y, kDt, method).frequency_hz / 1.3, 1.0, 0.01)
          << periods << " periods, method " << static_cast<int>(method);
    }
  }
}

}  // namespace
}  // namespace tandem
