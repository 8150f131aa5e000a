#include "tandem/primitives/repetitive_control.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "input_error_message.hpp"
#include "malloc_counter.hpp"
#include "tandem/primitives/coupling.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/primitives/periodic_dmp.hpp"

namespace tandem {
namespace {

constexpr double kPi = std::numbers::pi;

using test::message_of;

TEST(RepetitiveControl, InvalidFilterParametersAreRejectedWithTheirMessage) {
  RepetitiveControlParams params;
  params.epsilon = 1.7;
  EXPECT_EQ(message_of([&] { RepetitiveControl(1, params); }),
            "rc.epsilon must be in (0, 1], got 1.7");
  params.epsilon = 0.0;
  EXPECT_EQ(message_of([&] { params.validate(); }), "rc.epsilon must be in (0, 1], got 0");
  params = {};
  params.alpha1 = 0.3;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "rc.alpha0 and rc.alpha1 must be such that 2 alpha1 + alpha0 = 1, got 2 * 0.3 + 0.5 = "
            "1.1");
  params = {};
  params.alpha1 = 0.0;
  params.alpha0 = 1.0;
  EXPECT_EQ(message_of([&] { params.validate(); }), "rc.alpha1 must be > 0 and finite, got 0");
  params = {};
  params.learning_gain = -0.5;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "rc.learning_gain must be > 0 and finite, got -0.5");
  params = {};
  params.samples_per_period = 2;
  EXPECT_EQ(message_of([&] { params.validate(); }), "rc.samples_per_period must be >= 3, got 2");
  PhaseFeedforwardParams ff;
  ff.forgetting = 1.01;
  EXPECT_EQ(message_of([&] { PhaseFeedforward(25, 1, ff); }),
            "rc.feedforward.forgetting must be in (0, 1], got 1.01");
}

// A constant error e during the first period fills the line with v = L e; the second period
// outputs epsilon (alpha1 + alpha0 + alpha1) L e = epsilon L e exactly (eq 13-14).
TEST(RepetitiveControl, DelayLineReplaysTheFilteredPreviousPeriod) {
  RepetitiveControlParams params;
  params.samples_per_period = 10;
  params.learning_gain = 0.5;
  params.epsilon = 0.8;
  RepetitiveControl rc(2, params);
  const Eigen::Vector2d error(1.0, -2.0);
  Eigen::Vector2d out;
  for (int k = 0; k < 10; ++k) {
    rc.step(2.0 * kPi * (k + 0.5) / 10.0, error, out);
    EXPECT_EQ(out, Eigen::Vector2d::Zero());
  }
  rc.step(2.0 * kPi * 10.5 / 10.0, Eigen::Vector2d::Zero(), out);
  EXPECT_EQ(rc.periods(), 1);
  EXPECT_NEAR(out[0], 0.8 * 0.5, 1e-15);
  EXPECT_NEAR(out[1], -0.8 * 1.0, 1e-15);
}

// Plant y = u_rc + dist(phi), reference 0, e = -y, one tick per bin. The line is circulant, so
// each harmonic m of the disturbance evolves on its own with
// Q_m = epsilon (alpha0 + 2 alpha1 cos(2 pi m / T)): the period-to-period map
// u <- Q_m ((1 - L) u - L dist) has the fixed point error e = -dist (1 - Q_m) / (1 - Q_m + Q_m L).
double steady_error_amplitude(double epsilon, int periods, double* first_rms = nullptr) {
  RepetitiveControlParams params;
  params.samples_per_period = 200;
  params.learning_gain = 0.5;
  params.epsilon = epsilon;
  RepetitiveControl rc(1, params);
  Eigen::VectorXd error(1), u = Eigen::VectorXd::Zero(1);
  double max_abs = 0.0;
  for (int p = 0; p < periods; ++p) {
    double sum = 0.0;
    max_abs = 0.0;
    for (int k = 0; k < 200; ++k) {
      const double phi = 2.0 * kPi * (p * 200 + k + 0.5) / 200.0;
      const double y = u[0] + 0.3 * std::sin(phi);
      error[0] = -y;
      sum += y * y;
      max_abs = std::max(max_abs, std::abs(y));
      rc.step(phi, error, u);
    }
    if (p == 0 && first_rms != nullptr) *first_rms = std::sqrt(sum / 200.0);
  }
  return max_abs;
}

