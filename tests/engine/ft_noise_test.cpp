#include "tandem/engine/ft_noise.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

using Wrench6 = Eigen::Matrix<double, 6, 1>;

TEST(FtNoise, DefaultsPassTheTrueWrench) {
  FtNoiseModel model;
  std::mt19937_64 rng(7);
  Wrench6 w;
  w << 1, -2, 3, 0.1, -0.2, 0.3;
  const FtReading r = model.apply(w, rng);
  EXPECT_TRUE(r.valid);
  EXPECT_FALSE(r.spike);
  EXPECT_EQ(r.wrench_S, w);
}

TEST(FtNoise, NoiseAndBiasHaveTheRequestedStatistics) {
  FtNoiseParams p;
  p.force_noise_std_n = 0.5;
  p.torque_noise_std_n_m = 0.02;
  p.force_bias_n = Eigen::Vector3d(1.0, 0.0, -2.0);
  FtNoiseModel model(p);
  std::mt19937_64 rng(12345);  // fixed seed
  const int n = 40000;
  Wrench6 sum = Wrench6::Zero();
  Wrench6 sum_sq = Wrench6::Zero();
  for (int i = 0; i < n; ++i) {
    const Wrench6 e = model.apply(Wrench6::Zero(), rng).wrench_S;
    sum += e;
    sum_sq += e.cwiseProduct(e);
  }
  const Wrench6 mean = sum / n;
  const Wrench6 var = sum_sq / n - mean.cwiseProduct(mean);
  // Standard error of the mean sigma / sqrt(n) = 2.5e-3 N; 5 standard errors.
  EXPECT_NEAR(mean[0], 1.0, 5 * 0.5 / std::sqrt(n));
  EXPECT_NEAR(mean[2], -2.0, 5 * 0.5 / std::sqrt(n));
  EXPECT_NEAR(mean[4], 0.0, 5 * 0.02 / std::sqrt(n));
  // Relative standard error of a sample std is 1 / sqrt(2 n) = 0.35 %; 2 % is > 5 of them.
  EXPECT_NEAR(std::sqrt(var[1]) / 0.5, 1.0, 0.02);
  EXPECT_NEAR(std::sqrt(var[5]) / 0.02, 1.0, 0.02);
}

TEST(FtNoise, DropoutRepeatsTheLastReadingAndSpikesAreSized) {
  FtNoiseParams p;
  p.dropout_probability = 0.1;
  p.spike_probability = 0.05;
  p.spike_force_n = 50.0;
  FtNoiseModel model(p);
  std::mt19937_64 rng(99);
  const int n = 20000;
  int drops = 0;
  int spikes = 0;
  Wrench6 last = Wrench6::Zero();
  for (int i = 0; i < n; ++i) {
    Wrench6 w = Wrench6::Zero();
    w[2] = static_cast<double>(i);  // a changing signal, so a repeat is visible
    const FtReading r = model.apply(w, rng);
    if (!r.valid) {
      ++drops;
      EXPECT_EQ(r.wrench_S, last);
    } else if (r.spike) {
      ++spikes;
      // Only the spike is added (no noise configured): its size is exact.
      EXPECT_NEAR((r.wrench_S - w).head<3>().norm(), 50.0, 1e-9);
    } else {
      EXPECT_EQ(r.wrench_S, w);
    }
    last = r.wrench_S;
  }
  // Binomial counts: 4 standard deviations (sqrt(n p (1 - p)) = 42 and 29).
  EXPECT_NEAR(drops, 0.1 * n, 4 * std::sqrt(n * 0.1 * 0.9));
  EXPECT_NEAR(spikes, 0.9 * 0.05 * n, 4 * std::sqrt(n * 0.045 * 0.955));
}

TEST(FtNoise, SameSeedSameSequenceOtherSeedOther) {
  FtNoiseParams p;
  p.force_noise_std_n = 1.0;
  auto sequence = [&](std::uint64_t seed) {
    FtNoiseModel model(p);
    std::mt19937_64 rng(seed);
    std::vector<double> out;
    for (int i = 0; i < 100; ++i) out.push_back(model.apply(Wrench6::Zero(), rng).wrench_S[0]);
    return out;
  };
  EXPECT_EQ(sequence(1), sequence(1));
  EXPECT_NE(sequence(1), sequence(2));
}

TEST(FtNoise, BadParametersNameTheField) {
  FtNoiseParams p;
  p.dropout_probability = 1.5;
  try {
    FtNoiseModel model(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "ft_noise.dropout_probability must be in [0, 1], got 1.5");
  }
}

}  // namespace
}  // namespace tandem
