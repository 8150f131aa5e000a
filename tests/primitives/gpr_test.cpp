#include "tandem/primitives/gpr.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "input_error_message.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// 15 noise-free samples of sin on [0, 2 pi].
struct SineData {
  Eigen::MatrixXd x;
  Eigen::MatrixXd y;
};

SineData sine_grid(int n) {
  SineData data{Eigen::MatrixXd(n, 1), Eigen::MatrixXd(n, 1)};
  for (int i = 0; i < n; ++i) {
    data.x(i, 0) = kTwoPi * i / (n - 1);
    data.y(i, 0) = std::sin(data.x(i, 0));
  }
  return data;
}

// The posterior mean at a training point misses the target by exactly noise_variance * alpha_i
// (y - K_f alpha = sigma_n^2 alpha). The search drives the noise to its floor on noise-free data,
// so the training points are reproduced to 1e-4 (measured 7e-6).
TEST(Gpr, ReproducesTrainingPoints) {
  const SineData data = sine_grid(15);
  const GaussianProcessRegression gpr(data.x, data.y);
  EXPECT_LT(gpr.hyperparameters().noise_variance, 1e-4);
  for (int i = 0; i < 15; ++i) {
    EXPECT_NEAR(gpr.predict(data.x.row(i).transpose())[0], data.y(i, 0), 1e-4) << "point " << i;
  }
}

// Held-out points between the grid nodes of a smooth function: the squared-exponential GP
// interpolates sin from 12 nodes (spacing 0.57 rad) with an error far below the spacing's
// linear-interpolation error (h^2 / 8 = 0.04); 1e-3 is the bound, measured 4e-5.
TEST(Gpr, PredictsHeldOutSmoothFunction) {
  const SineData data = sine_grid(12);
  const GaussianProcessRegression gpr(data.x, data.y);
  double max_error = 0.0;
  for (int i = 0; i < 50; ++i) {
    const double x = kTwoPi * (i + 0.5) / 50.0;
    max_error = std::max(max_error,
                         std::abs(gpr.predict(Eigen::VectorXd::Constant(1, x))[0] - std::sin(x)));
  }
  EXPECT_LT(max_error, 1e-3);
  // Latent variance: near zero at a node, about signal_variance * scale^2 far away.
  Eigen::VectorXd mean(1);
  Eigen::VectorXd variance(1);
  gpr.predict(data.x.row(3).transpose(), mean, variance);
  EXPECT_LT(variance[0], 1e-4);
  gpr.predict(Eigen::VectorXd::Constant(1, 100.0), mean, variance);
  const double scale_sq = (data.y.array() - data.y.mean()).square().mean();
  EXPECT_NEAR(variance[0], gpr.hyperparameters().signal_variance * scale_sq, 1e-9);
}

// With noise the optimum balances fit and complexity: the likelihood after the search exceeds the
// likelihood at the start, the gradient vanishes at the optimum (unless a bound is active), and
// the estimated noise is of the right order.
TEST(Gpr, SearchImprovesLikelihoodAndFindsNoiseLevel) {
  std::mt19937_64 rng(99);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::uniform_real_distribution<double> where(0.0, kTwoPi);
  const int n = 40;
  Eigen::MatrixXd x(n, 1);
  Eigen::MatrixXd y(n, 1);
  for (int i = 0; i < n; ++i) {
    x(i, 0) = where(rng);
    y(i, 0) = std::sin(x(i, 0)) + noise(rng);
  }
  GprParams params;
  params.initial_length_scale_factor = 5.0;  // deliberately poor start
  params.max_iterations = 1000;
  const GaussianProcessRegression gpr(x, y, params);
  const double start = gpr.log_marginal_likelihood(gpr.initial_hyperparameters());
  EXPECT_GT(gpr.log_marginal_likelihood(), start + 1.0);
  Eigen::VectorXd gradient;
  const double at_optimum = gpr.log_marginal_likelihood(gpr.hyperparameters(), &gradient);
  EXPECT_DOUBLE_EQ(at_optimum, gpr.log_marginal_likelihood());
  // No bound is active here, so the gradient at the optimum is small against its value at the
  // start (measured 3e-6 against 870).
  Eigen::VectorXd start_gradient;
  gpr.log_marginal_likelihood(gpr.initial_hyperparameters(), &start_gradient);
  EXPECT_LT(gradient.norm(), 1e-5 * start_gradient.norm());
  // Noise standard deviation 0.1, so the noise variance is 0.01 (measured 0.0084); a factor 3
  // either way allows for 40 samples.
  const double scale_sq = (y.array() - y.mean()).square().mean();
  const double noise_variance = gpr.hyperparameters().noise_variance * scale_sq;
  EXPECT_GT(noise_variance, 0.01 / 3.0);
  EXPECT_LT(noise_variance, 0.01 * 3.0);
}

