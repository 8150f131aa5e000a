#include "tandem/primitives/recursive_learning.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "input_error_message.hpp"
#include "malloc_counter.hpp"
#include "tandem/primitives/ilc.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/primitives/repetitive_control.hpp"

namespace tandem {
namespace {

constexpr double kPi = std::numbers::pi;

using test::message_of;

TEST(RecursiveLearning, InvalidParametersAreRejectedWithTheirMessage) {
  RecursiveLearningParams params;
  params.forgetting = 0.0;
  EXPECT_EQ(message_of([&] { RecursiveLearning(25, 1, params); }),
            "recursive.forgetting must be in (0, 1], got 0");
  params = {};
  params.q = 1.2;
  EXPECT_EQ(message_of([&] { params.validate(); }), "recursive.q must be in (0, 1], got 1.2");
  params = {};
  params.delay_samples = -3;
  EXPECT_EQ(message_of([&] { params.validate(); }), "recursive.delay_samples must be >= 0, got -3");
  params = {};
  params.covariance_reset = 0.0;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "recursive.covariance_reset must be > 0 and finite, got 0");
  params = {};
  params.learning_gain = NAN;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "recursive.learning_gain must be > 0 and finite, got nan");
  EXPECT_EQ(message_of([] { RecursiveLearning(0, 1, RecursiveLearningParams{}); }),
            "recursive.kernels must be >= 1, got 0");
}

// d = 0, Q = 1, C = 0 from w = 0 and P = c I: one RLS step with target L e gives
// w = c a L e / (1 + c |a|^2), so sigma(a) = L e c |a|^2 / (1 + c |a|^2).
TEST(RecursiveLearning, FirstStepMatchesTheClosedFormRlsUpdate) {
  RecursiveLearningParams params;
  params.q = 1.0;
  params.learning_gain = 0.5;
  params.delay_samples = 0;
  params.covariance_reset = 10.0;
  RecursiveLearning rr(25, 1, params);
  const Basis basis = Basis::von_mises(25, 0.5);
  BasisActivation activation(25);
  basis.evaluate(0.7, activation);
  Eigen::VectorXd error = Eigen::VectorXd::Constant(1, 2.0), command(1);
  rr.step(activation, error, command);
  const double a2 = activation.normalized.squaredNorm();
  const double expected = 0.5 * 2.0 * 10.0 * a2 / (1.0 + 10.0 * a2);
  EXPECT_NEAR(command[0], expected, 1e-14);  // a few roundings of O(1) numbers
}

// With d = 3 the first three ticks only fill the delay line; tick 4 learns the features of
// tick 1 with the newest error (eq 14: e(k - d + d) = e(k)) and Q sigma(x(k - d)) = 0.
TEST(RecursiveLearning, DelayedUpdateUsesTheOldFeaturesAndTheNewestError) {
  RecursiveLearningParams params;
  params.q = 0.9;
  params.learning_gain = 0.5;
  params.feedback_gain = 0.2;
  params.delay_samples = 3;
  RecursiveLearning rr(25, 1, params);
  const Basis basis = Basis::von_mises(25, 0.5);
  std::vector<BasisActivation> activations(4, BasisActivation(25));
  Eigen::VectorXd command(1);
  const double errors[] = {1.0, -1.0, 3.0, 2.0};
  for (int k = 0; k < 4; ++k) {
    basis.evaluate(0.3 * k, activations[k]);
    rr.step(activations[k], Eigen::VectorXd::Constant(1, errors[k]), command);
    if (k < 3) {
      EXPECT_EQ(rr.weights().norm(), 0.0);
      EXPECT_NEAR(command[0], 0.2 * errors[k], 1e-15);  // u = C e + sigma, sigma = 0
    }
  }
  Rls reference(25, 1, RlsParams{1.0, params.covariance_reset});
  // Target Q (sigma(x(1)) + C e(1) + L e(4)) = 0.9 (0 + 0.2 * 1 + 0.5 * 2).
  reference.update(activations[0].normalized, Eigen::VectorXd::Constant(1, 0.9 * 1.2));
  EXPECT_LT((rr.weights() - reference.weights()).cwiseAbs().maxCoeff(), 1e-15);
}

double disturbance(double s) { return 0.02 * std::sin(kPi * s) + 0.01 * s; }

