#include "tandem/primitives/rls.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "input_error_message.hpp"
#include "tandem/primitives/basis.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

constexpr int kFeatures = 25;
constexpr int kOutputs = 7;
constexpr int kSamples = 2000;
constexpr std::uint64_t kSeed = 1234567;

struct Data {
  Eigen::MatrixXd a;  // T x N features (normalized von Mises activations, as RRRC uses)
  Eigen::MatrixXd t;  // T x D targets
};

Data make_data(std::mt19937_64& rng) {
  const Basis basis = Basis::von_mises(kFeatures, 0.5);
  std::normal_distribution<double> noise(0.0, 0.05);
  Data data{Eigen::MatrixXd(kSamples, kFeatures), Eigen::MatrixXd(kSamples, kOutputs)};
  BasisActivation activation(kFeatures);
  for (int k = 0; k < kSamples; ++k) {
    const double phi = 4.0 * std::numbers::pi * k / kSamples;
    basis.evaluate(std::fmod(phi, 2.0 * std::numbers::pi), activation);
    data.a.row(k) = activation.normalized.transpose();
    for (int d = 0; d < kOutputs; ++d) {
      data.t(k, d) = std::cos((d % 3 + 1) * phi + 0.2 * d) + 0.1 * d + noise(rng);
    }
  }
  return data;
}

void run(Rls& rls, const Data& data, int begin, int end) {
  for (int k = begin; k < end; ++k) {
    rls.update(data.a.row(k).transpose(), data.t.row(k).transpose());
  }
}

double relative_difference(const Eigen::MatrixXd& x, const Eigen::MatrixXd& reference) {
  return (x - reference).norm() / reference.norm();
}

// RLS from w = 0, P = c I gives (A^T A + I / c)^-1 A^T T exactly (up to rounding). With c = 1e6 the
// ridge 1e-6 is small against the smallest eigenvalue of A^T A (checked below to exceed 1), so
// the difference to plain batch least squares is below 1e-6 relative.
TEST(Rls, EqualsBatchLeastSquares) {
  std::mt19937_64 rng(kSeed);
  const Data data = make_data(rng);
  RlsParams params;
  params.initial_covariance = 1e6;
  Rls rls(kFeatures, kOutputs, params);
  run(rls, data, 0, kSamples);

  const Eigen::MatrixXd gram = data.a.transpose() * data.a;
  const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(gram).eigenvalues()[0];
  ASSERT_GT(smallest, 1.0);
  const Eigen::MatrixXd batch = gram.ldlt().solve(data.a.transpose() * data.t);
  const Eigen::MatrixXd ridge =
      (gram + Eigen::MatrixXd::Identity(kFeatures, kFeatures) / params.initial_covariance)
          .ldlt()
          .solve(data.a.transpose() * data.t);
  // Rounding: the first updates subtract O(c) numbers, leaving O(c * eps) = 1e-10 absolute error
  // in P that later samples shrink (measured 4e-14 relative); 1e-10 leaves margin. Against plain
  // least squares the ridge bias remains (measured 1.3e-8).
  EXPECT_LT(relative_difference(rls.weights(), ridge), 1e-10);
  EXPECT_LT(relative_difference(rls.weights(), batch), 1e-6);
  // P is the inverse of the regularized Gram matrix.
  const Eigen::MatrixXd covariance =
      (gram + Eigen::MatrixXd::Identity(kFeatures, kFeatures) / params.initial_covariance)
          .inverse();
  EXPECT_LT(relative_difference(rls.covariance(), covariance), 1e-10);
  EXPECT_EQ(rls.covariance(), rls.covariance().transpose());
}

