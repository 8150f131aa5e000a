#include "tandem/primitives/orientation_dmp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "malloc_counter.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return 2.0 * quaternion_log(a * b.conjugate()).norm();
}

// Demonstration: minimum-jerk rotation by 1.2 rad about a fixed axis, composed with a wobble
// 0.3 sin(pi s) about a second axis, over 1 s at 1 kHz.
Eigen::MatrixXd demo_quaternions(double dt_s, int samples) {
  const Eigen::Vector3d axis_a = Eigen::Vector3d(1.0, 2.0, -0.5).normalized();
  const Eigen::Vector3d axis_b = Eigen::Vector3d(0.0, 0.3, 1.0).normalized();
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()));
  Eigen::MatrixXd q(samples, 4);
  for (int t = 0; t < samples; ++t) {
    const double s = t * dt_s / ((samples - 1) * dt_s);
    const double p = 10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s;
    const Eigen::Quaterniond qt =
        Eigen::Quaterniond(Eigen::AngleAxisd(1.2 * p, axis_a)) *
        Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * std::sin(std::numbers::pi * s), axis_b)) * q0;
    q.row(t) << qt.w(), qt.x(), qt.y(), qt.z();
  }
  return q;
}

TEST(OrientationDmp, LogAndExpAreInverse) {
  const Eigen::Vector3d r(0.3, -0.7, 0.2);
  const Eigen::Quaterniond q = quaternion_exp(r);
  EXPECT_NEAR(q.coeffs().norm(), 1.0, 1e-15);
  EXPECT_LT((quaternion_log(q) - r).norm(), 1e-15);
  // -q is the same rotation: same log. Angle of AngleAxis(a) is 2 |log|.
  EXPECT_LT((quaternion_log(Eigen::Quaterniond(-q.coeffs())) - r).norm(), 1e-15);
  const Eigen::Quaterniond aa(Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(2.0 * quaternion_log(aa).norm(), 0.9, 1e-15);
  EXPECT_LT(quaternion_log(Eigen::Quaterniond::Identity()).norm(), 1e-300);
}

TEST(OrientationDmp, UnforcedRotatesAlongTheGeodesicCriticallyDamped) {
  OrientationDmpParams params;
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, -1.0, 2.0).normalized();
  const Eigen::Quaterniond goal(Eigen::AngleAxisd(1.5, axis));
  OrientationDmp dmp(params, Eigen::MatrixXd::Zero(params.kernels, 3),
                     Eigen::Quaterniond::Identity(), goal, 1.0);
  OrientationDmpState state = dmp.initial_state();
  OrientationDmpWorkspace ws = dmp.make_workspace();
  // About a fixed axis the error angle e obeys the scalar critically damped DMP:
  // e(t) = e0 (1 + lambda t) exp(-lambda t), lambda = alpha_z / (2 tau) = 24 /s.
  const double lambda = params.alpha_z / 2.0;
  double max_err = 0.0;
  double previous = 1.5;
  for (int k = 1; k <= 1000; ++k) {
    dmp.step(state, 1e-3, ws);
    const double t = k * 1e-3;
    const double remaining = angle_between(goal, state.q_WB);
    max_err =
        std::max(max_err, std::abs(remaining - 1.5 * (1.0 + lambda * t) * std::exp(-lambda * t)));
    ASSERT_LE(remaining, previous + 1e-12);  // monotone, no overshoot
    previous = remaining;
    // Renormalized every step: unit to rounding.
    ASSERT_NEAR(state.q_WB.coeffs().norm(), 1.0, 1e-14);
    // Stays on the geodesic: the rotation from the start is about `axis`.
    const Eigen::Vector3d r = quaternion_log(state.q_WB);
    ASSERT_LT((r - r.dot(axis) * axis).norm(), 1e-12);
  }
  // Semi-implicit Euler, first order: ~ lambda dt / 2 = 1.2 % of the 1.5 rad step.
  EXPECT_LT(max_err, 0.012 * 1.5);
  EXPECT_LT(angle_between(goal, state.q_WB), 1e-6);
}

