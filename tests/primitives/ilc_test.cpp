#include "tandem/primitives/ilc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>

#include "input_error_message.hpp"
#include "malloc_counter.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

using test::message_of;

double disturbance(double s) { return 0.02 * std::sin(std::numbers::pi * s) + 0.01 * s; }

// One trial of `ticks` control ticks on the plant y(k) = gain u(k - 1) + dist(s_k), reference 0,
// error e = 0 - y. Returns the RMS error of the trial.
double run_trial(Ilc& ilc, int ticks, double gain) {
  Eigen::VectorXd error(1), command = Eigen::VectorXd::Zero(1);
  double sum = 0.0;
  for (int k = 0; k < ticks; ++k) {
    const double s = static_cast<double>(k) / (ticks - 1);
    const double y = gain * command[0] + disturbance(s);
    error[0] = -y;
    sum += y * y;
    ilc.step(s, error, command);
  }
  ilc.finish_trial();
  return std::sqrt(sum / ticks);
}

TEST(Ilc, InvalidParametersAreRejectedWithTheirMessage) {
  IlcParams params;
  params.q = 1.5;
  EXPECT_EQ(message_of([&] { Ilc(1, params); }), "ilc.q must be in (0, 1], got 1.5");
  params = {};
  params.samples = 1;
  EXPECT_EQ(message_of([&] { params.validate(); }), "ilc.samples must be >= 2, got 1");
  params = {};
  params.learning_gain = 0.0;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "ilc.learning_gain must be > 0 and finite, got 0");
  params = {};
  params.delay_samples = -1;
  EXPECT_EQ(message_of([&] { params.validate(); }), "ilc.delay_samples must be >= 0, got -1");
  params = {};
  params.feedback_gain = -0.1;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "ilc.feedback_gain must be >= 0 and finite, got -0.1");
  EXPECT_EQ(message_of([] { Ilc(0, IlcParams{}); }), "ilc.dofs must be >= 1, got 0");
}

// With one control tick per grid point, y(k) = G u(k - 1) + dist and d = 1, eq 9 reads
// u_{l+1}(k) = u_l(k) - L (G u_l(k) + dist(k + 1)): the error at every grid point contracts by
// |1 - L G| = 0.5 per trial, so the known answer u*(k) = -dist(s_{k+1}) / G is reached.
TEST(Ilc, DelayCompensatingIlcConvergesToTheKnownCompensation) {
  IlcParams params;
  params.samples = 101;
  params.q = 1.0;
  params.learning_gain = 1.0;
  params.delay_samples = 1;
  Ilc ilc(1, params);
  const double gain = 0.5;
  const double first = run_trial(ilc, 101, gain);
  double last = first;
  for (int l = 0; l < 40; ++l) last = run_trial(ilc, 101, gain);
  // 0.5^40 of the first error is ~1e-14; the first grid point (u(-1) = 0 is not learnable) keeps
  // its disturbance dist(0) = 0, so the RMS is round-off.
  EXPECT_LT(last, 1e-10);
  EXPECT_GT(first, 1e-3);
  for (int k = 0; k + 1 < params.samples; ++k) {
    const double s_next = static_cast<double>(k + 1) / (params.samples - 1);
    EXPECT_NEAR(ilc.feedforward_samples()(k, 0), -disturbance(s_next) / gain, 1e-10) << k;
  }
  EXPECT_EQ(ilc.trials(), 41);
}

// Without the delay (d = 0) the same plant learns from the wrong sample: the error stays far
// from zero (here it even grows), which is why d must match the plant delay.
TEST(Ilc, WrongDelayDoesNotReachTheCompensation) {
  IlcParams params;
  params.samples = 101;
  params.q = 1.0;
  params.learning_gain = 1.0;
  params.delay_samples = 0;
  Ilc ilc(1, params);
  double last = 0.0;
  for (int l = 0; l < 40; ++l) last = run_trial(ilc, 101, 0.5);
  EXPECT_GT(last, 1e-4);
}

// Trials timed by the phase: durations of 101, 303 and 202 ticks alternate. The learned signal
// is a function of progress, so it still converges; the residual comes from the grid (a tick
// between grid points sees the interpolated feed-forward), bounded by the disturbance's change
// over one tick times the plant delay: below 2 % of the first trial's error.
TEST(Ilc, TrialsOfDifferentDurationStillConverge) {
  IlcParams params;
  params.samples = 101;
  params.q = 1.0;
  params.learning_gain = 1.0;
  params.delay_samples = 1;
  Ilc ilc(1, params);
  const int durations[] = {101, 303, 202};
  const double first = run_trial(ilc, 101, 0.5);
  double last = first;
  for (int l = 0; l < 60; ++l) last = run_trial(ilc, durations[l % 3], 0.5);
  EXPECT_LT(last, 0.02 * first);
}

