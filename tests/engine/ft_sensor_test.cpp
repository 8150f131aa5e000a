// The wrist F/T sensor of World: what the tool exerts on the sensor (contacts, grasps, weight,
// minus the tool's rate of change of momentum), and gravity_wrench_S.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "input_error_message.hpp"
#include "tandem/engine/world.hpp"

namespace tandem {
namespace {

constexpr double kG = 9.81;

Eigen::Isometry3d translation(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

std::string inertial(double mass_kg, const std::string& com_xyz) {
  return "<inertial><origin xyz=\"" + com_xyz + "\"/><mass value=\"" + std::to_string(mass_kg) +
         "\"/><inertia ixx=\"0.002\" ixy=\"0\" ixz=\"0\" iyy=\"0.003\" iyz=\"0\" izz=\"0.004\"/>"
         "</inertial>";
}

// A fixed base, one joint of `joint_type` along `axis` to a carriage (1 kg at its origin), and
// a tool of `tool_kg` welded to the carriage (fixed joint) with its centre of mass at `com` in
// the tool frame, and `tool_collision` as its collision element.
UrdfModel slide_with_tool(const std::string& joint_type, const std::string& axis, double tool_kg,
                          const std::string& com, const std::string& tool_collision = "") {
  return parse_urdf(
      "<robot name=\"slide\">\n<link name=\"base\"/>\n<link name=\"carriage\">" +
          inertial(1.0, "0 0 0") + "</link>\n<link name=\"tool\">" + inertial(tool_kg, com) +
          tool_collision + "</link>\n<joint name=\"drive\" type=\"" + joint_type +
          "\"><parent link=\"base\"/><child link=\"carriage\"/><origin xyz=\"0 0 1\"/>"
          "<axis xyz=\"" +
          axis +
          "\"/><limit lower=\"-10\" upper=\"10\" effort=\"0\" velocity=\"0\"/></joint>\n"
          "<joint name=\"mount\" type=\"fixed\"><parent link=\"carriage\"/><child link=\"tool\"/>"
          "<origin xyz=\"0 0 -0.05\" rpy=\"0.2 -0.1 0.3\"/></joint>\n</robot>\n",
      "slide.urdf");
}

// S tilted and offset from the tool frame, so that the frame change is tested too.
Eigen::Isometry3d sensor_frame() {
  Eigen::Isometry3d X_LS = translation(0.01, -0.02, 0.03);
  X_LS.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return X_LS;
}

// The tool's centre of mass from S's origin, in S.
Eigen::Vector3d com_in_sensor(const MultiBody& mb, int tool, const Eigen::Isometry3d& X_LS) {
  const Eigen::Isometry3d X_WS = mb.link_pose(tool) * X_LS;
  return X_WS.inverse() * mb.com_pose(tool).translation();
}

TEST(FtSensor, StaticToolReadsItsWeightAndTheMatchingTorque) {
  // A horizontal prismatic joint pinned at 0 by limits 1e-12 m apart: gravity does no work on
  // it, nothing drives it, and the tool stays still.
  const double mass = 1.3;
  UrdfModel model = slide_with_tool("prismatic", "1 0 0", mass, "0.03 -0.02 -0.08");
  model.joints[0].lower = -1e-12;
  model.joints[0].upper = 1e-12;
  World world;
  const MultiBodyHandle h = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
  const MultiBody& mb = world.multibody(h);
  const int tool = mb.link_index("tool");
  const Eigen::Isometry3d X_LS = sensor_frame();
  const SensorHandle sensor = world.add_ft_sensor(h, tool, X_LS);
  for (int i = 0; i < 200; ++i) ASSERT_TRUE(world.step());
  const Eigen::Isometry3d X_WS = mb.link_pose(tool) * X_LS;
  const Vector6d expected = gravity_wrench_S(mass, com_in_sensor(mb, tool, X_LS), X_WS.linear(),
                                             world.params().gravity_W);
  const Wrench& F_S = world.sensor_wrench(sensor);
  // Every velocity stays zero, so the reading is the weight and its moment up to the rounding
  // of a few products (1e-15 relative); 1e-6 N also covers a drift inside the 1e-12 m window.
  EXPECT_LT((F_S - expected).norm(), 1e-6) << F_S.transpose() << "\n" << expected.transpose();
  // The closed form: |F| = m g, torque = c x F with c = (0.03, -0.02, -0.08) m in the tool frame.
  EXPECT_NEAR(F_S.head<3>().norm(), mass * kG, 1e-6);
  const Eigen::Vector3d weight_W(0, 0, -mass * kG);
  const Eigen::Vector3d c_W = mb.com_pose(tool).translation() - X_WS.translation();
  EXPECT_LT((X_WS.linear() * F_S.tail<3>() - c_W.cross(weight_W)).norm(), 1e-6);
  EXPECT_NEAR((mb.link_pose(tool).linear().transpose() *
               (mb.com_pose(tool).translation() - mb.link_pose(tool).translation()))
                  .x(),
              0.03, 1e-12);
}

TEST(FtSensor, ToolOfAHeldArmReadsGravityWrench) {
  const UrdfModel model =
      load_urdf(std::filesystem::path(TANDEM_SOURCE_DIR) / "tests/engine/data/arm2.urdf");
  World world;
  const MultiBodyHandle h = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
  MultiBody& arm = world.multibody(h);
  const Eigen::Vector2d q0(0.5, -0.9);
  arm.set_joint_positions(q0);
  const int flange = arm.link_index("flange");
  const int hand = arm.link_index("hand");
  const Eigen::Isometry3d X_LS = sensor_frame();
  const SensorHandle sensor = world.add_ft_sensor(h, flange, X_LS);
  for (int i = 0; i < 3000; ++i) {
    arm.add_joint_torques(1000.0 * (q0 - arm.joint_positions()) - 20.0 * arm.joint_velocities());
    ASSERT_TRUE(world.step());
  }
  // The tool is the massless flange and the 0.5 kg hand (CoM 4 cm out).
  const Eigen::Isometry3d X_WS = arm.link_pose(flange) * X_LS;
  const Eigen::Vector3d p_SCom_S = X_WS.inverse() * arm.com_pose(hand).translation();
  const Vector6d expected =
      gravity_wrench_S(0.5, p_SCom_S, X_WS.linear(), world.params().gravity_W);
  const Wrench& F_S = world.sensor_wrench(sensor);
  // After 3 s of a damped hold the joints creep at < 1e-6 rad/s^2: the inertial part is below
  // 1e-6 of the weight; 1e-4 N and 1e-5 N m leave room for the solver's joint-limit-free rounding.
  EXPECT_LT((F_S.head<3>() - expected.head<3>()).norm(), 1e-4) << F_S.transpose();
  EXPECT_LT((F_S.tail<3>() - expected.tail<3>()).norm(), 1e-5) << F_S.transpose();
}

TEST(FtSensor, AcceleratedToolReadsMinusMassTimesAcceleration) {
  const double tool_kg = 0.5;
  const double force_n = 6.0;
  World world(WorldParams{.gravity_W = Eigen::Vector3d::Zero()});
  const MultiBodyHandle h =
      world.add_multibody(slide_with_tool("prismatic", "1 0 0", tool_kg, "0.1 0.02 -0.05"),
                          Eigen::Isometry3d::Identity(), true);
  MultiBody& mb = world.multibody(h);
  const int tool = mb.link_index("tool");
  const Eigen::Isometry3d X_LS = sensor_frame();
  const SensorHandle sensor = world.add_ft_sensor(h, tool, X_LS);
  // The whole slide (1 kg carriage + tool) accelerates at a = F / (1 + m) along x of W.
  const Eigen::Vector3d a_W(force_n / (1.0 + tool_kg), 0.0, 0.0);
  for (int i = 0; i < 100; ++i) {
    mb.add_joint_torques(Eigen::VectorXd::Constant(1, force_n));
    ASSERT_TRUE(world.step());
    const Eigen::Isometry3d X_WS = mb.link_pose(tool) * X_LS;
    const Eigen::Vector3d f_W = -tool_kg * a_W;
    const Eigen::Vector3d c_W = mb.com_pose(tool).translation() - X_WS.translation();
    const Wrench& F_S = world.sensor_wrench(sensor);
    // A prismatic joint has a constant Jacobian: the velocity difference of a step is exactly
    // a dt, up to rounding of velocities ~0.3 m/s (1e-16 relative, / dt): 1e-9 N.
    EXPECT_LT((X_WS.linear() * F_S.head<3>() - f_W).norm(), 1e-9) << "step " << i;
    EXPECT_LT((X_WS.linear() * F_S.tail<3>() - c_W.cross(f_W)).norm(), 1e-9) << "step " << i;
  }
  EXPECT_NEAR(mb.joint_velocities()[0], a_W.x() * 0.1, 1e-12);
}

TEST(FtSensor, SpinningToolReadsItsCentrifugalForce) {
  // A revolute joint about z, no gravity, no torque: the tool's CoM circles at constant speed
  // and pulls outward on the sensor with m w^2 r.
  const double tool_kg = 0.5;
  const double omega = 2.0;
  World world(WorldParams{.gravity_W = Eigen::Vector3d::Zero()});
  UrdfModel model = slide_with_tool("revolute", "0 0 1", tool_kg, "0.2 0 0");
  model.joints[1].X_PJ = Eigen::Isometry3d::Identity();  // tool frame = carriage frame
  const MultiBodyHandle h = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
  MultiBody& mb = world.multibody(h);
  mb.set_joint_velocities(Eigen::VectorXd::Constant(1, omega));
  const int tool = mb.link_index("tool");
  const SensorHandle sensor = world.add_ft_sensor(h, tool, Eigen::Isometry3d::Identity());
  for (int i = 0; i < 500; ++i) ASSERT_TRUE(world.step());
  EXPECT_NEAR(mb.joint_velocities()[0], omega, 1e-9);
  const Eigen::Vector3d r_W = mb.com_pose(tool).translation() - mb.link_pose(tool).translation();
  const Eigen::Vector3d f_W = mb.link_pose(tool).linear() * world.sensor_wrench(sensor).head<3>();
  const Eigen::Vector3d expected = tool_kg * omega * omega * r_W;
  // The step's velocity difference is a chord of the velocity circle: its direction lags the
  // end pose by w dt / 2 = 1e-3 rad and its length is short by (w dt)^2 / 24: 2e-3 relative.
  EXPECT_LT((f_W - expected).norm(), 2e-3 * expected.norm()) << f_W.transpose();
}

TEST(FtSensor, ToolPressedOnATableReadsContactPlusWeight) {
  const double tool_kg = 0.5;
  const double push_n = 20.0;
  World world;
  // The tool is a 10 cm cube at the end of a vertical slide, pushed down on a static table.
  const UrdfModel model =
      slide_with_tool("prismatic", "0 0 1", tool_kg, "0 0 0",
                      "<collision><geometry><box size=\"0.1 0.1 0.1\"/></geometry></collision>");
  UrdfModel level = model;
  level.joints[1].X_PJ = translation(0, 0, -0.05);  // keep the cube level on the table
  const MultiBodyHandle h = world.add_multibody(level, Eigen::Isometry3d::Identity(), true);
  // Table top at z = 1 - 0.05 - 0.05 - 0.001: 1 mm below the cube.
  world.add_box("table", Eigen::Vector3d(0.5, 0.5, 0.2), 0.0, translation(0, 0, 0.899 - 0.1));
  MultiBody& mb = world.multibody(h);
  const int tool = mb.link_index("tool");
  const SensorHandle sensor = world.add_ft_sensor(h, tool, Eigen::Isometry3d::Identity());
  for (int i = 0; i < 1000; ++i) {
    mb.add_joint_torques(Eigen::VectorXd::Constant(1, -push_n));
    ASSERT_TRUE(world.step());
  }
  EXPECT_LT(std::abs(mb.joint_velocities()[0]), 1e-6);  // at rest on the table
  const Eigen::Vector3d f_W = mb.link_pose(tool).linear() * world.sensor_wrench(sensor).head<3>();
  // At rest the table carries push + weight of carriage and tool; the tool's side of that is
  // the contact force N = F + (1 + m) g up plus its own weight -m g: F + 1 kg g up.
  // The resting contact's impulses balance to the solver's tolerance (1e-3 of the load).
  EXPECT_NEAR(f_W.z(), push_n + 1.0 * kG, 1e-3 * (push_n + kG)) << f_W.transpose();
  EXPECT_LT(f_W.head<2>().norm(), 1e-3 * (push_n + kG));
}

// World::add_link_force on the tool: the free slide (no gravity) accelerates at a = F_x / (1 + m)
// along its axis (the joint carries the other components and the moment), and the sensor reads the
// external force minus the tool's m a, with the moments of both about S.
TEST(FtSensor, ExternalForceOnTheToolIsReadWithItsMoment) {
  const double tool_kg = 0.5;
  World world(WorldParams{.gravity_W = Eigen::Vector3d::Zero()});
  const MultiBodyHandle h =
      world.add_multibody(slide_with_tool("prismatic", "1 0 0", tool_kg, "0.1 0.02 -0.05"),
                          Eigen::Isometry3d::Identity(), true);
  MultiBody& mb = world.multibody(h);
  const int tool = mb.link_index("tool");
  const Eigen::Isometry3d X_LS = sensor_frame();
  const SensorHandle sensor = world.add_ft_sensor(h, tool, X_LS);
  const Eigen::Vector3d F_W(6.0, 2.0, -3.0);
  const Eigen::Vector3d r_W(0.1, -0.05, 0.2);  // from the tool's centre of mass to the point
  const Eigen::Vector3d a_W(F_W.x() / (1.0 + tool_kg), 0.0, 0.0);
  for (int i = 0; i < 100; ++i) {
    world.add_link_force(h, tool, F_W, mb.com_pose(tool).translation() + r_W);
    ASSERT_TRUE(world.step());
    const Eigen::Isometry3d X_WS = mb.link_pose(tool) * X_LS;
    const Eigen::Vector3d c_W = mb.com_pose(tool).translation() - X_WS.translation();
    const Wrench& F_S = world.sensor_wrench(sensor);
    const Eigen::Vector3d f_W = F_W - tool_kg * a_W;
    const Eigen::Vector3d tau_W = (c_W + r_W).cross(F_W) - c_W.cross(tool_kg * a_W);
    // As for a joint force: a prismatic joint's velocity difference is exactly a dt, up to the
    // rounding of velocities ~0.4 m/s (1e-16 relative, / dt): 1e-9.
    EXPECT_LT((X_WS.linear() * F_S.head<3>() - f_W).norm(), 1e-9) << "step " << i;
    EXPECT_LT((X_WS.linear() * F_S.tail<3>() - tau_W).norm(), 1e-9) << "step " << i;
  }
  EXPECT_NEAR(mb.joint_velocities()[0], a_W.x() * 0.1, 1e-12);
}

// A force on a link proximal to the sensor (the carriage) is not on the tool: the sensor reads only
// the tool's inertia, -m a. The force acts for one step only: the slide then coasts, and reads 0.
TEST(FtSensor, ExternalForceOffTheToolIsFeltOnlyThroughTheMotionAndLastsOneStep) {
  const double tool_kg = 0.5;
  const double dt = 1e-3;
  World world(WorldParams{.step_s = dt, .gravity_W = Eigen::Vector3d::Zero()});
  const MultiBodyHandle h = world.add_multibody(
      slide_with_tool("prismatic", "1 0 0", tool_kg, "0 0 0"), Eigen::Isometry3d::Identity(), true);
  MultiBody& mb = world.multibody(h);
  const int carriage = mb.link_index("carriage");
  const int tool = mb.link_index("tool");
  const SensorHandle sensor = world.add_ft_sensor(h, tool, Eigen::Isometry3d::Identity());
  const Eigen::Vector3d F_W(4.5, 0.0, 0.0);
  // Two calls before one step sum.
  world.add_link_force(h, carriage, 0.5 * F_W, mb.com_pose(carriage).translation());
  world.add_link_force(h, carriage, 0.5 * F_W, mb.com_pose(carriage).translation());
  ASSERT_TRUE(world.step());
  const double a = F_W.x() / (1.0 + tool_kg);
  const Eigen::Vector3d f_W = mb.link_pose(tool).linear() * world.sensor_wrench(sensor).head<3>();
  // Rounding only (see above).
  EXPECT_LT((f_W - Eigen::Vector3d(-tool_kg * a, 0.0, 0.0)).norm(), 1e-9) << f_W.transpose();
  EXPECT_NEAR(mb.joint_velocities()[0], a * dt, 1e-15);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(world.step());
  EXPECT_NEAR(mb.joint_velocities()[0], a * dt, 1e-15);  // no force, no damping: it coasts
  EXPECT_LT(world.sensor_wrench(sensor).norm(), 1e-9);
}

TEST(FtSensor, ExternalForceOnAnUnknownLinkIsRefused) {
  World world;
  const MultiBodyHandle h = world.add_multibody(slide_with_tool("prismatic", "1 0 0", 0.5, "0 0 0"),
                                                Eigen::Isometry3d::Identity(), true);
  EXPECT_EQ(test::message_of([&] {
              world.add_link_force(h, 7, Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero());
            }),
            "add_link_force: link 7 out of range for 'slide'");
  EXPECT_EQ(test::message_of([&] {
              world.add_link_force(h, 1, Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d::Zero());
            }),
            "add_link_force: force and point on 'slide' must be finite");
}

TEST(FtSensor, GravityWrenchIsWeightAndItsMoment) {
  const Eigen::Matrix3d R_WS =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -1, 0.2).normalized()).toRotationMatrix();
  const Eigen::Vector3d p(0.1, 0.2, -0.3);
  const Eigen::Vector3d g(0, 0, -9.81);
  const Vector6d F = gravity_wrench_S(2.0, p, R_WS, g);
  // Exact up to the rounding of one rotation and one cross product.
  EXPECT_TRUE((R_WS * F.head<3>()).isApprox(2.0 * g, 1e-14));
  EXPECT_TRUE(F.tail<3>().isApprox(p.cross(Eigen::Vector3d(F.head<3>())), 1e-14));
}

}  // namespace
}  // namespace tandem
