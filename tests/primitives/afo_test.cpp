#include "tandem/primitives/afo.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "input_error_message.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

constexpr double kDt = 0.001;
constexpr double kNoise = 0.05;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Offset 0.3 and three harmonics of amplitudes 1, 0.5, 0.25 at base frequency f0.
double three_harmonics(double t, double f0_hz) {
  const double w = kTwoPi * f0_hz;
  return 0.3 + std::sin(w * t) + 0.5 * std::sin(2.0 * w * t + 0.3) +
         0.25 * std::sin(3.0 * w * t + 1.1);
}

struct Tracking {
  double max_frequency_error = 0.0;  // max |f / f0 - 1| over periods 20..25
  double reconstruction_rms = 0.0;   // RMS of y_hat - clean signal over periods 20..25
};

// Feeds 25 periods of the noisy signal (fixed seed) and records the errors after period 20.
template <typename Oscillator>
Tracking track(Oscillator& oscillator, double f0_hz, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, kNoise);
  const int steps = static_cast<int>(25.0 / f0_hz / kDt);
  Tracking result;
  double sum_sq = 0.0;
  int count = 0;
  for (int k = 0; k < steps; ++k) {
    const double t = k * kDt;
    const double clean = three_harmonics(t, f0_hz);
    oscillator.step(clean + noise(rng), kDt);
    if (t * f0_hz >= 20.0) {
      result.max_frequency_error =
          std::max(result.max_frequency_error, std::abs(oscillator.frequency_hz() / f0_hz - 1.0));
      const double error = oscillator.reconstruction() - clean;
      sum_sq += error * error;
      ++count;
    }
  }
  result.reconstruction_rms = std::sqrt(sum_sq / count);
  return result;
}

struct Case {
  double f0_hz;
  double initial_hz;
  std::uint64_t seed;
};

class AfoSignal : public ::testing::TestWithParam<Case> {};

// The oscillator starts 8 % to 25 % off and must hold the base frequency
// within 0.5 % at every sample of periods 20 to 25 (measured: below 0.25 %). The Fourier series
// reconstructs the noise-free signal: the LMS-like coefficient adaptation filters the noise
// (sigma 0.05) to about 0.01 RMS (measured); the bound 0.03 (3 % of the base amplitude) leaves
// room for phase jitter.
TEST_P(AfoSignal, FourierOscillatorRecoversBaseFrequencyAndShape) {
  const Case c = GetParam();
  AdaptiveFourierOscillatorParams params;
  params.initial_frequency_rad_per_s = kTwoPi * c.initial_hz;
  AdaptiveFourierOscillator afo(params);
  const Tracking tracking = track(afo, c.f0_hz, c.seed);
  EXPECT_LT(tracking.max_frequency_error, 0.005) << "seed " << c.seed;
  EXPECT_LT(tracking.reconstruction_rms, 0.03) << "seed " << c.seed;
  // Coefficients: offset and harmonic amplitudes of the signal, higher harmonics near 0. The
  // noise enters each coefficient through an average over about 1 / eta = 1 s, so 0.03 is a
  // several-sigma bound.
  const Eigen::VectorXd& alpha = afo.cosine_coefficients();
  const Eigen::VectorXd& beta = afo.sine_coefficients();
  EXPECT_NEAR(alpha[0], 0.3, 0.03);
  const double amplitudes[] = {1.0, 0.5, 0.25};
  for (int h = 1; h <= params.harmonics; ++h) {
    const double expected = h <= 3 ? amplitudes[h - 1] : 0.0;
    EXPECT_NEAR(std::hypot(alpha[h], beta[h]), expected, 0.03) << "harmonic " << h;
  }
  EXPECT_GE(afo.phase_rad(), 0.0);
  EXPECT_LT(afo.phase_rad(), kTwoPi);
  EXPECT_DOUBLE_EQ(afo.reconstruction(), afo.evaluate(afo.phase_rad()));
}