// One shared covariance gives, per output, exactly what a single-output RLS gives.
TEST(Rls, SharedCovarianceEqualsSeparateFits) {
  std::mt19937_64 rng(kSeed + 1);
  const Data data = make_data(rng);
  Rls shared(kFeatures, kOutputs);
  run(shared, data, 0, kSamples);
  for (int d = 0; d < kOutputs; ++d) {
    Rls single(kFeatures, 1);
    for (int k = 0; k < kSamples; ++k) {
      single.update(data.a.row(k).transpose(), data.t.row(k).segment(d, 1).transpose());
    }
    // Same arithmetic per output; only the summation order of W^T a differs (matrix-vector
    // product vs dot product), so the difference is rounding: 1e-12 relative.
    EXPECT_LT(relative_difference(shared.weights().col(d), single.weights().col(0)), 1e-12)
        << "output " << d;
  }
}

// With forgetting lambda the weights minimize sum_k lambda^(T-k) |t_k - W^T a_k|^2 with the prior
// scaled by lambda^T: W = (lambda^T / c I + sum lambda^(T-k) a a^T)^-1 sum lambda^(T-k) a t^T.
TEST(Rls, ForgettingEqualsExponentiallyWeightedLeastSquares) {
  std::mt19937_64 rng(kSeed + 2);
  const Data data = make_data(rng);
  RlsParams params;
  params.forgetting = 0.992;  // P3 stirring
  Rls rls(kFeatures, kOutputs, params);
  run(rls, data, 0, kSamples);

  Eigen::MatrixXd gram = std::pow(params.forgetting, kSamples) / params.initial_covariance *
                         Eigen::MatrixXd::Identity(kFeatures, kFeatures);
  Eigen::MatrixXd moment = Eigen::MatrixXd::Zero(kFeatures, kOutputs);
  for (int k = 0; k < kSamples; ++k) {
    const double decay = std::pow(params.forgetting, kSamples - 1 - k);
    gram += decay * data.a.row(k).transpose() * data.a.row(k);
    moment += decay * data.a.row(k).transpose() * data.t.row(k);
  }
  const Eigen::MatrixXd expected = gram.ldlt().solve(moment);
  // The effective window is about 1 / (1 - lambda) = 125 samples, a sixteenth of a period, yet the
  // exponentially weighted Gram matrix stays invertible through the prior and the older periods;
  // rounding measured 2e-15 relative, 1e-10 leaves margin for other compilers.
  EXPECT_LT(relative_difference(rls.weights(), expected), 1e-10);
}

// After reset_covariance(c) the old weights act as a prior of precision 1 / c:
// W = (A2^T A2 + I / c)^-1 (A2^T T2 + W_old / c) over the samples after the reset.
TEST(Rls, CovarianceResetMakesOldWeightsAPrior) {
  std::mt19937_64 rng(kSeed + 3);
  const Data data = make_data(rng);
  Rls rls(kFeatures, kOutputs);
  run(rls, data, 0, kSamples / 2);
  const Eigen::MatrixXd old_weights = rls.weights();
  rls.reset_covariance(10.0);
  EXPECT_EQ(rls.covariance(), 10.0 * Eigen::MatrixXd::Identity(kFeatures, kFeatures));
  EXPECT_EQ(rls.weights(), old_weights);
  run(rls, data, kSamples / 2, kSamples);

  const auto a2 = data.a.bottomRows(kSamples / 2);
  const auto t2 = data.t.bottomRows(kSamples / 2);
  const Eigen::MatrixXd gram =
      a2.transpose() * a2 + Eigen::MatrixXd::Identity(kFeatures, kFeatures) / 10.0;
  const Eigen::MatrixXd expected = gram.ldlt().solve(a2.transpose() * t2 + old_weights / 10.0);
  // Well-conditioned (ridge 0.1 on a Gram matrix of 1000 samples): rounding near 1e-14.
  EXPECT_LT(relative_difference(rls.weights(), expected), 1e-10);

  rls.reset();
  EXPECT_EQ(rls.weights().norm(), 0.0);
  EXPECT_EQ(rls.covariance(), 10.0 * Eigen::MatrixXd::Identity(kFeatures, kFeatures));
}

