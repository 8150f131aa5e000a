#include "tandem/primitives/ilwr.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "input_error_message.hpp"
#include "tandem/primitives/basis.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

constexpr int kKernels = 25;
constexpr int kDofs = 3;
constexpr int kSamples = 2000;
constexpr std::uint64_t kSeed = 20260101;

struct Data {
  Eigen::MatrixXd psi;      // T x N raw activations
  Eigen::VectorXd r;        // T regressor values
  Eigen::MatrixXd targets;  // T x D
};

// Two periods of phase with random amplitude gains and targets from a smooth function plus noise.
Data make_data(std::mt19937_64& rng) {
  const Basis basis = Basis::von_mises(kKernels, 0.5);
  std::uniform_real_distribution<double> gain(0.5, 1.5);
  std::normal_distribution<double> noise(0.0, 0.1);
  Data data{Eigen::MatrixXd(kSamples, kKernels), Eigen::VectorXd(kSamples),
            Eigen::MatrixXd(kSamples, kDofs)};
  BasisActivation activation(kKernels);
  for (int t = 0; t < kSamples; ++t) {
    const double phi = 4.0 * std::numbers::pi * t / kSamples;
    basis.evaluate(std::fmod(phi, 2.0 * std::numbers::pi), activation);
    data.psi.row(t) = activation.psi.transpose();
    data.r[t] = gain(rng);
    for (int d = 0; d < kDofs; ++d) {
      data.targets(t, d) = std::sin((d + 1) * phi) + 0.3 * d + noise(rng);
    }
  }
  return data;
}

void run(Ilwr& ilwr, const Data& data) {
  for (int t = 0; t < kSamples; ++t) {
    ilwr.update(data.psi.row(t).transpose(), data.r[t], data.targets.row(t).transpose());
  }
}

// With lambda = 1 the recursion of eq 7-8 is exact recursive least squares per kernel:
// 1 / P_i = 1 / P0 + sum psi r^2 and w_i = P_i sum psi r f (prior w = 0 with precision 1 / P0).
TEST(Ilwr, NoForgettingEqualsPerKernelWeightedLeastSquares) {
  std::mt19937_64 rng(kSeed);
  const Data data = make_data(rng);
  IlwrParams params;
  params.initial_p = 1.0;
  Ilwr ilwr(kKernels, kDofs, params);
  run(ilwr, data);

  const Eigen::VectorXd energy = data.psi.transpose() * data.r.cwiseAbs2();  // sum psi r^2
  const Eigen::MatrixXd moment =
      data.psi.transpose() * data.r.asDiagonal() * data.targets;  // sum psi r f
  for (int i = 0; i < kKernels; ++i) {
    const double precision = 1.0 / params.initial_p + energy[i];
    // 2000 rank-one scalar updates in double precision: relative rounding below 1e-12; 1e-10
    // leaves margin.
    EXPECT_NEAR(ilwr.p()[i], 1.0 / precision, 1e-10 / precision) << "kernel " << i;
    for (int d = 0; d < kDofs; ++d) {
      const double regularized = moment(i, d) / precision;
      EXPECT_NEAR(ilwr.weights()(i, d), regularized, 1e-10 * (1.0 + std::abs(regularized)))
          << "kernel " << i << " dof " << d;
      // Against the plain batch fit (no prior) the difference is the prior's share
      // (1 / P0) / precision of the weight, exactly.
      const double batch = moment(i, d) / energy[i];
      const double prior_share = (1.0 / params.initial_p) / precision;
      EXPECT_NEAR(ilwr.weights()(i, d), batch, prior_share * std::abs(batch) + 1e-10);
    }
  }
}

// With lambda < 1 the recursion minimizes sum_j lambda^(T-j) psi_j (f_j - w r_j)^2 with the prior
// weighted by lambda^T: 1 / P_i = lambda^T / P0 + sum lambda^(T-j) psi r^2.
TEST(Ilwr, ForgettingEqualsExponentiallyWeightedLeastSquares) {
  std::mt19937_64 rng(kSeed + 1);
  const Data data = make_data(rng);
  IlwrParams params;
  params.forgetting = 0.995;
  params.initial_p = 2.0;
  Ilwr ilwr(kKernels, kDofs, params);
  run(ilwr, data);

  Eigen::VectorXd energy = Eigen::VectorXd::Zero(kKernels);
  Eigen::MatrixXd moment = Eigen::MatrixXd::Zero(kKernels, kDofs);
  for (int t = 0; t < kSamples; ++t) {
    const double decay = std::pow(params.forgetting, kSamples - 1 - t);
    energy += decay * data.r[t] * data.r[t] * data.psi.row(t).transpose();
    moment += decay * data.r[t] * data.psi.row(t).transpose() * data.targets.row(t);
  }
  const double prior = std::pow(params.forgetting, kSamples) / params.initial_p;
  for (int i = 0; i < kKernels; ++i) {
    const double precision = prior + energy[i];
    EXPECT_NEAR(ilwr.p()[i], 1.0 / precision, 1e-9 / precision) << "kernel " << i;
    for (int d = 0; d < kDofs; ++d) {
      const double expected = moment(i, d) / precision;
      EXPECT_NEAR(ilwr.weights()(i, d), expected, 1e-9 * (1.0 + std::abs(expected)));
    }
  }
}