TEST(OrientationDmp, FitReproducesDemonstrationStaysUnitAndReachesGoal) {
  const double dt_s = 1e-3;
  const int samples = 1001;
  const Eigen::MatrixXd demo = demo_quaternions(dt_s, samples);
  const OrientationDmpFit fit = fit_orientation_dmp({}, demo, dt_s);
  OrientationDmpState state = fit.dmp.initial_state();
  OrientationDmpWorkspace ws = fit.dmp.make_workspace();
  double sq = 0.0;
  double max_norm_err = 0.0;
  for (int k = 1; k < samples; ++k) {
    fit.dmp.step(state, dt_s, ws);
    const Eigen::Quaterniond ref(demo(k, 0), demo(k, 1), demo(k, 2), demo(k, 3));
    const double e = angle_between(ref, state.q_WB);
    sq += e * e;
    max_norm_err = std::max(max_norm_err, std::abs(state.q_WB.coeffs().norm() - 1.0));
  }
  // The demonstration sweeps 1.2 rad; as for positions (the discrete DMP reproduces minimum jerk
  // within 0.5 % of the range), the rotation error RMS stays below 0.5 % of 1.2 rad.
  EXPECT_LT(std::sqrt(sq / (samples - 1)), 0.005 * 1.2);
  EXPECT_LT(max_norm_err, 1e-14);
  // The forcing term decays with x = exp(-alpha_x t / tau): its remaining pull f / (alpha_z
  // beta_z) is ~3e-3 rad at 2.5 tau but below 1e-5 rad after 6 tau (x = 6e-6).
  for (int k = 0; k < 5000; ++k) fit.dmp.step(state, dt_s, ws);
  EXPECT_LT(angle_between(fit.dmp.goal(), state.q_WB), 1e-4);
}

TEST(OrientationDmp, NewGoalIsReached) {
  const double dt_s = 1e-3;
  OrientationDmp dmp = fit_orientation_dmp({}, demo_quaternions(dt_s, 1001), dt_s).dmp;
  const Eigen::Quaterniond goal(Eigen::AngleAxisd(-2.0, Eigen::Vector3d::UnitZ()));
  OrientationDmpState state = dmp.initial_state();
  OrientationDmpWorkspace ws = dmp.make_workspace();
  for (int k = 0; k < 400; ++k) dmp.step(state, dt_s, ws);
  dmp.set_goal(goal);
  for (int k = 0; k < 5600; ++k) dmp.step(state, dt_s, ws);
  // 6 s in: x = e^-12, the forcing pull is below 1e-5 rad and the linear part has converged.
  EXPECT_LT(angle_between(goal, state.q_WB), 1e-3);
  EXPECT_NEAR(state.q_WB.coeffs().norm(), 1.0, 1e-14);
}

TEST(OrientationDmp, StepDoesNotAllocate) {
  const double dt_s = 1e-3;
  OrientationDmp dmp = fit_orientation_dmp({}, demo_quaternions(dt_s, 101), dt_s).dmp;
  OrientationDmpState state = dmp.initial_state();
  OrientationDmpWorkspace ws = dmp.make_workspace();
  const Eigen::Vector3d c(0.1, 0.0, 0.0);
  const Eigen::Vector3d d(0.0, 0.2, 0.0);
  const long mallocs = test::count_mallocs([&] {
    dmp.step(state, dt_s, ws);
    dmp.step(state, dt_s, ws, c, d);
  });
  EXPECT_EQ(mallocs, 0);
}

TEST(OrientationDmp, BadInputNamesThePlace) {
  Eigen::MatrixXd demo = demo_quaternions(1e-3, 20);
  demo.row(7) *= 1.1;
  try {
    fit_orientation_dmp({}, demo, 1e-3);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "fit_orientation_dmp: row 7 must be a unit quaternion (|norm - 1| <= 1e-6), got "
                 "norm 1.100000");
  }
  OrientationDmpParams params;
  params.beta_z = -2.0;
  try {
    params.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "OrientationDmpParams: beta_z must be finite and > 0, got -2.000000");
  }
  try {
    OrientationDmp dmp({}, Eigen::MatrixXd::Zero(25, 2), Eigen::Quaterniond::Identity(),
                       Eigen::Quaterniond::Identity(), 1.0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "OrientationDmp: weights must be 25 x 3 (kernels x axes), got 25 x 2");
  }
}

}  // namespace
}  // namespace tandem
