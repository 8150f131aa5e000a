#include "tandem/primitives/batch_lwr.hpp"

#include <gtest/gtest.h>

#include <random>

#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

struct Problem {
  Eigen::MatrixXd activations;
  Eigen::VectorXd regressor;
  Eigen::MatrixXd targets;
};

Problem random_problem(std::uint64_t seed, int samples, int kernels, int dofs) {
  std::mt19937_64 rng(seed);  // fixed seed, printed by the test name
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Problem p{Eigen::MatrixXd(samples, kernels), Eigen::VectorXd(samples),
            Eigen::MatrixXd(samples, dofs)};
  for (Eigen::Index i = 0; i < p.activations.size(); ++i) p.activations.data()[i] = u(rng);
  for (Eigen::Index i = 0; i < p.regressor.size(); ++i) p.regressor[i] = 0.5 + u(rng);
  for (Eigen::Index i = 0; i < p.targets.size(); ++i) p.targets.data()[i] = 4.0 * u(rng) - 2.0;
  return p;
}

TEST(BatchLwr, RecoversPerKernelConstantsExactly) {
  // Targets s_t * c_d: every kernel's weighted fit is exactly c_d, whatever its weights.
  Problem p = random_problem(11, 200, 8, 3);
  const Eigen::RowVector3d c(0.5, -1.5, 3.0);
  p.targets = p.regressor * c;
  const Eigen::MatrixXd w = batch_lwr(p.activations, p.regressor, p.targets, 0.0);
  ASSERT_EQ(w.rows(), 8);
  ASSERT_EQ(w.cols(), 3);
  for (int i = 0; i < 8; ++i) EXPECT_LT((w.row(i) - c).cwiseAbs().maxCoeff(), 1e-13) << i;
}

TEST(BatchLwr, EachKernelMinimizesItsWeightedSquaredError) {
  const Problem p = random_problem(12, 300, 6, 2);
  const Eigen::MatrixXd w = batch_lwr(p.activations, p.regressor, p.targets, 0.0);
  // Normal equation of min_w sum_t a_ti (F_td - w s_t)^2: sum_t a_ti s_t (F_td - w_id s_t) = 0.
  for (int i = 0; i < 6; ++i) {
    for (int d = 0; d < 2; ++d) {
      double gradient = 0.0;
      double scale = 0.0;
      for (int t = 0; t < 300; ++t) {
        const double r = p.targets(t, d) - w(i, d) * p.regressor[t];
        gradient += p.activations(t, i) * p.regressor[t] * r;
        scale += std::abs(p.activations(t, i) * p.regressor[t] * p.targets(t, d));
      }
      // Rounding of sums of 300 terms: 1e-13 of the magnitude of the terms.
      EXPECT_LT(std::abs(gradient), 1e-13 * scale) << i << " " << d;
    }
  }
}

TEST(BatchLwr, KernelWithoutSupportGetsZero) {
  Problem p = random_problem(13, 50, 3, 1);
  p.activations.col(1).setZero();
  const Eigen::MatrixXd w = batch_lwr(p.activations, p.regressor, p.targets);
  EXPECT_EQ(w(1, 0), 0.0);
  EXPECT_TRUE(w.allFinite());
}

TEST(BatchLwr, BadSizesNameWhatCame) {
  const Problem p = random_problem(14, 10, 3, 2);
  try {
    batch_lwr(p.activations, Eigen::VectorXd::Ones(9), p.targets);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "batch_lwr: regressor must have 10 entries (one per activation row), got 9");
  }
  try {
    batch_lwr(p.activations, p.regressor, Eigen::MatrixXd::Zero(11, 2));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "batch_lwr: targets must have 10 rows (one per activation row), got 11");
  }
}

}  // namespace
}  // namespace tandem