TEST(RepetitiveControl, PeriodicDisturbanceIsRejectedToTheAnalyticSteadyState) {
  for (const double epsilon : {1.0, 0.95, 0.7}) {
    const double q = epsilon * (0.5 + 0.5 * std::cos(2.0 * kPi / 200.0));
    const double ratio = (1.0 - q) / (1.0 - q + 0.5 * q);
    // Contraction |Q (1 - L)| <= 0.5 per period: after 80 periods the transient is < 1e-24; the
    // sampled peak of a 200-sample sine is within 1 - cos(pi / 200) = 1.2e-4 of the amplitude.
    EXPECT_NEAR(steady_error_amplitude(epsilon, 80), 0.3 * ratio, 1.3e-4 * 0.3 * ratio + 1e-15)
        << epsilon;
  }
}

TEST(RepetitiveControl, EpsilonOneDrivesThePeriodicErrorTowardsZero) {
  double first_rms = 0.0;
  const double last_peak = steady_error_amplitude(1.0, 60, &first_rms);
  // Analytic residual 1 - Q = 2.5e-4 of the disturbance (Q's low-pass at the fundamental).
  EXPECT_LT(last_peak, 1e-3 * first_rms);
  EXPECT_GT(first_rms, 0.2);
  // Larger epsilon, smaller steady-state error (P2 Fig 3).
  EXPECT_LT(steady_error_amplitude(1.0, 60), steady_error_amplitude(0.9, 60));
  EXPECT_LT(steady_error_amplitude(0.9, 60), steady_error_amplitude(0.7, 60));
}

// The phase times the line: with only 100 ticks per period on a 200-bin line, every other bin is
// filled from its neighbour and the disturbance is still rejected to well below 1 %.
TEST(RepetitiveControl, FasterPhaseThanTheLineStillLearns) {
  RepetitiveControlParams params;
  params.samples_per_period = 200;
  params.learning_gain = 0.5;
  params.epsilon = 1.0;
  RepetitiveControl rc(1, params);
  Eigen::VectorXd error(1), u = Eigen::VectorXd::Zero(1);
  double first = 0.0, last = 0.0;
  for (int p = 0; p < 60; ++p) {
    double sum = 0.0;
    for (int k = 0; k < 100; ++k) {
      const double phi = 2.0 * kPi * (p * 100 + k + 0.25) / 100.0;
      const double y = u[0] + 0.3 * std::sin(phi) + 0.1 * std::cos(2.0 * phi);
      error[0] = -y;
      sum += y * y;
      rc.step(phi, error, u);
    }
    (p == 0 ? first : last) = std::sqrt(sum / 100.0);
  }
  EXPECT_LT(last, 0.01 * first);
}

// DMP phase stopping holds or slightly reverses the phase; that is no new period.
TEST(RepetitiveControl, PhaseStoppingIsNotAPeriodWrap) {
  RepetitiveControlParams params;
  params.samples_per_period = 100;
  RepetitiveControl rc(1, params);
  Eigen::VectorXd error = Eigen::VectorXd::Ones(1), u(1);
  const double bin = 2.0 * kPi / 100.0;
  for (int k = 0; k < 50; ++k) rc.step((k + 0.5) * bin, error, u);
  for (int k = 0; k < 20; ++k) rc.step(49.5 * bin, error, u);         // held
  for (int k = 49; k >= 45; --k) rc.step((k + 0.5) * bin, error, u);  // pushed back
  EXPECT_EQ(rc.periods(), 0);
  for (int k = 45; k < 100; ++k) rc.step((k + 0.5) * bin, error, u);
  rc.step(100.5 * bin, error, u);
  EXPECT_EQ(rc.periods(), 1);
  // Every bin saw e = 1 only, so the line holds L e = 0.5 everywhere.
  EXPECT_LT((rc.previous_period().array() - 0.5).abs().maxCoeff(), 1e-15);
}