// Discrete trials (RRILC) against standard ILC on the plant y(k) = u(k - 1) + dist(s_k), 200
// ticks per trial, d = 1, L = 0.5, Q = 1, lambda = 1, covariance reset to 10 I per trial
// (P3 IV-A settings apart from the gains). Gaussian kernels over x = exp(-4 s).
TEST(RecursiveLearning, RrilcLearnsFasterAndReachesTheSameCompensationAsIlc) {
  const int ticks = 200;
  const double alpha_x = 4.0;
  const Basis basis = Basis::gaussian(25, alpha_x, 0.5);
  BasisActivation activation(25);
  RecursiveLearningParams rr_params;
  rr_params.q = 1.0;
  rr_params.learning_gain = 0.5;
  rr_params.delay_samples = 1;
  rr_params.forgetting = 1.0;
  rr_params.covariance_reset = 10.0;
  Rrilc rrilc(25, 1, rr_params);
  IlcParams ilc_params;
  ilc_params.samples = ticks;
  ilc_params.q = 1.0;
  ilc_params.learning_gain = 0.5;
  ilc_params.delay_samples = 1;
  Ilc ilc(1, ilc_params);
  std::vector<double> ilc_rms, rrilc_rms;
  Eigen::VectorXd error(1), u_ilc(1), u_rr(1);
  for (int l = 0; l < 12; ++l) {
    double sum_ilc = 0.0, sum_rr = 0.0;
    u_ilc.setZero();
    u_rr.setZero();
    rrilc.start_cycle();
    for (int k = 0; k < ticks; ++k) {
      const double s = static_cast<double>(k) / (ticks - 1);
      const double y_ilc = u_ilc[0] + disturbance(s);
      error[0] = -y_ilc;
      sum_ilc += y_ilc * y_ilc;
      ilc.step(s, error, u_ilc);
      const double y_rr = u_rr[0] + disturbance(s);
      error[0] = -y_rr;
      sum_rr += y_rr * y_rr;
      basis.evaluate(std::exp(-alpha_x * s), activation);
      rrilc.step(activation, error, u_rr);
    }
    ilc.finish_trial();
    rrilc.finish_trial();
    ilc_rms.push_back(std::sqrt(sum_ilc / ticks));
    rrilc_rms.push_back(std::sqrt(sum_rr / ticks));
  }
  // P3: RRILC acts within the first cycle (measured: 0.005 vs 0.019 RMS).
  EXPECT_LT(rrilc_rms[0], 0.5 * ilc_rms[0]);
  EXPECT_LT(rrilc_rms[1], 0.25 * ilc_rms[1]);
  // After enough cycles both compensations agree; the residual is the 25-kernel encoding of the
  // compensation (measured 3e-4 against a compensation of about 0.03: 1 %), so 3 % of its peak.
  double max_difference = 0.0, peak = 0.0;
  Eigen::VectorXd sigma(1);
  for (int k = 0; k + 1 < ticks; ++k) {
    const double s = static_cast<double>(k) / (ticks - 1);
    basis.evaluate(std::exp(-alpha_x * s), activation);
    rrilc.feedforward(activation, sigma);
    const double u_ilc_k = ilc.feedforward_samples()(k, 0);
    max_difference = std::max(max_difference, std::abs(sigma[0] - u_ilc_k));
    peak = std::max(peak, std::abs(u_ilc_k));
  }
  EXPECT_LT(max_difference, 0.03 * peak);
  EXPECT_LT(rrilc_rms.back(), 0.02 * ilc_rms.front());
  EXPECT_LT(ilc_rms.back(), 0.02 * ilc_rms.front());
}