// The analytic gradient matches central differences in log space (h = 1e-5: truncation h^2 and
// rounding eps / h both near 1e-10 relative to the O(1..100) likelihood; tolerance 1e-5).
TEST(Gpr, GradientMatchesFiniteDifferences) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd x(20, 2);
  Eigen::MatrixXd y(20, 3);
  for (int i = 0; i < 20; ++i) {
    x(i, 0) = u(rng);
    x(i, 1) = 3.0 * u(rng);
    y(i, 0) = std::sin(2.0 * x(i, 0)) + 0.1 * x(i, 1);
    y(i, 1) = x(i, 0) * x(i, 1);
    y(i, 2) = std::cos(x(i, 1));
  }
  GprParams params;
  params.optimize = false;
  const GaussianProcessRegression gpr(x, y, params);
  GprHyperparameters h;
  h.length_scales = Eigen::Vector2d(0.7, 1.9);
  h.signal_variance = 1.3;
  h.noise_variance = 0.05;
  Eigen::VectorXd gradient;
  gpr.log_marginal_likelihood(h, &gradient);
  ASSERT_EQ(gradient.size(), 4);
  const double step = 1e-5;
  for (int j = 0; j < 4; ++j) {
    auto shifted = [&](double delta) {
      GprHyperparameters s = h;
      if (j < 2) s.length_scales[j] *= std::exp(delta);
      if (j == 2) s.signal_variance *= std::exp(delta);
      if (j == 3) s.noise_variance *= std::exp(delta);
      return gpr.log_marginal_likelihood(s);
    };
    const double numeric = (shifted(step) - shifted(-step)) / (2.0 * step);
    EXPECT_NEAR(gradient[j], numeric, 1e-5 * (1.0 + std::abs(numeric))) << "parameter " << j;
  }
}

// A library of fitted DMPs: 25 weights, a goal and a period that vary smoothly with one task
// parameter (e.g. box width 0.2..0.6 m) and not at all with a second, irrelevant one. ARD makes
// the irrelevant length scale long, and held-out parameter vectors are predicted well.
TEST(Gpr, GeneralizesDmpParameterLibrary) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> width(0.2, 0.6);
  std::uniform_real_distribution<double> irrelevant(0.0, 1.0);
  auto dmp_parameters = [](double w) {
    Eigen::VectorXd p(27);
    for (int i = 0; i < 25; ++i) {
      const double c = kTwoPi * i / 25.0;
      p[i] = 100.0 * w * std::sin(c) + 20.0 * w * w * std::cos(2.0 * c);
    }
    p[25] = 0.5 + w;        // goal [m]
    p[26] = 2.0 + 3.0 * w;  // period [s]
    return p;
  };
  const int n = 16;
  Eigen::MatrixXd x(n, 2);
  Eigen::MatrixXd y(n, 27);
  for (int i = 0; i < n; ++i) {
    x(i, 0) = 0.2 + 0.4 * i / (n - 1.0);
    x(i, 1) = irrelevant(rng);
    y.row(i) = dmp_parameters(x(i, 0)).transpose();
  }
  const GaussianProcessRegression gpr(x, y);
  EXPECT_GT(gpr.hyperparameters().length_scales[1], 10.0 * gpr.hyperparameters().length_scales[0]);
  for (int k = 0; k < 10; ++k) {
    const Eigen::Vector2d query(width(rng), irrelevant(rng));
    const Eigen::VectorXd expected = dmp_parameters(query[0]);
    const Eigen::VectorXd predicted = gpr.predict(query);
    // Smooth (quadratic) dependence sampled every 0.027 in width: relative error 1e-3 bound,
    // measured below 1e-4.
    EXPECT_LT((predicted - expected).norm(), 1e-3 * expected.norm()) << "query " << query[0];
  }
}

using test::message_of;

TEST(Gpr, BadInputNamesTheProblem) {
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(4, 2);
  EXPECT_EQ(message_of([&] { GaussianProcessRegression(x, Eigen::MatrixXd::Ones(3, 1)); }),
            "GaussianProcessRegression: outputs must have 4 rows (one per input row) and at least "
            "one column, got 3 x 1");
  EXPECT_EQ(
      message_of([&] { GaussianProcessRegression(Eigen::MatrixXd(0, 2), Eigen::MatrixXd(0, 1)); }),
      "GaussianProcessRegression: inputs must have at least one row and one column, got 0 x 2");
  Eigen::MatrixXd bad = x;
  bad(2, 1) = std::nan("");
  EXPECT_EQ(message_of([&] { GaussianProcessRegression(bad, Eigen::MatrixXd::Ones(4, 1)); }),
            "GaussianProcessRegression: inputs(2, 1) must be finite, got nan");
  GprParams params;
  params.starts = 0;
  EXPECT_EQ(message_of([&] { GaussianProcessRegression(x, Eigen::MatrixXd::Ones(4, 1), params); }),
            "GprParams: 'starts' must be >= 1, got 0");
  params.starts = 1;
  params.min_noise_variance = 0.0;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "GprParams: 'min_noise_variance' must be finite and > 0, got 0");
  const GaussianProcessRegression gpr(x, Eigen::MatrixXd::Ones(4, 3));
  EXPECT_EQ(message_of([&] { gpr.predict(Eigen::Vector3d::Zero()); }),
            "GaussianProcessRegression::predict: x must have size 2, got 3");
  Eigen::VectorXd mean(3);
  Eigen::VectorXd variance(2);
  EXPECT_EQ(message_of([&] { gpr.predict(Eigen::Vector2d::Zero(), mean, variance); }),
            "GaussianProcessRegression::predict: variance must have size 3, got 2");
}

}  // namespace
}  // namespace tandem