TEST(PhaseFeedforward, LearnsAConstantTargetOverThePhase) {
  const Basis basis = Basis::von_mises(25, 0.5);
  PhaseFeedforward ff(25, 2);
  BasisActivation activation(25);
  const Eigen::Vector2d target(0.3, -0.1);
  for (int k = 0; k < 5000; ++k) {
    basis.evaluate(2.0 * kPi * k / 1000.0, activation);
    ff.update(activation, target);
  }
  Eigen::Vector2d out;
  basis.evaluate(1.234, activation);
  ff.evaluate(activation, out);
  // Every weight converges to the target (per-kernel fit of a constant, lambda = 0.99 forgets the
  // zero start); the normalized mixture then returns it. 5 periods leave < 1e-6.
  EXPECT_NEAR(out[0], 0.3, 1e-6);
  EXPECT_NEAR(out[1], -0.1, 1e-6);
}

struct MovingContactResult {
  std::vector<double> rms_force_error_n;  // per period
};

// P2 IV, Fig 2: keep F_des = 5 N on an object moving as o(t) = 0.5 + 0.05 sin(Omega t) (m) with a
// periodic DMP whose initial path has the right frequency but too small an amplitude
// (0.5 + 0.02 sin(phi)). Perfect tracking (R1 = 1); the force is a virtual spring (eq 9) of
// 1000 N/m; the pressing force the robot exerts is -F(eq 9) = k_env (y - o). Velocity coupling
// C = k (F_des - F) + c_ff with c_ff the ILWR encoding (eq 11) of the RC output. 1 kHz.
MovingContactResult moving_contact(bool feedforward, double epsilon, int periods,
                                   double noise_m = 0.0) {
  std::mt19937_64 rng(20240607);  // fixed seed
  std::uniform_real_distribution<double> noise(-noise_m, noise_m);
  const double omega = 2.0 * kPi, dt = 0.001;
  const PeriodicDmpParams params;
  Eigen::MatrixXd samples(1000, 1);
  for (int i = 0; i < 1000; ++i) samples(i, 0) = 0.5 + 0.02 * std::sin(omega * i * dt);
  PeriodicDmpFit fit = fit_periodic_dmp(params, samples, dt, omega);
  const PeriodicDmp& dmp = fit.dmp;
  PeriodicDmpState state = fit.initial_state;
  PeriodicDmpWorkspace ws = dmp.make_workspace();
  VirtualSpringParams spring;
  spring.stiffness_n_per_m = 1000.0;
  const ForceCoupling coupling(1, 0.1);
  RepetitiveControlParams rc_params;
  rc_params.samples_per_period = 1000;
  rc_params.learning_gain = 0.15;
  rc_params.epsilon = epsilon;
  RepetitiveControl rc(1, rc_params);
  PhaseFeedforward ff(params.kernels, 1);
  BasisActivation activation(params.kernels);
  const Eigen::VectorXd desired = Eigen::VectorXd::Constant(1, 5.0);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
  Eigen::VectorXd force(1), error(1), u_rc(1), c_ff = Eigen::VectorXd::Zero(1), c(1);
  MovingContactResult result;
  double t = 0.0;
  for (int p = 0; p < periods; ++p) {
    double sum = 0.0;
    for (int i = 0; i < 1000; ++i) {
      const double object_m = 0.5 + 0.05 * std::sin(omega * t);
      // The controller sees the force from a noisy robot position; the score uses the true one.
      const double true_force = -object_spring_force_n(spring, object_m, state.y[0]);
      const double measured_y = state.y[0] + (noise_m > 0.0 ? noise(rng) : 0.0);
      force[0] = -object_spring_force_n(spring, object_m, measured_y);
      error = desired - force;
      sum += (5.0 - true_force) * (5.0 - true_force);
      dmp.basis().evaluate(state.phase_rad, activation);
      if (feedforward) {
        rc.step(state.phase_rad, error, u_rc);
        ff.update(activation, u_rc);
        ff.evaluate(activation, c_ff);
      }
      coupling.velocity_coupling(desired, force, c_ff, c);
      dmp.step(state, dt, ws, activation, c, zero);
      t += dt;
    }
    result.rms_force_error_n.push_back(std::sqrt(sum / 1000.0));
  }
  return result;
}

