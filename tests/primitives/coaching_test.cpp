#include "tandem/primitives/coaching.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "input_error_message.hpp"
#include "malloc_counter.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/primitives/force_adaptation.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

constexpr double kPi = std::numbers::pi;

using test::message_of;

TEST(ForceCoaching, DeadZonesAndDirectionsDecoupleTheTutorsForce) {
  ForceCoachingParams params;
  params.gain_per_n = 0.5;
  params.dead_zone_n = Eigen::Vector3d(2.0, 2.0, 3.0);
  params.enabled = Eigen::Matrix<bool, 3, 1>(true, true, false);
  Eigen::Vector3d error;
  // x: 5 N pushes 3 N beyond the zone; y: 1.5 N friction stays inside; z: contact, disabled.
  force_coaching_error(params, Eigen::Vector3d(5.0, -1.5, -20.0), error);
  EXPECT_EQ(error, Eigen::Vector3d(1.5, 0.0, 0.0));
  force_coaching_error(params, Eigen::Vector3d(-4.0, -2.5, 0.0), error);
  EXPECT_EQ(error, Eigen::Vector3d(-1.0, -0.25, 0.0));
}

TEST(ForceCoaching, InvalidParametersAreRejectedWithTheirMessage) {
  ForceCoachingParams params;
  params.gain_per_n = 0.0;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "coaching.gain_per_n must be > 0 and finite, got 0");
  params = {};
  params.dead_zone_n[2] = -1.0;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "coaching.dead_zone_n[2] must be >= 0 and finite, got -1");
  GestureFieldParams gesture;
  gesture.min_distance_m = 0.2;
  EXPECT_EQ(message_of([&] { gesture.validate(); }),
            "coaching.gesture.min_distance_m must be in (0, 0.1), got 0.2");
  CoachingParams coaching;
  coaching.p_floor = 0.0;
  EXPECT_EQ(message_of([&] { coaching.validate(); }),
            "coaching.p_floor must be > 0 and finite, got 0");
}

// P1 eq 19 with the paper's numbers: (0.001 / p^2 - 0.1) / 40 inside 0.1 m, 0 outside, mirrored
// for pulling.
TEST(GestureField, FollowsEquation19AndIsContinuousAtItsRadius) {
  const GestureFieldParams params;
  EXPECT_DOUBLE_EQ(gesture_field_error(params, 0.05, true), (0.001 / 0.0025 - 0.1) / 40.0);
  EXPECT_DOUBLE_EQ(gesture_field_error(params, 0.05, false), -(0.001 / 0.0025 - 0.1) / 40.0);
  EXPECT_EQ(gesture_field_error(params, 0.11, true), 0.0);
  EXPECT_EQ(gesture_field_error(params, 0.11, false), 0.0);
  // Continuous at p = R: both sides tend to 0 (the a / R^2 offset cancels a / p^2 at R).
  EXPECT_NEAR(gesture_field_error(params, 0.1, true), 0.0, 1e-17);
  EXPECT_NEAR(gesture_field_error(params, 0.1, false), 0.0, 1e-17);
  // Quadratic growth with proximity, finite at p = 0 (clamped to 1 cm).
  EXPECT_GT(gesture_field_error(params, 0.02, true), 4.0 * gesture_field_error(params, 0.05, true));
  EXPECT_DOUBLE_EQ(gesture_field_error(params, 0.0, true), gesture_field_error(params, 0.01, true));
}

// P1 V, Fig 6-7: a wiping DMP (x = 0.1 sin(phi), y = 0.05 cos(2 phi), z = 0; 2 s period) keeps
// contact with the table (18 N in z, coaching disabled there) while the tutor pushes in x with
// 10 N during the phase window [1.0, 1.6] rad for four periods. Afterwards the path differs
// from the original only in and around the pushed window; y and z do not change at all.
TEST(Coaching, PushingChangesThePathOnlyInsideThePushedPhaseWindow) {
  const double omega = kPi, dt = 0.001;
  const int ticks = 2000;
  Eigen::MatrixXd samples(ticks, 3);
  for (int i = 0; i < ticks; ++i) {
    const double phi = omega * i * dt;
    samples.row(i) << 0.1 * std::sin(phi), 0.05 * std::cos(2.0 * phi), 0.0;
  }
  PeriodicDmpFit fit = fit_periodic_dmp(PeriodicDmpParams{}, samples, dt, omega);
  PeriodicDmp& dmp = fit.dmp;
  const PeriodicDmp original = dmp;
  ForceCoachingParams force_params;
  force_params.gain_per_n = 0.04;
  force_params.enabled = Eigen::Matrix<bool, 3, 1>(true, true, false);
  Coaching coaching(dmp);
  BasisActivation activation(dmp.kernels());
  PeriodicDmpState state = fit.initial_state;
  PeriodicDmpWorkspace ws = dmp.make_workspace();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(3);
  Eigen::Vector3d error;
  for (int k = 0; k < 6 * ticks; ++k) {
    const bool pushing = k < 4 * ticks && state.phase_rad >= 1.0 && state.phase_rad <= 1.6;
    const Eigen::Vector3d force(pushing ? 10.0 : 0.5, 0.8, -18.0);  // friction in y, contact in z
    force_coaching_error(force_params, force, error);
    dmp.basis().evaluate(state.phase_rad, activation);
    coaching.step(dmp, activation, error);
    dmp.step(state, dt, ws, activation, zero, zero);
  }
  EXPECT_EQ(dmp.weights().col(1), original.weights().col(1));
  EXPECT_EQ(dmp.weights().col(2), original.weights().col(2));
  // Roll out both DMPs from the same state for one settled period and compare x by phase.
  PeriodicDmpState a = state, b = state;
  PeriodicDmpWorkspace wa = original.make_workspace(), wb = dmp.make_workspace();
  for (int k = 0; k < 2 * ticks; ++k) {  // let both settle on their own limit cycles
    original.step(a, dt, wa);
    dmp.step(b, dt, wb);
  }
  double inside = 0.0, outside = 0.0;
  for (int k = 0; k < ticks; ++k) {
    const double phi = a.phase_rad;
    const double dx = std::abs(b.y[0] - a.y[0]);
    // Circular distance of the phase to the window's centre 1.3 rad.
    const double distance = std::abs(std::remainder(phi - 1.3, 2.0 * kPi));
    if (distance <= 0.3) inside = std::max(inside, dx);
    if (distance >= 1.3) outside = std::max(outside, dx);
    original.step(a, dt, wa);
    dmp.step(b, dt, wb);
  }
  // Inside, four pushes of 8 N beyond the dead zone moved the path by about 1.8 cm; one rad beyond
  // the window's edge the kernels (width ~0.25 rad) and the DMP's settling (~0.04 rad) leave
  // about 4e-8 m, so 0.1 % of the inside change is a wide margin.
  EXPECT_GT(inside, 0.005);
  EXPECT_LT(inside, 0.05);
  EXPECT_LT(outside, 1e-3 * inside) << inside;
  EXPECT_GT(dmp.weights().col(0).maxCoeff() - original.weights().col(0).maxCoeff(), 0.0);
}