// Current-iteration ILC (eq 10): the feedback C e already acts within the first trial, so the
// first trial's error is smaller than with standard ILC, and both converge. Its fixed points obey
// C e(k) + L e(k + 1) = 0, so C < L is needed for e -> 0.
TEST(Ilc, CurrentIterationIlcReducesTheFirstTrialErrorAndConverges) {
  IlcParams standard;
  standard.samples = 101;
  standard.q = 1.0;
  standard.learning_gain = 1.5;
  standard.delay_samples = 1;
  IlcParams current = standard;
  current.feedback_gain = 0.5;
  Ilc ilc(1, standard);
  Ilc ci_ilc(1, current);
  const double first_standard = run_trial(ilc, 101, 0.5);
  const double first_current = run_trial(ci_ilc, 101, 0.5);
  // y(k + 1) = -C G y(k) + dist: on the slowly varying disturbance the feedback leaves about
  // 1 / (1 + C G) = 0.8 of it.
  EXPECT_LT(first_current, 0.85 * first_standard);
  EXPECT_GT(first_current, 0.75 * first_standard);
  double last_standard = 0.0, last_current = 0.0;
  for (int l = 0; l < 40; ++l) {
    last_standard = run_trial(ilc, 101, 0.5);
    last_current = run_trial(ci_ilc, 101, 0.5);
  }
  EXPECT_LT(last_standard, 1e-10);
  EXPECT_LT(last_current, 1e-10);
}

// Feedback given by the caller is what the trial applied and what the next trial learns from:
// passing C e as the feedback reproduces feedback_gain = C bit for bit over several trials.
TEST(Ilc, CallerFeedbackEqualsTheFeedbackGain) {
  IlcParams inner;
  inner.samples = 51;
  inner.feedback_gain = 0.5;
  inner.learning_gain = 1.5;
  IlcParams outer = inner;
  outer.feedback_gain = 0.0;
  Ilc a(1, inner);
  Ilc b(1, outer);
  Eigen::VectorXd error(1), feedback(1), u_a = Eigen::VectorXd::Zero(1),
                                         u_b = Eigen::VectorXd::Zero(1);
  for (int l = 0; l < 4; ++l) {
    for (int k = 0; k < 51; ++k) {
      const double s = k / 50.0;
      error[0] = -(0.5 * u_a[0] + disturbance(s));
      a.step(s, error, u_a);
      feedback[0] = 0.5 * error[0];
      b.step(s, error, feedback, u_b);
      EXPECT_EQ(u_a[0], u_b[0]) << l << " " << k;
    }
    a.finish_trial();
    b.finish_trial();
  }
  EXPECT_EQ(a.feedforward_samples(), b.feedforward_samples());
}

// Q < 1 trades a steady-state error for robustness: the fixed point of u = Q (u - L (G u +
// dist)) is u = -Q L dist / (1 - Q + Q L G), leaving the error e = -dist (1 - Q) / (1 - Q + Q L G).
TEST(Ilc, QBelowOneLeavesTheAnalyticSteadyStateError) {
  IlcParams params;
  params.samples = 51;
  params.q = 0.9;
  params.learning_gain = 1.0;
  params.delay_samples = 1;
  Ilc ilc(1, params);
  const double gain = 0.5;
  for (int l = 0; l < 200; ++l) run_trial(ilc, 51, gain);
  const double ratio = (1.0 - params.q) / (1.0 - params.q + params.q * params.learning_gain * gain);
  for (int k = 0; k + 1 < params.samples; ++k) {
    const double s_next = static_cast<double>(k + 1) / (params.samples - 1);
    const double e = -(gain * ilc.feedforward_samples()(k, 0) + disturbance(s_next));
    // Contraction |Q (1 - L G)| = 0.45 per trial: after 200 trials only round-off remains.
    EXPECT_NEAR(e, -disturbance(s_next) * ratio, 1e-12) << k;
  }
}

TEST(Ilc, StepAndFinishTrialDoNotAllocate) {
  IlcParams params;
  params.feedback_gain = 0.1;
  Ilc ilc(7, params);
  Eigen::VectorXd error = Eigen::VectorXd::Ones(7), command(7), ff(7);
  const long mallocs = test::count_mallocs([&] {
    for (int k = 0; k < 50; ++k) ilc.step(k / 49.0, error, command);
    ilc.finish_trial();
    ilc.feedforward(0.3, ff);
  });
  EXPECT_EQ(mallocs, 0);
}

}  // namespace
}  // namespace tandem