TEST(RepetitiveControl, MovingContactFeedbackPlusFeedforwardBeatsFeedbackAlone) {
  const MovingContactResult fb = moving_contact(false, 0.95, 40);
  const MovingContactResult fb_ff = moving_contact(true, 0.95, 40);
  const double ratio = fb.rms_force_error_n.back() / fb_ff.rms_force_error_n.back();
  // P2 reports about 25x; this set-up gives about 26x. Feedback alone repeats its error.
  EXPECT_GE(ratio, 15.0) << fb.rms_force_error_n.back() << " / " << fb_ff.rms_force_error_n.back();
  EXPECT_NEAR(fb.rms_force_error_n[10], fb.rms_force_error_n.back(), 1e-3);
}

// P2 IV: with epsilon = 1 learning converges apparently and then diverges; a smaller epsilon
// does not. Both start alike; epsilon = 1 reaches a lower minimum first.
TEST(RepetitiveControl, EpsilonOneDivergesAfterApparentConvergence) {
  const MovingContactResult one = moving_contact(true, 1.0, 150);
  const MovingContactResult robust = moving_contact(true, 0.85, 150);
  const auto& e1 = one.rms_force_error_n;
  const double minimum = *std::min_element(e1.begin(), e1.begin() + 30);
  EXPECT_LT(minimum, 0.2 * e1.front());
  EXPECT_GT(e1.back(), 5.0 * minimum);
  const auto& e2 = robust.rms_force_error_n;
  EXPECT_LT(e2.back(), 1.05 * e2[50]);
  EXPECT_LT(e2.back(), 0.2 * e2.front());
}

// P2 IV, Fig 3: 1 cm of noise on the measured position (here +-10 N of apparent force) raises
// the steady error of the true force. Measured RMS in the last period: 0.09 N clean, 4.0 N noisy
// (feedback alone with the same noise: 4.5 N).
TEST(RepetitiveControl, PositionNoiseRaisesTheSteadyError) {
  const MovingContactResult clean = moving_contact(true, 0.95, 30);
  const MovingContactResult noisy = moving_contact(true, 0.95, 30, 0.01);
  EXPECT_GT(noisy.rms_force_error_n.back(), 10.0 * clean.rms_force_error_n.back());
}

TEST(RepetitiveControl, StepAndFeedforwardDoNotAllocate) {
  RepetitiveControl rc(7, RepetitiveControlParams{});
  PhaseFeedforward ff(25, 7);
  const Basis basis = Basis::von_mises(25, 0.5);
  BasisActivation activation(25);
  Eigen::VectorXd error = Eigen::VectorXd::Ones(7), u(7), c_ff(7);
  const long mallocs = test::count_mallocs([&] {
    for (int k = 0; k < 300; ++k) {
      const double phi = 2.0 * kPi * k / 100.0;
      basis.evaluate(phi, activation);
      rc.step(phi, error, u);
      ff.update(activation, u);
      ff.evaluate(activation, c_ff);
    }
  });
  EXPECT_EQ(mallocs, 0);
}

}  // namespace
}  // namespace tandem