// Forgetting tracks a target that changes: after a step in the target the weights of the recent
// data dominate with lambda = 0.99 (memory about 100 samples) but not with lambda = 1.
TEST(Ilwr, ForgettingTracksAChangedTarget) {
  Eigen::VectorXd psi = Eigen::VectorXd::Zero(2);
  psi << 1.0, 0.0;
  Eigen::VectorXd target(1);
  IlwrParams forgetting;
  forgetting.forgetting = 0.99;
  Ilwr tracking(2, 1, forgetting);
  Ilwr averaging(2, 1);
  for (int t = 0; t < 2000; ++t) {
    target[0] = t < 1000 ? 1.0 : 3.0;
    tracking.update(psi, 1.0, target);
    averaging.update(psi, 1.0, target);
  }
  // Weight of the first 1000 samples after 1000 more: 0.99^1000 = 4e-5, so the estimate is within
  // 2 * 1e-4 of 3; without forgetting it is the average of all 2000 samples (plus prior), ~2.
  EXPECT_NEAR(tracking.weights()(0, 0), 3.0, 2e-4);
  EXPECT_NEAR(averaging.weights()(0, 0), 2.0, 2e-3);
  // A kernel that was never active keeps w = 0 and P = P0 (at lambda = 1).
  EXPECT_EQ(averaging.weights()(1, 0), 0.0);
  EXPECT_EQ(averaging.p()[1], 1.0);
}

// The floor keeps P_i from collapsing, so the weights keep adapting (P1 eq 14).
TEST(Ilwr, FloorKeepsAdapting) {
  IlwrParams params;
  params.p_floor = 0.05;
  Ilwr floored(1, 1, params);
  Ilwr plain(1, 1);
  Eigen::VectorXd psi = Eigen::VectorXd::Ones(1);
  Eigen::VectorXd target(1);
  for (int t = 0; t < 10000; ++t) {
    target[0] = t < 5000 ? 0.0 : 1.0;
    floored.update(psi, 1.0, target);
    plain.update(psi, 1.0, target);
  }
  EXPECT_DOUBLE_EQ(floored.p()[0], 0.05);
  // With P fixed at 0.05 the error shrinks by (1 - 0.05) per step: after 5000 steps it is 0.
  EXPECT_NEAR(floored.weights()(0, 0), 1.0, 1e-12);
  // Without the floor P = 1 / (1 + t) and the weight is the running mean: 5000 / 10001.
  EXPECT_NEAR(plain.weights()(0, 0), 5000.0 / 10001.0, 1e-9);
}

// Where f_targ - w_i r is the same for every kernel (weights constant per DOF), passing it as the
// external error reproduces update() bit for bit: same P recursion, same product order.
TEST(Ilwr, UpdateWithErrorEqualsUpdateForTheIlwrError) {
  std::mt19937_64 rng(kSeed + 2);
  const Data data = make_data(rng);
  IlwrParams params;
  params.forgetting = 0.99;
  params.p_floor = 0.02;
  for (int t = 0; t < 200; ++t) {
    Ilwr own(kKernels, kDofs, params);
    Ilwr external(kKernels, kDofs, params);
    const Eigen::RowVectorXd level = Eigen::RowVectorXd::LinSpaced(kDofs, -0.5, 0.7) * t / 100.0;
    own.weights().rowwise() = level;
    external.weights().rowwise() = level;
    const Eigen::VectorXd psi = data.psi.row(t).transpose();
    const Eigen::VectorXd target = data.targets.row(t).transpose();
    Eigen::VectorXd error(kDofs);
    for (int d = 0; d < kDofs; ++d) error[d] = target[d] - level[d] * data.r[t];
    own.update(psi, data.r[t], target);
    external.update_with_error(psi, data.r[t], error);
    ASSERT_EQ(external.weights(), own.weights()) << "sample " << t;
    ASSERT_EQ(external.p(), own.p()) << "sample " << t;
  }
}

// The external-error update follows eq 8 for P (floor included) and moves each weight by
// psi_i P_i r e: with P held at the floor and a constant error the weight grows linearly.
TEST(Ilwr, UpdateWithErrorRespectsTheFloor) {
  IlwrParams params;
  params.p_floor = 0.05;
  Ilwr ilwr(2, 2, params);
  const Eigen::Vector2d psi(1.0, 0.5);
  const Eigen::Vector2d error(0.2, -1.0);
  const double r = 1.5;
  for (int t = 0; t < 1000; ++t) ilwr.update_with_error(psi, r, error);
  // Without the floor P_0 = 1 / (1 + 1000 r^2) = 4.4e-4 < 0.05: the floor holds both P_i.
  EXPECT_EQ(ilwr.p(), Eigen::Vector2d::Constant(0.05));
  // P_i reaches the floor after a few samples (P_0 after 8, P_1 after 17, both < 20); from then on
  // each sample adds psi_i * 0.05 * r * e exactly, so 980 floor samples bound the weight from
  // below and 1000 samples at P_i <= 1 / (1 + t psi_i r^2) from above.
  for (int i = 0; i < 2; ++i) {
    for (int d = 0; d < 2; ++d) {
      const double step = psi[i] * 0.05 * r * error[d];
      EXPECT_GE(std::abs(ilwr.weights()(i, d)), 980 * std::abs(step)) << i << " " << d;
      EXPECT_LE(std::abs(ilwr.weights()(i, d)),
                1000 * std::abs(step) + std::abs(psi[i] * r * error[d]) * 20)
          << i << " " << d;
      EXPECT_EQ(std::signbit(ilwr.weights()(i, d)), std::signbit(error[d]));
    }
  }
  // A zero error leaves the weights and only advances P.
  const Eigen::MatrixXd before = ilwr.weights();
  ilwr.update_with_error(psi, r, Eigen::Vector2d::Zero());
  EXPECT_EQ(ilwr.weights(), before);
}