// P1 V: coaching while the z DOF keeps adapting to the table (Direct, 6 N). Both learners write
// the same DMP, each only its own DOFs; the force still converges and x still changes only in
// the pushed window.
TEST(Coaching, ComposesWithForceAdaptationOfThePressingDof) {
  const double omega = kPi, dt = 0.001;
  const int ticks = 2000;
  Eigen::MatrixXd samples(ticks, 3);
  for (int i = 0; i < ticks; ++i) {
    const double phi = omega * i * dt;
    samples.row(i) << 0.1 * std::sin(phi), 0.05 * std::cos(2.0 * phi), 0.0;
  }
  PeriodicDmpFit fit = fit_periodic_dmp(PeriodicDmpParams{}, samples, dt, omega);
  PeriodicDmp& dmp = fit.dmp;
  const PeriodicDmp original = dmp;
  ForceAdaptationParams adaptation_params;
  adaptation_params.dof = 2;
  adaptation_params.pressing_sign = -1.0;
  ForceAdaptation adaptation(dmp, adaptation_params);
  ForceCoachingParams force_params;
  force_params.gain_per_n = 0.04;
  force_params.enabled = Eigen::Matrix<bool, 3, 1>(true, false, false);
  Coaching coaching(dmp);
  BasisActivation activation(dmp.kernels());
  PeriodicDmpState state = fit.initial_state;
  PeriodicDmpWorkspace ws = dmp.make_workspace();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(3);
  Eigen::Vector3d error;
  double last_rms = 0.0;
  for (int p = 0; p < 12; ++p) {
    double sum = 0.0;
    for (int i = 0; i < ticks; ++i) {
      // Table 3 mm above the start height, 1000 N/m: the robot starts 3 N short of 6 N.
      const double contact_n = 1000.0 * std::max(0.003 - state.y[2], 0.0);
      sum += (contact_n - 6.0) * (contact_n - 6.0);
      const bool pushing = p < 4 && state.phase_rad >= 1.0 && state.phase_rad <= 1.6;
      force_coaching_error(force_params, Eigen::Vector3d(pushing ? 10.0 : 0.0, 0.0, contact_n),
                           error);
      dmp.basis().evaluate(state.phase_rad, activation);
      adaptation.step(dmp, state, activation, 6.0, contact_n, dt);
      coaching.step(dmp, activation, error);
      dmp.step(state, dt, ws, activation, zero, zero);
    }
    last_rms = std::sqrt(sum / ticks);
  }
  // Direct keeps converging on the flat table (P1 III-IV) from 3 N short; measured RMS in the
  // 12th period 8.4e-3 N (0.04 N in the 8th, right after the pushes).
  EXPECT_LT(last_rms, 0.05);
  EXPECT_EQ(dmp.weights().col(1), original.weights().col(1));
  const Eigen::VectorXd dx = dmp.weights().col(0) - original.weights().col(0);
  // Kernel centres c_i = 2 pi i / 25: the pushed window [1.0, 1.6] rad holds kernels 4-6; those
  // two or more kernels (0.5 rad) beyond its edges barely move.
  const double inside = dx.segment(4, 3).cwiseAbs().maxCoeff();
  double outside = 0.0;
  for (int i = 0; i < dmp.kernels(); ++i) {
    if (i <= 1 || i >= 9) outside = std::max(outside, std::abs(dx[i]));
  }
  EXPECT_GT(inside, 0.0);
  EXPECT_LT(outside, 1e-3 * inside);
}

TEST(Coaching, StepDoesNotAllocate) {
  const PeriodicDmpParams params;
  PeriodicDmp dmp(params, Eigen::MatrixXd::Zero(params.kernels, 3), Eigen::VectorXd::Zero(3),
                  2.0 * kPi);
  Coaching coaching(dmp);
  BasisActivation activation(params.kernels);
  const Eigen::Vector3d errors(0.1, 0.0, -0.2);
  const long mallocs = test::count_mallocs([&] {
    for (int k = 0; k < 100; ++k) {
      dmp.basis().evaluate(0.05 * k, activation);
      coaching.step(dmp, activation, errors);
    }
  });
  EXPECT_EQ(mallocs, 0);
}

}  // namespace
}  // namespace tandem
