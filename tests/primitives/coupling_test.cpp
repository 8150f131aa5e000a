#include "tandem/primitives/coupling.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "input_error_message.hpp"
#include "malloc_counter.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/primitives/periodic_dmp.hpp"

namespace tandem {
namespace {

using test::message_of;

TEST(VirtualSpring, ObjectAndPeerForcesFollowEquations9And10) {
  VirtualSpringParams spring;
  spring.stiffness_n_per_m = 500.0;
  spring.rest_distance_m = 0.3;
  // eq 9: 500 (0.52 - 0.5) = 10 N towards the object; exact up to rounding of 0.02.
  EXPECT_NEAR(object_spring_force_n(spring, 0.52, 0.5), 10.0, 1e-12);
  EXPECT_NEAR(object_spring_force_n(spring, 0.48, 0.5), -10.0, 1e-12);
  // eq 10: robots 0.25 m apart with rest distance 0.3 m: 500 * 0.05 = 25 N; at rest 0 N.
  EXPECT_NEAR(peer_spring_force_n(spring, 0.75, 0.5), 25.0, 1e-12);
  EXPECT_NEAR(peer_spring_force_n(spring, 0.8, 0.5), 0.0, 1e-12);
}

TEST(VirtualSpring, InvalidParametersAreRejectedWithTheirValue) {
  VirtualSpringParams spring;
  spring.stiffness_n_per_m = -1.0;
  EXPECT_EQ(message_of([&] { spring.validate(); }),
            "spring.stiffness_n_per_m must be > 0 and finite, got -1");
  spring.stiffness_n_per_m = 10.0;
  spring.rest_distance_m = INFINITY;
  EXPECT_EQ(message_of([&] { spring.validate(); }),
            "spring.rest_distance_m must be finite, got inf");
}

TEST(ForceCoupling, VelocityAndAccelerationTermsFollowTheirLaws) {
  const ForceCoupling coupling(Eigen::Vector3d(0.001, 0.0, -0.002), Eigen::Vector3d(2.0, 0.0, 1.0));
  const Eigen::Vector3d desired(5.0, 5.0, 1.0);
  const Eigen::Vector3d actual(3.0, 0.0, 2.0);
  const Eigen::Vector3d feedforward(0.1, 0.2, 0.3);
  Eigen::Vector3d c_fb, c, d;
  coupling.feedback(desired, actual, c_fb);
  coupling.velocity_coupling(desired, actual, feedforward, c);
  coupling.acceleration_coupling(desired, actual, d);
  // k (F_des - F_act): 0.001 * 2, 0 * 5, -0.002 * -1; C adds c_ff; d = k_fb (F_des - F_act).
  EXPECT_NEAR(c_fb[0], 0.002, 1e-15);
  EXPECT_EQ(c_fb[1], 0.0);
  EXPECT_NEAR(c_fb[2], 0.002, 1e-15);
  EXPECT_NEAR(c[0], 0.102, 1e-15);
  EXPECT_NEAR(c[1], 0.2, 1e-15);
  EXPECT_NEAR(c[2], 0.302, 1e-15);
  EXPECT_EQ(d, Eigen::Vector3d(4.0, 0.0, -1.0));
}

TEST(ForceCoupling, InvalidGainsAreRejectedWithTheirIndex) {
  EXPECT_EQ(message_of([] { ForceCoupling(Eigen::Vector2d(1.0, NAN), Eigen::Vector2d(0.0, 0.0)); }),
            "coupling.velocity_gain_m_per_n[1] must be finite, got nan");
  EXPECT_EQ(
      message_of([] { ForceCoupling(Eigen::Vector2d(1.0, 1.0), Eigen::Vector3d::Zero()); }),
      "coupling.acceleration_gains_per_n size must be the number of velocity gains (2), got 3");
  EXPECT_EQ(message_of([] { ForceCoupling(0, 1.0); }), "coupling.dofs must be >= 1, got 0");
}

TEST(ForceCoupling, DoesNotAllocate) {
  const ForceCoupling coupling(7, 0.001, 0.5);
  const Eigen::VectorXd desired = Eigen::VectorXd::Constant(7, 5.0);
  const Eigen::VectorXd actual = Eigen::VectorXd::LinSpaced(7, 0.0, 6.0);
  const Eigen::VectorXd feedforward = Eigen::VectorXd::Ones(7);
  Eigen::VectorXd c(7), d(7);
  const long mallocs = test::count_mallocs([&] {
    coupling.velocity_coupling(desired, actual, feedforward, c);
    coupling.acceleration_coupling(desired, actual, d);
    coupling.feedback(desired, actual, d);
  });
  EXPECT_EQ(mallocs, 0);
}

// Closed loop: a periodic DMP with a still goal presses on an elastic surface (F = k_env
// (y - y_s), pressing towards +y). With velocity coupling only, the rest state satisfies
// z = -C and beta_z (g - y) = z, so C = beta_z (y - g) with C = k (F_des - F): the DMP's
// spring to its goal balances the force loop, y = (beta_z g + k (F_des + k_env y_s)) /
// (beta_z + k k_env). With acceleration coupling only, z = 0 and alpha_z beta_z (g - y) + d = 0.
TEST(ForceCoupling, PressingOnASurfaceSettlesAtTheAnalyticRestPoint) {
  const PeriodicDmpParams params;
  const double omega = 2.0 * std::numbers::pi;
  const PeriodicDmp dmp(params, Eigen::MatrixXd::Zero(params.kernels, 1),
                        Eigen::VectorXd::Constant(1, 0.0), omega);
  const double k_env = 1000.0, y_s = 0.002, f_des = 5.0;
  const auto settle = [&](double k, double k_fb) {
    const ForceCoupling coupling(1, k, k_fb);
    PeriodicDmpState state = dmp.initial_state(Eigen::VectorXd::Zero(1));
    PeriodicDmpWorkspace ws = dmp.make_workspace();
    Eigen::VectorXd c(1), d(1), force(1);
    const Eigen::VectorXd desired = Eigen::VectorXd::Constant(1, f_des);
    for (int i = 0; i < 20000; ++i) {
      force[0] = k_env * std::max(state.y[0] - y_s, 0.0);
      coupling.velocity_coupling(desired, force, Eigen::VectorXd::Zero(1), c);
      coupling.acceleration_coupling(desired, force, d);
      dmp.step(state, 0.001, ws, c, d);
    }
    return state.y[0];
  };
  const double k = 0.01;
  const double y_velocity = (k * (f_des + k_env * y_s)) / (params.beta_z + k * k_env);
  // 20 s is hundreds of closed-loop time constants: the residual is round-off, far below 1e-9 m.
  EXPECT_NEAR(settle(k, 0.0), y_velocity, 1e-9);
  const double k_fb = 1.0;
  const double ab = params.alpha_z * params.beta_z;
  const double y_accel = k_fb * (f_des + k_env * y_s) / (ab + k_fb * k_env);
  EXPECT_NEAR(settle(0.0, k_fb), y_accel, 1e-9);
  EXPECT_GT(y_velocity, y_s);  // in contact: the analytic rest point presses on the surface.
}

// Two robots coupled only through the virtual spring of eq 10 (rest distance 0), each with its own
// DMP holding a different height (0 and 0.1 m, R Fig 2.2: uncoupled arms end at different
// heights). Each sees the other's position through a peer channel with `latency` ticks of delay
// and couples C_i = k F_i with F_i the spring force on robot i. At rest beta (y_i - g_i) = C_i,
// so the height difference is beta (g_1 - g_2) / (beta + 2 k k_env) whatever the latency.
double coupled_height_difference(int latency) {
  const PeriodicDmpParams params;
  const double omega = 2.0 * std::numbers::pi;
  const PeriodicDmp left(params, Eigen::MatrixXd::Zero(params.kernels, 1),
                         Eigen::VectorXd::Constant(1, 0.0), omega);
  const PeriodicDmp right(params, Eigen::MatrixXd::Zero(params.kernels, 1),
                          Eigen::VectorXd::Constant(1, 0.1), omega);
  PeriodicDmpState a = left.initial_state(Eigen::VectorXd::Constant(1, 0.0));
  PeriodicDmpState b = right.initial_state(Eigen::VectorXd::Constant(1, 0.1));
  PeriodicDmpWorkspace wa = left.make_workspace(), wb = right.make_workspace();
  VirtualSpringParams spring;
  spring.stiffness_n_per_m = 600.0;
  const double k = 0.1;  // m/N
  std::vector<double> a_history(latency + 1, a.y[0]), b_history(latency + 1, b.y[0]);
  Eigen::VectorXd ca(1), cb(1);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
  for (int i = 0; i < 5000; ++i) {
    // Peer messages sent `latency` ticks ago.
    const double a_seen = a_history[i % (latency + 1)];
    const double b_seen = b_history[i % (latency + 1)];
    ca[0] = k * peer_spring_force_n(spring, a.y[0], b_seen);
    cb[0] = k * peer_spring_force_n(spring, b.y[0], a_seen);
    left.step(a, 0.001, wa, ca, zero);
    right.step(b, 0.001, wb, cb, zero);
    a_history[i % (latency + 1)] = a.y[0];
    b_history[i % (latency + 1)] = b.y[0];
  }
  return a.y[0] - b.y[0];
}

TEST(VirtualSpring, TwoRobotsCoupledByASpringAgreeEvenWithPeerLatency) {
  const double beta = PeriodicDmpParams{}.beta_z;
  const double expected = beta * (0.0 - 0.1) / (beta + 2.0 * 0.1 * 600.0);
  // 5 s is far beyond the coupled settling time (~0.1 s); residual is round-off.
  EXPECT_NEAR(coupled_height_difference(0), expected, 1e-9);
  EXPECT_NEAR(coupled_height_difference(3), expected, 1e-9);
  EXPECT_LT(std::abs(expected), 0.1 / 10.0);  // ten times less tilt than uncoupled
}

}  // namespace
}  // namespace tandem