// The pool (6 oscillators at (k + 1/2) times the guess) locks one oscillator onto each harmonic;
// the base is the lowest significant one. Same bounds as above: measured below 0.25 % and 0.012
// RMS.
TEST_P(AfoSignal, PoolRecoversBaseFrequency) {
  const Case c = GetParam();
  AfoPoolParams params;
  params.initial_frequencies_rad_per_s =
      kTwoPi * c.initial_hz * (Eigen::VectorXd::LinSpaced(6, 0.0, 5.0).array() + 0.5);
  AfoPool pool(params);
  const Tracking tracking = track(pool, c.f0_hz, c.seed);
  EXPECT_LT(tracking.max_frequency_error, 0.005) << "seed " << c.seed;
  EXPECT_LT(tracking.reconstruction_rms, 0.03) << "seed " << c.seed;
  EXPECT_NEAR(pool.offset(), 0.3, 0.03);
  // The base oscillator carries the base harmonic's amplitude (1), whatever its phase convention.
  EXPECT_NEAR(std::abs(pool.amplitudes()[pool.base_index()]), 1.0, 0.03);
  EXPECT_GE(pool.phase_rad(), 0.0);
  EXPECT_LT(pool.phase_rad(), kTwoPi);
}

INSTANTIATE_TEST_SUITE_P(ThreeHarmonicsWithNoise, AfoSignal,
                         ::testing::Values(Case{0.8, 1.0, 1}, Case{0.8, 0.6, 2}, Case{1.3, 1.2, 3},
                                           Case{1.3, 1.6, 4}));

// Online adaptation: the base frequency ramps from 1.0 to 1.2 Hz over 10 s and then stays; both
// the oscillator and the pool follow and hold the new frequency within 0.5 % over the last 5 s
// (15 periods after the ramp; measured 0.09 % and 0.13 %).
TEST(AdaptiveFourierOscillator, FollowsAFrequencyChange) {
  AdaptiveFourierOscillator afo;  // starts at 1 Hz
  AfoPool pool;                   // (k + 1/2) Hz, k = 0..5
  std::mt19937_64 rng(17);
  std::normal_distribution<double> noise(0.0, kNoise);
  double phase = 0.0;
  double max_error_afo = 0.0;
  double max_error_pool = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * kDt;
    const double f_hz = t < 10.0 ? 1.0 + 0.02 * t : 1.2;
    phase += kTwoPi * f_hz * kDt;
    const double y = std::sin(phase) + 0.5 * std::sin(2.0 * phase + 0.3) + noise(rng);
    afo.step(y, kDt);
    pool.step(y, kDt);
    if (t >= 15.0) {
      max_error_afo = std::max(max_error_afo, std::abs(afo.frequency_hz() / 1.2 - 1.0));
      max_error_pool = std::max(max_error_pool, std::abs(pool.frequency_hz() / 1.2 - 1.0));
    }
  }
  EXPECT_LT(max_error_afo, 0.005);
  EXPECT_LT(max_error_pool, 0.005);
}

// With zero coefficients and y = 0 the error is 0: omega stays and phi advances at omega.
TEST(AdaptiveFourierOscillator, ZeroErrorKeepsFrequencyAndAdvancesPhase) {
  AdaptiveFourierOscillatorParams params;
  params.initial_frequency_rad_per_s = 3.0;
  params.initial_phase_rad = 1.0;
  AdaptiveFourierOscillator afo(params);
  for (int k = 0; k < 1000; ++k) {
    afo.step(0.0, kDt);  // coefficients are 0, so y_hat = 0 and e = 0
  }
  EXPECT_EQ(afo.frequency_rad_per_s(), 3.0);
  // phi = 1 + 3 rad/s * 1 s, Euler exact for a constant rate (up to 1000 roundings).
  EXPECT_NEAR(afo.phase_rad(), 4.0, 1e-12);
  afo.reset();
  EXPECT_EQ(afo.phase_rad(), 1.0);
}