TEST(Rls, PredictIsWeightsTimesFeatures) {
  std::mt19937_64 rng(kSeed + 4);
  const Data data = make_data(rng);
  Rls rls(kFeatures, kOutputs);
  run(rls, data, 0, 500);
  Eigen::VectorXd out(kOutputs);
  const Eigen::VectorXd a = data.a.row(700).transpose();
  rls.predict(a, out);
  EXPECT_LT((out - rls.weights().transpose() * a).norm(), 1e-14);
}

using test::message_of;

// The blocked triangle update and the zero-feature skipping against the textbook recursion
// k = P a / (lambda + a^T P a), W += k (t - W^T a)^T, P = (P - k a^T P) / lambda on dense
// matrices, for odd and even sizes (the 2 x 2 blocks and the odd last row) and features with
// exact zeros. Seed printed with the failure.
TEST(Rls, MatchesTheTextbookRecursionForAllSizes) {
  for (int n = 1; n <= 8; ++n) {
    const std::uint64_t seed = kSeed + 100 + n;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    RlsParams params;
    params.forgetting = 0.97;
    Rls rls(n, 2, params);
    Eigen::MatrixXd w = Eigen::MatrixXd::Zero(n, 2);
    Eigen::MatrixXd p = params.initial_covariance * Eigen::MatrixXd::Identity(n, n);
    for (int sample = 0; sample < 300; ++sample) {
      Eigen::VectorXd a(n);
      for (int j = 0; j < n; ++j) a[j] = uniform(rng) < -0.3 ? 0.0 : uniform(rng);
      const Eigen::Vector2d t(uniform(rng), uniform(rng));
      rls.update(a, t);
      const Eigen::VectorXd k = p * a / (params.forgetting + a.dot(p * a));
      w += k * (t - w.transpose() * a).transpose();
      p = (p - k * (a.transpose() * p)) / params.forgetting;
    }
    // 300 well-conditioned rank-one updates (forgetting keeps P bounded): rounding in the
    // different summation orders measured below 4e-15 relative; 1e-10 leaves margin.
    EXPECT_LT(relative_difference(rls.weights(), w), 1e-10) << "n " << n << " seed " << seed;
    EXPECT_LT(relative_difference(rls.covariance(), p), 1e-10) << "n " << n << " seed " << seed;
    EXPECT_EQ(rls.covariance(), rls.covariance().transpose()) << "n " << n;
  }
}

TEST(Rls, BadInputNamesTheProblem) {
  EXPECT_EQ(message_of([] { Rls(0, 1); }), "Rls: 'features' must be > 0, got 0");
  EXPECT_EQ(message_of([] { Rls(3, 0); }), "Rls: 'outputs' must be > 0, got 0");
  RlsParams params;
  params.forgetting = 0.0;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "RlsParams: 'forgetting' must be in (0, 1], got 0");
  params.forgetting = 1.0;
  params.initial_covariance = -10.0;
  EXPECT_EQ(message_of([&] { Rls(3, 1, params); }),
            "RlsParams: 'initial_covariance' must be finite and > 0, got -10");
  Rls rls(3, 2);
  EXPECT_EQ(message_of([&] { rls.update(Eigen::Vector2d::Ones(), Eigen::Vector2d::Ones()); }),
            "Rls::update: features must have size 3, got 2");
  EXPECT_EQ(message_of([&] { rls.update(Eigen::Vector3d::Ones(), Eigen::Vector3d::Ones()); }),
            "Rls::update: targets must have size 2, got 3");
  Eigen::VectorXd out(3);
  EXPECT_EQ(message_of([&] { rls.predict(Eigen::Vector3d::Ones(), out); }),
            "Rls::predict: out must have size 2, got 3");
  EXPECT_EQ(message_of([&] { rls.reset_covariance(0.0); }),
            "Rls::reset_covariance: value must be finite and > 0, got 0");
}

}  // namespace
}  // namespace tandem
