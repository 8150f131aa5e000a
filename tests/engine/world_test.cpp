#include "tandem/engine/world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <ostream>
#include <vector>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/triangle_mesh.hpp"

namespace tandem {

// Readable failures for Status comparisons.
void PrintTo(const Status& status, std::ostream* out) { *out << status.to_string(); }

namespace {

constexpr double kG = 9.81;

std::filesystem::path data(const std::string& name) {
  return std::filesystem::path(TANDEM_SOURCE_DIR) / "tests/engine/data" / name;
}

Eigen::Isometry3d translation(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

Eigen::Isometry3d rot_y(double angle) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return X;
}

// Complete elliptic integral of the first kind K(k) by the arithmetic-geometric mean.
double elliptic_k(double k) {
  double a = 1.0;
  double b = std::sqrt(1.0 - k * k);
  for (int i = 0; i < 30; ++i) {
    const double next_a = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = next_a;
  }
  return std::numbers::pi / (2.0 * a);
}

TEST(World, FreeFallingBoxFollowsClosedForm) {
  World world;
  const BodyHandle box =
      world.add_box("box", Eigen::Vector3d(0.1, 0.2, 0.3), 1.5, translation(0, 0, 10));
  const int n = 1000;
  for (int i = 0; i < n; ++i) ASSERT_TRUE(world.step());
  const double dt = world.params().step_s;
  const double t = n * dt;
  const double z = world.body_pose(box).translation().z();
  // Bullet integrates semi-implicitly (v += g dt, then x += v dt): z_n = z0 - g dt^2 n (n+1) / 2
  // exactly, up to rounding of 1000 additions (~1e-12 m).
  EXPECT_NEAR(z, 10.0 - kG * dt * dt * n * (n + 1) / 2.0, 1e-9);
  // That differs from the closed form z0 - g t^2 / 2 by g t dt / 2 = 4.9 mm at t = 1 s.
  EXPECT_NEAR(z, 10.0 - kG * t * t / 2.0, kG * t * dt / 2.0 + 1e-9);
  EXPECT_NEAR(world.body_linear_velocity(box).z(), -kG * t, 1e-9);
  EXPECT_NEAR(world.body_pose(box).translation().x(), 0.0, 1e-12);
}

// A force applied each step acts for that step only: 2 m g up on a box in free fall gives it
// +g for 500 steps, then it falls at -g again (semi-implicit Euler, velocities exact to rounding).
TEST(World, AppliedBodyForceActsForOneStep) {
  World world;
  const BodyHandle box =
      world.add_box("box", Eigen::Vector3d(0.1, 0.1, 0.1), 2.0, translation(0, 0, 10));
  const Eigen::Vector3d lift(0.0, 0.0, 2.0 * 2.0 * kG);
  for (int i = 0; i < 500; ++i) {
    world.apply_body_force(box, lift, world.body_pose(box).translation());
    ASSERT_TRUE(world.step());
  }
  const double dt = world.params().step_s;
  EXPECT_NEAR(world.body_linear_velocity(box).z(), kG * 500 * dt, 1e-9);
  for (int i = 0; i < 500; ++i) ASSERT_TRUE(world.step());
  EXPECT_NEAR(world.body_linear_velocity(box).z(), 0.0, 1e-9);
  // Off the centre of mass, the force turns the box too.
  world.apply_body_force(box, Eigen::Vector3d(1.0, 0.0, 0.0),
                         world.body_pose(box).translation() + Eigen::Vector3d(0.0, 0.0, 0.05));
  ASSERT_TRUE(world.step());
  EXPECT_GT(std::abs(world.body_angular_velocity(box).y()), 0.0);
}

// Two welded boxes move as one: a force on one drags the other along, their relative pose kept
// to the constraint solver's drift (0.1 mm over a second), and the pair falls as one mass.
TEST(World, WeldedBodiesMoveAsOne) {
  World world;
  const BodyHandle a =
      world.add_box("a", Eigen::Vector3d(0.1, 0.1, 0.1), 1.0, translation(0, 0, 5));
  const BodyHandle b =
      world.add_box("b", Eigen::Vector3d(0.1, 0.1, 0.1), 3.0, translation(0.1, 0, 5));
  world.weld_bodies(a, b);
  for (int i = 0; i < 1000; ++i) {
    world.apply_body_force(a, Eigen::Vector3d(4.0, 0.0, 0.0), world.body_pose(a).translation());
    ASSERT_TRUE(world.step());
  }
  const Eigen::Vector3d d = world.body_pose(b).translation() - world.body_pose(a).translation();
  EXPECT_NEAR(d.x(), 0.1, 1e-4);
  EXPECT_NEAR(d.z(), 0.0, 1e-4);
  // 4 N on 4 kg for 1 s: 1 m/s along x for both.
  EXPECT_NEAR(world.body_linear_velocity(b).x(), 1.0, 1e-3);
  EXPECT_NEAR(world.body_linear_velocity(a).x(), 1.0, 1e-3);
  EXPECT_THROW(world.weld_bodies(a, a), InputError);
}

TEST(World, PendulumPeriodMatchesClosedForm) {
  const UrdfModel model = load_urdf(data("pendulum.urdf"));
  World world;
  const MultiBodyHandle h = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
  MultiBody& pendulum = world.multibody(h);
  const double amplitude = 0.2;
  pendulum.set_joint_positions(Eigen::VectorXd::Constant(1, amplitude));
  // Compound pendulum: I about the pivot = I_com + m l^2; exact period for amplitude a is
  // T = 4 sqrt(I / (m g l)) K(sin(a / 2)).
  const double mass = 1.0;
  const double arm = 0.5;
  const double inertia = 0.004 + mass * arm * arm;
  const double period =
      4.0 * std::sqrt(inertia / (mass * kG * arm)) * elliptic_k(std::sin(amplitude / 2.0));
  std::vector<double> crossings;  // downward zero crossings, linearly interpolated
  double q_prev = amplitude;
  for (int i = 1; i <= 10000; ++i) {
    ASSERT_TRUE(world.step());
    const double q = pendulum.joint_positions()[0];
    if (q_prev > 0.0 && q <= 0.0) {
      const double frac = q_prev / (q_prev - q);
      crossings.push_back((i - 1 + frac) * world.params().step_s);
    }
    q_prev = q;
  }
  ASSERT_GE(crossings.size(), 6u);
  const double measured =
      (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  // Integrator phase error is O((omega dt)^2) ~ 2e-5 and crossing interpolation ~1e-5; 1e-3
  // still tells a pendulum that ignores I_com (0.8 % shorter) from the right one.
  EXPECT_NEAR(measured / period, 1.0, 1e-3) << "measured " << measured << " s, expected " << period;
  // No damping in the file: the amplitude is kept to within the integrator's energy drift.
  EXPECT_LT(std::abs(pendulum.joint_positions()[0]), amplitude + 1e-3);
}

TEST(World, LinkPosesFollowUrdfKinematics) {
  const UrdfModel model = load_urdf(data("arm2.urdf"));
  World world;
  const Eigen::Isometry3d X_WBase = translation(0.1, -0.2, 0.3);
  const MultiBodyHandle h = world.add_multibody(model, X_WBase, true);
  MultiBody& arm = world.multibody(h);
  ASSERT_EQ(arm.num_dofs(), 2);
  EXPECT_EQ(arm.dof_index("elbow"), 1);
  EXPECT_EQ(arm.link_index("hand"), 4);
  Eigen::Vector2d q(0.4, -0.7);
  arm.set_joint_positions(q);
  const Eigen::Isometry3d expected = X_WBase * translation(0, 0, 0.5) * rot_y(q[0]) *
                                     translation(0.4, 0, 0) * rot_y(q[1]) * translation(0.3, 0, 0);
  const Eigen::Isometry3d X_WHand = arm.link_pose(arm.link_index("hand"));
  // Exact up to rounding: a few products of unit rotations.
  EXPECT_TRUE(X_WHand.matrix().isApprox(expected.matrix(), 1e-12)) << X_WHand.matrix();
  EXPECT_TRUE(arm.base_pose().matrix().isApprox(X_WBase.matrix(), 1e-12));
  EXPECT_TRUE(arm.joint_positions().isApprox(q, 1e-15));
}

TEST(World, LinkVelocityMatchesFiniteDifference) {
  const UrdfModel model = load_urdf(data("arm2.urdf"));
  World world(WorldParams{.gravity_W = Eigen::Vector3d::Zero()});
  const MultiBodyHandle h = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
  MultiBody& arm = world.multibody(h);
  arm.set_joint_positions(Eigen::Vector2d(0.3, 0.5));
  const Eigen::Vector2d qd(0.2, -0.4);
  arm.set_joint_velocities(qd);
  Eigen::Vector3d v;
  Eigen::Vector3d w;
  arm.link_velocity(4, v, w);
  const double h_s = 1e-7;
  const Eigen::Vector3d p0 = arm.link_pose(4).translation();
  arm.set_joint_positions(Eigen::Vector2d(0.3, 0.5) + h_s * qd);
  const Eigen::Vector3d p1 = arm.link_pose(4).translation();
  // Forward difference: error O(h) plus rounding O(eps / h); sqrt(h) bounds both.
  EXPECT_TRUE(v.isApprox((p1 - p0) / h_s, std::sqrt(h_s))) << v.transpose();
  EXPECT_NEAR(w.y(), qd.sum(), 1e-12);
}

TEST(World, SameRunTwiceGivesIdenticalStates) {
  auto run = [] {
    const UrdfModel model = load_urdf(data("arm2.urdf"));
    World world;
    world.add_ground();
    const MultiBodyHandle h = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
    std::vector<BodyHandle> boxes;
    for (int i = 0; i < 4; ++i) {
      boxes.push_back(world.add_box("box" + std::to_string(i), Eigen::Vector3d(0.1, 0.1, 0.1), 0.5,
                                    translation(0.3 + 0.05 * i, 0.01 * i, 0.1 + 0.12 * i)));
    }
    MultiBody& arm = world.multibody(h);
    for (int i = 0; i < 1500; ++i) {
      arm.add_joint_torques(Eigen::Vector2d(20.0 * std::sin(0.01 * i), 5.0));
      world.step();
    }
    std::vector<double> state;
    for (double x : arm.joint_positions()) state.push_back(x);
    for (double x : arm.joint_velocities()) state.push_back(x);
    for (BodyHandle b : boxes) {
      const Eigen::Isometry3d X = world.body_pose(b);
      for (int k = 0; k < 16; ++k) state.push_back(X.matrix().data()[k]);
      for (int k = 0; k < 3; ++k) state.push_back(world.body_linear_velocity(b)[k]);
    }
    state.push_back(world.diverged() ? 1.0 : 0.0);
    return state;
  };
  const std::vector<double> a = run();
  const std::vector<double> b = run();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << "state entry " << i;
}

TEST(World, NanTorqueStopsTheRunNamingTheJoint) {
  const UrdfModel model = load_urdf(data("arm2.urdf"));
  World world;
  const MultiBodyHandle h = world.add_multibody(model, Eigen::Isometry3d::Identity(), true, "left");
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(world.step());
  // A NaN shoulder torque poisons both joints within the step; the first in dof order is named.
  world.multibody(h).add_joint_torques(Eigen::Vector2d(std::nan(""), 0.0));
  EXPECT_FALSE(world.step());
  EXPECT_EQ(world.status(), Status::diverged("left.shoulder"));
  EXPECT_EQ(world.status().to_string(), "diverged:left.shoulder");
  EXPECT_EQ(world.steps(), 11);
  EXPECT_FALSE(world.step());
  EXPECT_EQ(world.steps(), 11);
}

TEST(World, RunawayBodyIsReported) {
  World world(WorldParams{.max_speed_m_per_s = 50.0});
  const BodyHandle ball = world.add_sphere("ball", 0.05, 1.0, translation(0, 0, 1));
  world.set_body_velocity(ball, Eigen::Vector3d(49.0, 0, 0), Eigen::Vector3d::Zero());
  EXPECT_TRUE(world.step());
  EXPECT_EQ(world.status(), Status::ok());
  EXPECT_FALSE(world.diverged());
  world.set_body_velocity(ball, Eigen::Vector3d(51.0, 0, 0), Eigen::Vector3d::Zero());
  EXPECT_FALSE(world.step());
  EXPECT_EQ(world.status(), Status::diverged("ball"));
  EXPECT_TRUE(world.diverged());
}

// Holds arm2 at q0 with a stiff joint-space PD law for `steps` steps.
void hold(World& world, MultiBodyHandle h, const Eigen::Vector2d& q0, int steps) {
  MultiBody& arm = world.multibody(h);
  for (int i = 0; i < steps; ++i) {
    const Eigen::VectorXd tau =
        1000.0 * (q0 - arm.joint_positions()) - 20.0 * arm.joint_velocities();
    arm.add_joint_torques(tau);
    ASSERT_TRUE(world.step()) << world.status().to_string();
  }
}

// While welded, a link and its body do not collide (the weld fixes their pose; their contact
// rows would only cost); released, they touch again. The box is welded 1 mm into the hand's
// pad (the pose of WristSensorReadsWeightOfGraspedBox moved up 11 mm), so that they touch
// whenever their contacts count.
TEST(World, WeldedLinkAndBodyDoNotCollideUntilReleased) {
  const UrdfModel model = load_urdf(data("arm2.urdf"));
  World world;
  const MultiBodyHandle h = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
  MultiBody& arm = world.multibody(h);
  const Eigen::Vector2d q0(0.5, -0.9);
  arm.set_joint_positions(q0);
  const int hand = arm.link_index("hand");
  const Eigen::Isometry3d X_WBox = arm.link_pose(hand) * translation(0.04, 0.0, -0.059);
  const BodyHandle box = world.add_box("box", Eigen::Vector3d(0.1, 0.1, 0.1), 0.2, X_WBox);
  const GraspHandle grasp = world.prepare_grasp(h, hand, box);
  hold(world, h, q0, 1);
  ASSERT_GT(world.contact_between(BodyRef(h, hand), box).num_points, 0);
  world.engage(grasp);
  for (int i = 0; i < 200; ++i) {
    hold(world, h, q0, 1);
    ASSERT_EQ(world.contact_between(BodyRef(h, hand), box).num_points, 0) << "step " << i;
  }
  world.release(grasp);
  hold(world, h, q0, 1);
  EXPECT_GT(world.contact_between(BodyRef(h, hand), box).num_points, 0);
}

TEST(World, WristSensorReadsWeightOfGraspedBox) {
  const UrdfModel model = load_urdf(data("arm2.urdf"));
  World world;
  const MultiBodyHandle h = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
  MultiBody& arm = world.multibody(h);
  const Eigen::Vector2d q0(0.5, -0.9);
  arm.set_joint_positions(q0);
  const int hand = arm.link_index("hand");
  const int flange = arm.link_index("flange");
  const Eigen::Isometry3d X_WHand = arm.link_pose(hand);
  // Box 1 cm below the hand pad, so that the two never touch: only the weld carries it.
  const Eigen::Isometry3d X_WBox = X_WHand * translation(0.04, 0.0, -0.07);
  const double mass = 2.0;
  const BodyHandle box = world.add_box("box", Eigen::Vector3d(0.1, 0.1, 0.1), mass, X_WBox);
  const GraspHandle grasp = world.make_grasp(h, hand, box);
  // The sensor sits on the flange, between forearm and hand; S is tilted to test the frame.
  const Eigen::Isometry3d X_LS = rot_y(0.3) * translation(0.0, 0.0, 0.01);
  const SensorHandle sensor = world.add_ft_sensor(h, flange, X_LS);
  hold(world, h, q0, 3000);
  const Wrench& w_S = world.sensor_wrench(sensor);
  const Eigen::Isometry3d X_WS = arm.link_pose(flange) * X_LS;
  const Eigen::Vector3d f_W = X_WS.linear() * w_S.head<3>();
  // The tool is the massless flange, the 0.5 kg hand and the box welded to it.
  const double hand_kg = 0.5;
  const Eigen::Vector3d weight_W(0.0, 0.0, -(mass + hand_kg) * kG);
  // Static after 3 s of damped holding: the weld carries exactly the box's weight; 1 % is the
  // acceptance bound of the requirement (the residual motion is far smaller).
  EXPECT_NEAR((f_W - weight_W).norm() / weight_W.norm(), 0.0, 0.01) << f_W.transpose();
  EXPECT_NEAR(w_S.head<3>().norm(), (mass + hand_kg) * kG, 0.01 * mass * kG);
  // Torque about S's origin: r x F for the box's and the hand's weights, r from S to each CoM.
  const Eigen::Vector3d r_W = world.body_pose(box).translation() - X_WS.translation();
  const Eigen::Vector3d r_hand_W = arm.com_pose(hand).translation() - X_WS.translation();
  const Eigen::Vector3d expected_tau_W = r_W.cross(Eigen::Vector3d(0, 0, -mass * kG)) +
                                         r_hand_W.cross(Eigen::Vector3d(0, 0, -hand_kg * kG));
  const Eigen::Vector3d tau_W = X_WS.linear() * w_S.tail<3>();
  EXPECT_LT((tau_W - expected_tau_W).norm(), 0.01 * r_W.norm() * mass * kG)
      << tau_W.transpose() << " vs " << expected_tau_W.transpose();

  world.release(grasp);
  EXPECT_FALSE(world.is_held(grasp));
  const double z0 = world.body_pose(box).translation().z();
  hold(world, h, q0, 100);
  // Free fall for 0.1 s: 4.9 cm, minus the semi-implicit Euler offset (g t dt / 2 = 0.5 mm).
  EXPECT_NEAR(z0 - world.body_pose(box).translation().z(), 0.5 * kG * 0.01, 1e-3);
  // Once the arm has settled without the box, the sensor reads the hand alone: its weight.
  hold(world, h, q0, 2000);
  const Eigen::Isometry3d X_WS_after = arm.link_pose(flange) * X_LS;
  const Vector6d hand_only =
      gravity_wrench_S(hand_kg, X_WS_after.inverse() * arm.com_pose(hand).translation(),
                       X_WS_after.linear(), world.params().gravity_W);
  // Settled as above: 1 % of the hand's weight bounds the residual motion.
  EXPECT_LT((world.sensor_wrench(sensor) - hand_only).norm(), 0.01 * hand_kg * kG)
      << world.sensor_wrench(sensor).transpose();
}

TEST(World, WristSensorReadsContactWeight) {
  const UrdfModel model = load_urdf(data("arm2.urdf"));
  World world;
  const MultiBodyHandle h = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
  MultiBody& arm = world.multibody(h);
  // q0 keeps the hand level: shoulder + elbow = 0.
  const Eigen::Vector2d q0(0.4, -0.4);
  arm.set_joint_positions(q0);
  const int hand = arm.link_index("hand");
  const Eigen::Isometry3d X_WHand = arm.link_pose(hand);
  // A 1 kg plate resting on the hand pad (pad top at z = +0.01 in the hand frame).
  const double mass = 1.0;
  const BodyHandle plate = world.add_box("plate", Eigen::Vector3d(0.06, 0.06, 0.02), mass,
                                         X_WHand * translation(0.04, 0.0, 0.0201));
  const SensorHandle sensor = world.add_ft_sensor(h, hand, Eigen::Isometry3d::Identity());
  hold(world, h, q0, 2000);
  const Eigen::Vector3d f_W = arm.link_pose(hand).linear() * world.sensor_wrench(sensor).head<3>();
  // Resting contact: sum of contact impulses / dt equals the plate's weight, and the hand (the
  // tool, 0.5 kg) adds its own; 1 % as above.
  EXPECT_NEAR(f_W.z(), -(mass + 0.5) * kG, 0.01 * mass * kG) << f_W.transpose();
  EXPECT_NEAR(f_W.head<2>().norm(), 0.0, 0.01 * mass * kG);
  EXPECT_GT(world.body_pose(plate).translation().z(), X_WHand.translation().z());
}

TEST(World, ConvexCupRestsOnStaticMeshTable) {
  const std::filesystem::path meshes = std::filesystem::path(TANDEM_SOURCE_DIR) / "meshes";
  World world;
  world.add_ground();
  world.add_mesh_body("table", load_mesh(meshes / "table.obj"), 0.0, Eigen::Isometry3d::Identity());
  const BodyHandle cup =
      world.add_mesh_body("cup", load_mesh(meshes / "cup.obj"), 0.3, translation(0.1, 0.05, 0.9));
  for (int i = 0; i < 1500; ++i) ASSERT_TRUE(world.step()) << world.status().to_string();
  // The cup's origin is its bottom, the table top is at 0.76 m. Both shapes carry a 1 mm
  // collision margin and contacts settle with sub-millimetre penetration: 3 mm bound.
  const Eigen::Vector3d p = world.body_pose(cup).translation();
  EXPECT_NEAR(p.z(), 0.76, 3e-3) << p.transpose();
  EXPECT_NEAR(p.x(), 0.1, 1e-3);
  EXPECT_LT(world.body_linear_velocity(cup).norm(), 1e-3);
}

// prepare_soft_contacts() builds the same distance-field cells Bullet would build on demand: a
// cloth falling onto a table and sliding off its edge moves bit for bit the same.
TEST(World, PreparingSoftContactsChangesNothingInTheMotion) {
  auto run = [](bool prepared) {
    World world;
    world.add_ground();
    Eigen::Isometry3d X_WTable = translation(0.3, 0.0, 0.25);
    X_WTable.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    world.add_box("table", Eigen::Vector3d(0.6, 0.6, 0.5), 0.0, X_WTable);
    SoftPatchParams patch;
    patch.corner00_W = Eigen::Vector3d(0.0, -0.2, 0.7);
    patch.corner10_W = Eigen::Vector3d(0.8, -0.2, 0.7);
    patch.corner01_W = Eigen::Vector3d(0.0, 0.2, 0.7);
    patch.nodes_x = 9;
    patch.nodes_y = 5;
    const SoftBodyHandle cloth = world.add_soft_patch("cloth", patch);
    if (prepared) world.prepare_soft_contacts(cloth);
    for (int i = 0; i < 1500; ++i) EXPECT_TRUE(world.step()) << world.status().to_string();
    std::vector<Eigen::Vector3d> nodes;
    for (int n = 0; n < world.soft_node_count(cloth); ++n) {
      nodes.push_back(world.soft_node_position(cloth, n));
    }
    return nodes;
  };
  const std::vector<Eigen::Vector3d> lazy = run(false);
  const std::vector<Eigen::Vector3d> prepared = run(true);
  ASSERT_EQ(lazy.size(), prepared.size());
  for (std::size_t n = 0; n < lazy.size(); ++n) {
    EXPECT_EQ(lazy[n], prepared[n]) << "node " << n;
  }
  // The cloth landed on the table (top at 0.5 m) and its far end hangs over the edge.
  EXPECT_NEAR(lazy[0].z(), 0.5, 0.02);
  EXPECT_LT(lazy[8].z(), 0.45);
}

TEST(World, SoftPatchFallsFreelyWithItsAnchorAndRestsOnTheGround) {
  World world;
  world.add_ground();
  SoftPatchParams patch;
  patch.corner00_W = Eigen::Vector3d(0.0, 0.0, 1.0);
  patch.corner10_W = Eigen::Vector3d(1.0, 0.0, 1.0);
  patch.corner01_W = Eigen::Vector3d(0.0, 0.4, 1.0);
  patch.nodes_x = 11;
  patch.nodes_y = 5;
  const SoftBodyHandle carpet = world.add_soft_patch("carpet", patch);
  ASSERT_EQ(world.soft_node_count(carpet), 55);
  const BodyHandle handle =
      world.add_box("handle", Eigen::Vector3d(0.04, 0.4, 0.04), 0.2, translation(0.0, 0.2, 1.03));
  world.anchor_soft_node(carpet, Eigen::Vector3d(0.0, 0.2, 1.0), handle);
  const int steps = 300;
  for (int i = 0; i < steps; ++i) ASSERT_TRUE(world.step()) << world.status().to_string();
  const double t = steps * world.params().step_s;
  double mean_z = 0.0;
  for (int n = 0; n < world.soft_node_count(carpet); ++n) {
    mean_z += world.soft_node_position(carpet, n).z();
  }
  mean_z /= world.soft_node_count(carpet);
  // Everything falls together: 1 - g t^2 / 2, with semi-implicit Euler's g t dt / 2 (1.5 mm)
  // and the patch's internal sagging below a few mm.
  EXPECT_NEAR(mean_z, 1.0 - 0.5 * kG * t * t, 5e-3);
  EXPECT_NEAR(world.body_pose(handle).translation().z(), 1.03 - 0.5 * kG * t * t, 5e-3);
  for (int i = 0; i < 2000; ++i) ASSERT_TRUE(world.step()) << world.status().to_string();
  for (int n = 0; n < world.soft_node_count(carpet); ++n) {
    const double z = world.soft_node_position(carpet, n).z();
    // On the ground (collision margin 5 mm) or draped over the 4 cm handle.
    EXPECT_GT(z, -0.01) << "node " << n;
    EXPECT_LT(z, 0.06) << "node " << n;
  }
}

TEST(World, FloatingMultibodyWithMeshColliderRestsOnGround) {
  const UrdfModel model = load_urdf(data("mesh_crate.urdf"));
  ASSERT_EQ(model.links[0].colliders.size(), 1u);
  EXPECT_EQ(model.links[0].colliders[0].geometry.type, GeometryType::kMesh);
  World world;
  world.add_ground();
  const MultiBodyHandle h = world.add_multibody(model, translation(0.0, 0.0, 0.3), false);
  for (int i = 0; i < 1500; ++i) ASSERT_TRUE(world.step()) << world.status().to_string();
  // The box mesh is centred on its origin and 0.15 m tall: it rests at z = 0.075 m, within the
  // 1 mm hull margin and the contact's settling penetration (3 mm bound, as for the cup).
  const Eigen::Isometry3d X_WC = world.multibody(h).base_pose();
  EXPECT_NEAR(X_WC.translation().z(), 0.075, 3e-3) << X_WC.translation().transpose();
  EXPECT_NEAR(X_WC.linear().col(2).z(), 1.0, 1e-6);  // still upright
}

TEST(World, ContactStiffnessActsPerContactPoint) {
  World world;
  world.add_ground();
  ContactMaterial soft;
  soft.contact_stiffness_n_per_m = 2000.0;
  soft.contact_damping_n_s_per_m = 100.0;
  const double mass = 1.0;
  const BodyHandle box =
      world.add_box("box", Eigen::Vector3d(0.2, 0.2, 0.1), mass, translation(0.0, 0.0, 0.05), soft);
  for (int i = 0; i < 3000; ++i) ASSERT_TRUE(world.step()) << world.status().to_string();
  // Four corner contacts, each k = 2000 N/m against the rigid floor (series combination with an
  // unset, effectively infinite stiffness): sinking m g / (4 k) = 1.23 mm. 10 % allows for the
  // contact points sitting slightly inside the corners.
  const double sink = 0.05 - world.body_pose(box).translation().z();
  EXPECT_NEAR(sink, mass * kG / (4.0 * soft.contact_stiffness_n_per_m), 0.1 * mass * kG / 8000.0)
      << sink;
}

TEST(World, CarpetHangingFromAGraspedHandleLoadsTheWristSensor) {
  const UrdfModel model = load_urdf(data("arm2.urdf"));
  World world;
  const MultiBodyHandle h = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
  MultiBody& arm = world.multibody(h);
  const Eigen::Vector2d q0(0.4, -0.4);  // hand level, 0.7 m out
  arm.set_joint_positions(q0);
  const int hand = arm.link_index("hand");
  const Eigen::Vector3d p_hand = arm.link_pose(hand).translation();
  // A 0.1 kg bar 2 cm below the hand pad, welded to the hand; a 0.2 kg cloth hangs from it.
  const Eigen::Vector3d p_bar = p_hand + Eigen::Vector3d(0.04, 0.0, -0.04);
  const double bar_kg = 0.1;
  const BodyHandle bar = world.add_box("bar", Eigen::Vector3d(0.02, 0.3, 0.02), bar_kg,
                                       translation(p_bar.x(), p_bar.y(), p_bar.z()));
  world.make_grasp(h, hand, bar);
  SoftPatchParams cloth;
  cloth.corner00_W = p_bar + Eigen::Vector3d(0.0, -0.15, -0.011);
  cloth.corner01_W = p_bar + Eigen::Vector3d(0.0, 0.15, -0.011);
  cloth.corner10_W = cloth.corner00_W + Eigen::Vector3d(0.0, 0.0, -0.3);
  cloth.nodes_x = 6;
  cloth.nodes_y = 4;
  cloth.mass_kg = 0.2;
  cloth.damping = 0.05;
  const SoftBodyHandle patch = world.add_soft_patch("cloth", cloth);
  for (int k = 0; k < cloth.nodes_y; ++k) {
    const double s = static_cast<double>(k) / (cloth.nodes_y - 1);
    world.anchor_soft_node(patch, cloth.corner00_W + s * (cloth.corner01_W - cloth.corner00_W),
                           bar);
  }
  const SensorHandle sensor = world.add_ft_sensor(h, hand, Eigen::Isometry3d::Identity());
  hold(world, h, q0, 3000);
  const Eigen::Vector3d f_W = arm.link_pose(hand).linear() * world.sensor_wrench(sensor).head<3>();
  // The weld carries bar and cloth: (0.1 + 0.2) kg g = 2.94 N, the hand adds its 0.5 kg; the
  // anchored cloth still sways a little after 3 s (damped), so 3 % instead of 1 % of the load.
  const double load_n = (bar_kg + cloth.mass_kg + 0.5) * kG;
  EXPECT_NEAR(f_W.z(), -load_n, 0.03 * load_n) << f_W.transpose();
  EXPECT_LT(world.soft_node_position(patch, 0).z(), p_bar.z());
}

TEST(World, JointLimitsHoldAndDampingDissipates) {
  const UrdfModel model = load_urdf(data("arm2.urdf"));
  World world(WorldParams{.gravity_W = Eigen::Vector3d::Zero()});
  const MultiBodyHandle h = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
  MultiBody& arm = world.multibody(h);
  // 30 N m on the elbow for 2 s: without the limit it would spin far past 2.5 rad.
  for (int i = 0; i < 2000; ++i) {
    arm.add_joint_torques(Eigen::Vector2d(0.0, 30.0));
    ASSERT_TRUE(world.step());
  }
  // Bullet's limit is a unilateral constraint with error reduction: a few mrad of overshoot.
  EXPECT_LT(arm.joint_positions()[1], 2.5 + 0.02);
  EXPECT_GT(arm.joint_positions()[1], 2.4);
  // Released, the URDF damping (0.5 N m s/rad per joint) is the only loss and there is no
  // gravity: the joint speeds shrink (sampled every 0.1 s) to below half of the start.
  arm.set_joint_positions(Eigen::Vector2d(0.0, 0.0));
  arm.set_joint_velocities(Eigen::Vector2d(1.0, -1.0));
  double previous = arm.joint_velocities().squaredNorm();
  for (int i = 0; i < 500; ++i) {
    ASSERT_TRUE(world.step());
    if (i % 100 == 99) {
      const double now = arm.joint_velocities().squaredNorm();
      EXPECT_LT(now, previous);
      previous = now;
    }
  }
  EXPECT_LT(previous, 0.5 * 2.0);
}

// The compound pendulum of pendulum.urdf (1 kg at 0.5 m, I_pivot = 0.254 kg m^2) with the given
// <dynamics> and <limit> elements on its continuous joint.
UrdfModel pendulum_with(const std::string& joint_extras) {
  return parse_urdf(
      "<robot name=\"p\">\n<link name=\"world\"/>\n<link name=\"bob\">\n"
      "<inertial><origin xyz=\"0 0 -0.5\"/><mass value=\"1\"/>"
      "<inertia ixx=\"0.004\" ixy=\"0\" ixz=\"0\" iyy=\"0.004\" iyz=\"0\" izz=\"0.004\"/>"
      "</inertial>\n<collision><origin xyz=\"0 0 -0.5\"/><geometry><sphere radius=\"0.05\"/>"
      "</geometry></collision>\n</link>\n<joint name=\"pivot\" type=\"continuous\">"
      "<parent link=\"world\"/><child link=\"bob\"/><origin xyz=\"0 0 2\"/>"
      "<axis xyz=\"0 1 0\"/>" +
          joint_extras + "</joint>\n</robot>\n",
      "pendulum.urdf");
}

// Joint velocity after `steps` steps from rest with the arm horizontal (gravity torque m g l =
// 4.905 N m about the pivot).
double horizontal_release(const UrdfModel& model, int steps, double* q_end = nullptr) {
  World world;
  const MultiBodyHandle h = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
  MultiBody& pendulum = world.multibody(h);
  pendulum.set_joint_positions(Eigen::VectorXd::Constant(1, std::numbers::pi / 2.0));
  for (int i = 0; i < steps; ++i) EXPECT_TRUE(world.step());
  if (q_end != nullptr) *q_end = pendulum.joint_positions()[0];
  return pendulum.joint_velocities()[0];
}

TEST(World, CoulombJointFrictionSticksBelowAndSlidesAgainstItAbove) {
  constexpr double kInertia = 0.004 + 1.0 * 0.5 * 0.5;
  constexpr double kGravityTorque = 1.0 * kG * 0.5;
  // 6 N m of friction holds the 4.905 N m of gravity: the arm does not move at all.
  double q = 0.0;
  EXPECT_EQ(horizontal_release(pendulum_with("<dynamics friction=\"6\"/>"), 500, &q), 0.0);
  EXPECT_NEAR(q, std::numbers::pi / 2.0, 1e-12);
  // 3 N m slows the fall by 3 N m: over 10 steps the velocity difference to the frictionless
  // pendulum is 3 / I * t = 0.118 rad/s. The two arms leave the horizontal by up to 1e-3 rad,
  // where gravity's torque is down by dq^2 / 2 < 1e-6 relative: 1e-7 rad/s covers that.
  const int steps = 10;
  const double t = steps * 1e-3;
  const double free = horizontal_release(pendulum_with(""), steps);
  const double rubbing = horizontal_release(pendulum_with("<dynamics friction=\"3\"/>"), steps);
  EXPECT_NEAR(std::abs(free), kGravityTorque / kInertia * t, 1e-6);
  EXPECT_NEAR(std::abs(free) - std::abs(rubbing), 3.0 / kInertia * t, 1e-7);
}

TEST(World, EffortLimitSaturatesTheCommandedTorque) {
  // Hanging at rest, so that only the commanded torque acts; a continuous joint with an effort.
  World world;
  const MultiBodyHandle h = world.add_multibody(
      pendulum_with("<limit effort=\"2\" velocity=\"5\"/>"), Eigen::Isometry3d::Identity(), true);
  MultiBody& pendulum = world.multibody(h);
  EXPECT_EQ(pendulum.model().joints[0].effort, 2.0);
  pendulum.add_joint_torques(Eigen::VectorXd::Constant(1, 7.0));
  pendulum.add_joint_torques(Eigen::VectorXd::Constant(1, 3.0));  // 10 N m commanded in all
  ASSERT_TRUE(world.step());
  EXPECT_EQ(pendulum.applied_joint_torques()[0], 2.0);
  const double qd = pendulum.joint_velocities()[0];
  EXPECT_NEAR(qd, 2.0 / 0.254 * 1e-3, 1e-12);  // qdd = 2 N m / I for one step
  pendulum.add_joint_torques(Eigen::VectorXd::Constant(1, -10.0));
  ASSERT_TRUE(world.step());
  EXPECT_EQ(pendulum.applied_joint_torques()[0], -2.0);
  // Commands below the limit pass unchanged and are cleared after their step.
  pendulum.add_joint_torques(Eigen::VectorXd::Constant(1, 0.5));
  ASSERT_TRUE(world.step());
  EXPECT_EQ(pendulum.applied_joint_torques()[0], 0.5);
  ASSERT_TRUE(world.step());
  EXPECT_EQ(pendulum.applied_joint_torques()[0], 0.0);
}

TEST(World, VelocityLimitSaturatesADrivenJoint) {
  // No gravity: 50 N m on I = 0.254 kg m^2 accelerates at 197 rad/s^2, past 2 rad/s in 11 ms.
  World world(WorldParams{.gravity_W = Eigen::Vector3d::Zero()});
  const MultiBodyHandle h = world.add_multibody(
      pendulum_with("<limit effort=\"0\" velocity=\"2\"/>"), Eigen::Isometry3d::Identity(), true);
  MultiBody& pendulum = world.multibody(h);
  // The velocity row is the only row of this multibody, so one solver iteration solves it
  // exactly: the rate ends each step at the limit up to rounding (1e-12 rad/s).
  double q_before = 0.0;
  for (int i = 0; i < 200; ++i) {
    pendulum.add_joint_torques(Eigen::VectorXd::Constant(1, 50.0));
    ASSERT_TRUE(world.step());
    EXPECT_LE(pendulum.joint_velocities()[0], 2.0 + 1e-12) << "step " << i;
    if (i == 99) q_before = pendulum.joint_positions()[0];
  }
  EXPECT_NEAR(pendulum.joint_velocities()[0], 2.0, 1e-12);
  // Saturated, the joint advances by limit * dt per step: 100 steps, 0.2 rad.
  EXPECT_NEAR(pendulum.joint_positions()[0] - q_before, 0.2, 1e-9);
  // And the other way.
  for (int i = 0; i < 200; ++i) {
    pendulum.add_joint_torques(Eigen::VectorXd::Constant(1, -50.0));
    ASSERT_TRUE(world.step());
    EXPECT_GE(pendulum.joint_velocities()[0], -2.0 - 1e-12) << "step " << i;
  }
  EXPECT_NEAR(pendulum.joint_velocities()[0], -2.0, 1e-12);
  // Without the limit the same torque would have reached 197 rad/s^2 * 0.1 s = 19.7 rad/s.
}

TEST(World, BelowItsVelocityLimitAJointMovesExactlyAsWithoutIt) {
  // Released from the horizontal, the pendulum peaks at sqrt(2 m g l / I) = 6.2 rad/s: a limit
  // of 7 rad/s never binds, and the run is bit-identical to one without a limit.
  auto run = [](const UrdfModel& model) {
    World world;
    const MultiBodyHandle h = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
    MultiBody& pendulum = world.multibody(h);
    pendulum.set_joint_positions(Eigen::VectorXd::Constant(1, std::numbers::pi / 2.0));
    std::vector<double> state;
    double peak = 0.0;
    for (int i = 0; i < 2000; ++i) {
      EXPECT_TRUE(world.step());
      state.push_back(pendulum.joint_positions()[0]);
      state.push_back(pendulum.joint_velocities()[0]);
      peak = std::max(peak, std::abs(pendulum.joint_velocities()[0]));
    }
    EXPECT_GT(peak, 6.0);
    return state;
  };
  const std::vector<double> limited = run(pendulum_with("<limit effort=\"0\" velocity=\"7\"/>"));
  const std::vector<double> free = run(pendulum_with(""));
  ASSERT_EQ(limited.size(), free.size());
  for (std::size_t i = 0; i < free.size(); ++i) ASSERT_EQ(limited[i], free[i]) << "entry " << i;

  // The same for arm2 (limits 3 rad/s) held by a PD law against gravity on the ground with a
  // box in its hand: contacts, a grasp and joint-limit rows share the solver with the limit.
  auto run_arm = [](const UrdfModel& model) {
    World world;
    world.add_ground();
    const MultiBodyHandle h = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
    MultiBody& arm = world.multibody(h);
    arm.set_joint_positions(Eigen::Vector2d(0.5, -0.9));
    const int hand = arm.link_index("hand");
    const BodyHandle box = world.add_box("box", Eigen::Vector3d(0.1, 0.1, 0.1), 1.0,
                                         arm.link_pose(hand) * translation(0.04, 0.0, -0.07));
    world.make_grasp(h, hand, box);
    std::vector<double> state;
    double peak = 0.0;
    for (int i = 0; i < 1000; ++i) {
      // The set-point swings at up to 1.5 rad/s, half the limit.
      const Eigen::Vector2d q0(0.5 + 0.3 * std::sin(0.005 * i), -0.9);
      arm.add_joint_torques(1000.0 * (q0 - arm.joint_positions()) - 20.0 * arm.joint_velocities());
      EXPECT_TRUE(world.step());
      for (double x : arm.joint_velocities()) state.push_back(x);
      for (int k = 0; k < 3; ++k) state.push_back(world.body_pose(box).translation()[k]);
      peak = std::max(peak, arm.joint_velocities().cwiseAbs().maxCoeff());
    }
    EXPECT_GT(peak, 1.0);
    EXPECT_LT(peak, 3.0);
    return state;
  };
  const UrdfModel arm = load_urdf(data("arm2.urdf"));
  ASSERT_EQ(arm.joints[0].velocity, 3.0);
  UrdfModel unlimited = arm;
  for (UrdfJoint& j : unlimited.joints) j.velocity = 0.0;
  const std::vector<double> a = run_arm(arm);
  const std::vector<double> b = run_arm(unlimited);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "arm entry " << i;
}

TEST(World, BadInputIsRejected) {
  EXPECT_THROW(World(WorldParams{.step_s = 0.0}), InputError);
  World world;
  try {
    world.add_box("b", Eigen::Vector3d(0.1, 0.1, 0.1), -1.0, Eigen::Isometry3d::Identity());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("body 'b': mass_kg must be >= 0, got -1"),
              std::string::npos)
        << e.what();
  }
  const UrdfModel model = load_urdf(data("arm2.urdf"));
  try {
    world.add_multibody(model, Eigen::Isometry3d::Identity(), false);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("root link 'base' has no mass"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace tandem