// Mirroring in time: the series that reconstructed y at phase phi reconstructs it at -phi, so a
// record played backwards goes on forwards without a phase jump. Exact up to rounding (1e-12 on
// values of order 1).
TEST(AdaptiveFourierOscillator, MirrorPhaseReflectsTheSeries) {
  AdaptiveFourierOscillator afo;
  for (int k = 0; k < 1500; ++k) {
    const double t = k * 1e-3;
    afo.step(std::sin(2.0 * std::numbers::pi * t) + 0.4 * std::cos(4.0 * std::numbers::pi * t),
             1e-3);
  }
  const double phase = afo.phase_rad();
  const double omega = afo.frequency_rad_per_s();
  const double value = afo.reconstruction();
  const double ahead = afo.evaluate(phase + 0.7);
  afo.mirror_phase();
  EXPECT_NEAR(afo.phase_rad(), std::fmod(2.0 * std::numbers::pi - phase, 2.0 * std::numbers::pi),
              1e-12);
  EXPECT_EQ(afo.frequency_rad_per_s(), omega);
  EXPECT_NEAR(afo.reconstruction(), value, 1e-12);
  EXPECT_NEAR(afo.evaluate(afo.phase_rad() - 0.7), ahead, 1e-12);
}

// The pool's cosines are even in the phase: mirroring keeps its reconstruction and frequencies.
TEST(AfoPool, MirrorPhaseKeepsTheReconstruction) {
  AfoPool pool;
  for (int k = 0; k < 1500; ++k) pool.step(std::sin(2.0 * std::numbers::pi * k * 1e-3), 1e-3);
  const Eigen::VectorXd phases = pool.phases_rad();
  const Eigen::VectorXd omegas = pool.frequencies_rad_per_s();
  const double value = pool.reconstruction();
  pool.mirror_phase();
  for (Eigen::Index i = 0; i < pool.size(); ++i) {
    EXPECT_NEAR(std::cos(pool.phases_rad()[i]), std::cos(phases[i]), 1e-12);
    EXPECT_NEAR(std::sin(pool.phases_rad()[i]), -std::sin(phases[i]), 1e-12);
  }
  EXPECT_EQ(pool.frequencies_rad_per_s(), omegas);
  EXPECT_NEAR(pool.reconstruction(), value, 1e-12);
}

using test::message_of;

TEST(AdaptiveFourierOscillator, BadInputNamesTheProblem) {
  AdaptiveFourierOscillatorParams params;
  params.harmonics = 0;
  EXPECT_EQ(message_of([&] { AdaptiveFourierOscillator{params}; }),
            "AdaptiveFourierOscillatorParams: 'harmonics' must be >= 1, got 0");
  params.harmonics = 3;
  params.coupling = -1.0;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "AdaptiveFourierOscillatorParams: 'coupling' must be finite and > 0, got -1");
  AdaptiveFourierOscillator afo;
  EXPECT_EQ(message_of([&] { afo.step(1.0, 0.0); }),
            "AdaptiveFourierOscillator::step: dt_s must be finite and > 0, got 0");
  EXPECT_EQ(message_of([&] { afo.step(std::nan(""), 0.001); }),
            "AdaptiveFourierOscillator::step: sample must be finite, got nan");
}

TEST(AfoPool, BadInputNamesTheProblem) {
  AfoPoolParams params;
  params.initial_frequencies_rad_per_s = Eigen::Vector2d(1.0, -2.0);
  EXPECT_EQ(message_of([&] { AfoPool{params}; }),
            "AfoPoolParams: 'initial_frequencies_rad_per_s[1]' must be finite and > 0, got -2");
  params.initial_frequencies_rad_per_s.resize(0);
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "AfoPoolParams: 'initial_frequencies_rad_per_s' must hold at least one frequency, "
            "got 0");
  params.initial_frequencies_rad_per_s = Eigen::Vector2d(1.0, 2.0);
  params.amplitude_fraction = 2.0;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "AfoPoolParams: 'amplitude_fraction' must be in [0, 1], got 2");
  AfoPool pool;
  EXPECT_EQ(message_of([&] { pool.step(std::numeric_limits<double>::infinity(), 0.001); }),
            "AfoPool::step: sample must be finite, got inf");
}

}  // namespace
}  // namespace tandem