TEST(Ilwr, ResetRestoresInitialState) {
  Ilwr ilwr(3, 2);
  ilwr.update(Eigen::Vector3d(0.2, 1.0, 0.3), 1.0, Eigen::Vector2d(1.0, -1.0));
  EXPECT_NE(ilwr.weights().norm(), 0.0);
  ilwr.reset_p(4.0);
  EXPECT_EQ(ilwr.p(), Eigen::VectorXd::Constant(3, 4.0));
  EXPECT_NE(ilwr.weights().norm(), 0.0);
  ilwr.reset();
  EXPECT_EQ(ilwr.weights().norm(), 0.0);
  EXPECT_EQ(ilwr.p(), Eigen::VectorXd::Ones(3));
}

using test::message_of;

// The AVX2 update runs the portable update's operations in the same order: weights and P agree
// bit for bit after many samples, for update() and update_with_error(), with forgetting and floor.
TEST(Ilwr, SimdPathsGiveIdenticalBits) {
  if (!simd_path_supported(SimdPath::kAvx2)) GTEST_SKIP() << "this CPU has no AVX2";
  std::mt19937_64 rng(kSeed + 5);
  const Data data = make_data(rng);
  IlwrParams params;
  params.forgetting = 0.995;
  params.p_floor = 0.05;
  Ilwr portable(kKernels, kDofs, params);
  Ilwr avx2(kKernels, kDofs, params);
  portable.set_simd_path(SimdPath::kPortable);
  avx2.set_simd_path(SimdPath::kAvx2);
  for (int t = 0; t < kSamples; ++t) {
    const Eigen::VectorXd psi = data.psi.row(t).transpose();
    const Eigen::VectorXd target = data.targets.row(t).transpose();
    if (t % 3 == 0) {
      portable.update_with_error(psi, data.r[t], 0.1 * target);
      avx2.update_with_error(psi, data.r[t], 0.1 * target);
    } else {
      portable.update(psi, data.r[t], target);
      avx2.update(psi, data.r[t], target);
    }
  }
  EXPECT_EQ(portable.weights(), avx2.weights());
  EXPECT_EQ(portable.p(), avx2.p());
  EXPECT_GT(portable.weights().cwiseAbs().maxCoeff(), 0.1);  // it learned something
}

TEST(Ilwr, BadInputNamesTheProblem) {
  EXPECT_EQ(message_of([] { Ilwr(0, 1); }), "Ilwr: 'kernels' must be > 0, got 0");
  EXPECT_EQ(message_of([] { Ilwr(2, -1); }), "Ilwr: 'dofs' must be > 0, got -1");
  IlwrParams params;
  params.forgetting = 1.5;
  EXPECT_EQ(message_of([&] { Ilwr(2, 1, params); }),
            "IlwrParams: 'forgetting' must be in (0, 1], got 1.5");
  params.forgetting = 1.0;
  params.initial_p = 0.0;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "IlwrParams: 'initial_p' must be finite and > 0, got 0");
  params.initial_p = 1.0;
  params.p_floor = -1.0;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "IlwrParams: 'p_floor' must be finite and >= 0, got -1");
  Ilwr ilwr(3, 2);
  EXPECT_EQ(message_of([&] { ilwr.update(Eigen::Vector2d::Ones(), 1.0, Eigen::Vector2d::Ones()); }),
            "Ilwr::update: activations must have size 3, got 2");
  EXPECT_EQ(message_of([&] { ilwr.update(Eigen::Vector3d::Ones(), 1.0, Eigen::Vector3d::Ones()); }),
            "Ilwr::update: targets must have size 2, got 3");
  EXPECT_EQ(message_of([&] {
              ilwr.update_with_error(Eigen::Vector2d::Ones(), 1.0, Eigen::Vector2d::Ones());
            }),
            "Ilwr::update_with_error: activations must have size 3, got 2");
  EXPECT_EQ(message_of([&] {
              ilwr.update_with_error(Eigen::Vector3d::Ones(), 1.0, Eigen::Vector3d::Ones());
            }),
            "Ilwr::update_with_error: errors must have size 2, got 3");
}

}  // namespace
}  // namespace tandem