// Periodic (RRRC) against RC on y(k) = u(k - 1) + dist(phi), 200 ticks per period, d = 1,
// L = 0.5, Q = epsilon = 0.99, lambda = 0.992 (P3 IV-B), covariance reset each period. P3 Fig
// 5: RRRC compensates from the second period on, RC needs several; the final compensations are
// almost identical.
TEST(RecursiveLearning, RrrcLearnsFasterThanRcAndEndsWithTheSameCompensation) {
  const int samples = 200;
  const Basis basis = Basis::von_mises(25, 0.5);
  BasisActivation activation(25);
  RecursiveLearningParams rr_params;
  rr_params.q = 0.99;
  rr_params.learning_gain = 0.5;
  rr_params.delay_samples = 1;
  rr_params.forgetting = 0.992;
  Rrrc rrrc(25, 1, rr_params);
  RepetitiveControlParams rc_params;
  rc_params.samples_per_period = samples;
  rc_params.learning_gain = 0.5;
  rc_params.epsilon = 0.99;
  RepetitiveControl rc(1, rc_params);
  const auto dist = [](double phi) {
    return 0.02 * std::sin(phi) + 0.01 * std::cos(2 * phi + 0.3);
  };
  std::vector<double> rc_rms, rrrc_rms;
  Eigen::VectorXd error(1), u_rc = Eigen::VectorXd::Zero(1), u_rr = Eigen::VectorXd::Zero(1);
  for (int p = 0; p < 10; ++p) {
    double sum_rc = 0.0, sum_rr = 0.0;
    rrrc.start_cycle();
    for (int k = 0; k < samples; ++k) {
      const double phi = 2.0 * kPi * (p * samples + k + 0.5) / samples;
      const double y_rc = u_rc[0] + dist(phi);
      error[0] = -y_rc;
      sum_rc += y_rc * y_rc;
      rc.step(phi, error, u_rc);
      const double y_rr = u_rr[0] + dist(phi);
      error[0] = -y_rr;
      sum_rr += y_rr * y_rr;
      basis.evaluate(phi, activation);
      rrrc.step(activation, error, u_rr);
    }
    rc_rms.push_back(std::sqrt(sum_rc / samples));
    rrrc_rms.push_back(std::sqrt(sum_rr / samples));
  }
  // Measured: period 2 RMS 6.7e-4 (RRRC) vs 8.0e-3 (RC).
  EXPECT_LT(rrrc_rms[1], 0.2 * rc_rms[1]);
  // RC needs more than five periods to get where RRRC is in its second (measured: seven).
  for (int p = 0; p < 5; ++p) EXPECT_GT(rc_rms[p], rrrc_rms[1]) << p;
  double max_difference = 0.0, peak = 0.0;
  Eigen::VectorXd sigma(1), u(1);
  for (int k = 0; k < samples; ++k) {
    const double phi = 2.0 * kPi * (k + 0.5) / samples;
    basis.evaluate(phi, activation);
    rrrc.feedforward(activation, sigma);
    rc.output(phi, u);
    max_difference = std::max(max_difference, std::abs(sigma[0] - u[0]));
    peak = std::max(peak, std::abs(u[0]));
  }
  // Measured 7e-4 against a peak of about 0.03 after 10 periods (RC still converging): 5 %.
  EXPECT_LT(max_difference, 0.05 * peak);
}

// Timed by the phase: trials of 200 and 400 ticks alternate (the same motion, half the speed);
// the compensation is a function of the phase, so learning carries over between them.
TEST(RecursiveLearning, RrilcTrialsOfDifferentDurationShareTheCompensation) {
  const double alpha_x = 4.0;
  const Basis basis = Basis::gaussian(25, alpha_x, 0.5);
  BasisActivation activation(25);
  RecursiveLearningParams params;
  params.q = 1.0;
  params.learning_gain = 0.5;
  params.delay_samples = 1;
  Rrilc rrilc(25, 1, params);
  Eigen::VectorXd error(1), u(1);
  std::vector<double> rms;
  for (int l = 0; l < 10; ++l) {
    const int ticks = l % 2 == 0 ? 200 : 400;
    double sum = 0.0;
    u.setZero();
    rrilc.start_cycle();
    for (int k = 0; k < ticks; ++k) {
      const double s = static_cast<double>(k) / (ticks - 1);
      const double y = u[0] + disturbance(s);
      error[0] = -y;
      sum += y * y;
      basis.evaluate(std::exp(-alpha_x * s), activation);
      rrilc.step(activation, error, u);
    }
    rrilc.finish_trial();
    rms.push_back(std::sqrt(sum / ticks));
  }
  // Both durations end far below the first trial's error (the residual is the encoding and the
  // one-tick delay, which is half the phase lag in the slow trials).
  EXPECT_LT(rms[8], 0.05 * rms[0]);
  EXPECT_LT(rms[9], 0.05 * rms[0]);
}

TEST(RecursiveLearning, StepStartCycleAndFinishTrialDoNotAllocate) {
  RecursiveLearningParams params;
  params.feedback_gain = 0.1;
  RecursiveLearning rr(25, 3, params);
  const Basis basis = Basis::von_mises(25, 0.5);
  BasisActivation activation(25);
  Eigen::VectorXd error = Eigen::VectorXd::Ones(3), command(3), sigma(3);
  const long mallocs = test::count_mallocs([&] {
    rr.start_cycle();
    for (int k = 0; k < 100; ++k) {
      basis.evaluate(0.06 * k, activation);
      rr.step(activation, error, command);
    }
    rr.feedforward(activation, sigma);
    rr.finish_trial();
  });
  EXPECT_EQ(mallocs, 0);
}

}  // namespace
}  // namespace tandem
