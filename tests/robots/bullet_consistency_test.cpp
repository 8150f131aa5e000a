// The kinematic model against Bullet: the same URDF loaded into a btMultiBody (engine World)
// must give the same link frames, and the Cartesian impedance law must press on a table with the
// force that its stiffness and set-point predict.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "tandem/engine/world.hpp"
#include "tandem/robots/cartesian_impedance.hpp"
#include "tandem/robots/gravity.hpp"
#include "tandem/robots/ik.hpp"
#include "tandem/robots/kinematics.hpp"

namespace tandem {
namespace {

const std::filesystem::path kSource = TANDEM_SOURCE_DIR;
constexpr std::uint64_t kSeed = 314;

std::string as_text(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

void expect_fk_equals_bullet(const std::filesystem::path& urdf_path, std::uint64_t seed) {
  const UrdfModel urdf = load_urdf(urdf_path);
  const RobotModel model(urdf);
  RobotData data(model);
  World world;
  const MultiBodyHandle handle = world.add_multibody(urdf, Eigen::Isometry3d::Identity(), true);
  MultiBody& body = world.multibody(handle);
  ASSERT_EQ(body.num_dofs(), model.num_dofs());
  std::mt19937_64 rng(seed);
  SCOPED_TRACE(urdf_path.filename().string() + ", seed " + std::to_string(seed));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double max_difference = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(model.num_dofs());
    for (int k = 0; k < model.num_dofs(); ++k) {
      const double lo = std::max(model.lower_limits()[k], -3.0);
      const double hi = std::min(model.upper_limits()[k], 3.0);
      q[k] = lo + (hi - lo) * unit(rng);
    }
    body.set_joint_positions(q);
    forward_kinematics(model, data, q);
    for (int l = 0; l < model.num_links(); ++l) {
      // Both are double-precision products of the same ~20 transforms; Bullet goes through
      // centre-of-mass frames, which adds a few roundings: agreement ~1e-15, asserted at 1e-9.
      const Eigen::Matrix4d diff = body.link_pose(l).matrix() - link_pose(data, l).matrix();
      EXPECT_LT(diff.cwiseAbs().maxCoeff(), 1e-9) << model.link(l).name;
      max_difference = std::max(max_difference, diff.cwiseAbs().maxCoeff());
    }
  }
  ::testing::Test::RecordProperty(urdf_path.stem().string() + "_max_pose_difference",
                                  as_text(max_difference));
}

TEST(BulletConsistency, ForwardKinematicsEqualsBulletLinkTransforms) {
  expect_fk_equals_bullet(kSource / "robots/lwr/lwr.urdf", kSeed);
  expect_fk_equals_bullet(kSource / "robots/armar3/armar3.urdf", kSeed + 1);
}

// Gravity compensation from the model holds Bullet's robot still: with tau = g(q) applied every
// step the joints stay where they started (any mismatch in masses, centres of mass or frames
// would accelerate them at ~1 rad/s^2 and move them by ~0.5 rad in the 1 s simulated).
void expect_gravity_compensation_holds(const std::filesystem::path& urdf_path) {
  const UrdfModel urdf = load_urdf(urdf_path);
  const RobotModel model(urdf);
  RobotData data(model);
  World world;
  MultiBody& body = world.multibody(world.add_multibody(urdf, Eigen::Isometry3d::Identity(), true));
  Eigen::VectorXd q0 = model.neutral_configuration();
  for (int k = 0; k < model.num_dofs(); ++k) {
    const double lo = std::max(model.lower_limits()[k], -1.0);
    const double hi = std::min(model.upper_limits()[k], 1.0);
    q0[k] = lo + (hi - lo) * (0.3 + 0.4 * ((k * 7) % 5) / 4.0);  // inside the limits
  }
  body.set_joint_positions(q0);
  Eigen::VectorXd q = q0;
  Eigen::VectorXd tau(model.num_dofs());
  for (int step = 0; step < 1000; ++step) {
    body.joint_positions(q);
    forward_kinematics(model, data, q);
    gravity_torques(model, data, world.params().gravity_W, tau);
    body.add_joint_torques(tau);
    ASSERT_TRUE(world.step()) << world.status().to_string();
  }
  body.joint_positions(q);
  // Rounding-level residual accelerations only: 1e-6 rad after 1000 steps.
  EXPECT_LT((q - q0).cwiseAbs().maxCoeff(), 1e-6) << urdf_path.filename();
}

TEST(BulletConsistency, GravityCompensationHoldsTheRobotStill) {
  expect_gravity_compensation_holds(kSource / "robots/lwr/lwr.urdf");
  expect_gravity_compensation_holds(kSource / "robots/armar3/armar3.urdf");
}

// An impedance-controlled LWR pushes its pad into a rigid table with the set-point 30 mm below
// the table top. At rest the pad sits on the top, so the static balance of the impedance law
// (gravity compensated with the same masses Bullet simulates) predicts a normal force of
// k_z * 0.03 m on the table, read by the F/T sensor from the contact impulses.
TEST(BulletConsistency, ImpedanceLwrPressingOnTableSettlesAtPredictedForce) {
  const UrdfModel urdf = load_urdf(kSource / "robots/lwr/lwr.urdf");
  const RobotModel model(urdf, load_chain_specs(kSource / "robots/lwr/lwr.chains.toml"));
  const KinematicChain& chain = model.chain("arm");
  RobotData data(model);

  const double table_top_z = 0.30;
  const double depth_m = 0.03;
  Eigen::Isometry3d X_WTarget = Eigen::Isometry3d::Identity();
  X_WTarget.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitY()).matrix();
  X_WTarget.translation() = Eigen::Vector3d(0.55, 0.05, table_top_z + 0.04);

  // Start hovering 4 cm above the table (IK from a bent arm).
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q << 0.0, 0.6, 0.0, -1.4, 0.0, 1.0, 0.0;
  const IkResult ik = solve_ik(model, data, chain, X_WTarget, IkParams{}, q);
  ASSERT_EQ(ik.status, IkStatus::kConverged);

  WorldParams world_params;
  world_params.solver_iterations = 50;
  World world(world_params);
  const MultiBodyHandle robot = world.add_multibody(urdf, Eigen::Isometry3d::Identity(), true);
  Eigen::Isometry3d X_WTable = Eigen::Isometry3d::Identity();
  X_WTable.translation() = Eigen::Vector3d(0.55, 0.0, table_top_z / 2);
  world.add_box("table", Eigen::Vector3d(0.5, 0.6, table_top_z), 0.0, X_WTable);
  MultiBody& body = world.multibody(robot);
  body.set_joint_positions(q);
  const int pad = model.link_index("lwr_pad");
  const SensorHandle sensor = world.add_ft_sensor(robot, pad, Eigen::Isometry3d::Identity());

  CartesianImpedanceParams params;
  params.stiffness_n_per_m = Eigen::Vector3d(800.0, 800.0, 1000.0);
  params.stiffness_nm_per_rad = Eigen::Vector3d::Constant(50.0);
  params.damping_ns_per_m = Eigen::Vector3d::Constant(80.0);
  params.damping_nms_per_rad = Eigen::Vector3d::Constant(4.0);
  params.joint_damping = 0.5;
  params.gravity_W_m_per_s2 = world.params().gravity_W;
  CartesianTarget target;
  target.X_WT = X_WTarget;
  target.X_WT.translation().z() = table_top_z - depth_m;

  Eigen::VectorXd qdot(7);
  Eigen::VectorXd tau(7);
  for (int step = 0; step < 4000; ++step) {
    body.joint_positions(q);
    body.joint_velocities(qdot);
    cartesian_impedance_torques(model, data, chain, q, qdot, target, params, tau);
    body.add_joint_torques(tau);
    ASSERT_TRUE(world.step()) << world.status().to_string();
  }
  // The sensor also reads the pad's own weight (the tool is the pad): subtract it.
  const Eigen::Isometry3d X_WPad = body.link_pose(pad);
  const Wrench F_S =
      world.sensor_wrench(sensor) -
      gravity_wrench_S(urdf.links[static_cast<std::size_t>(pad)].mass_kg,
                       X_WPad.inverse() * body.com_pose(pad).translation(), X_WPad.linear(),
                       world.params().gravity_W);
  const Eigen::Vector3d F_W = X_WPad.linear() * F_S.head<3>();
  const double predicted_n = params.stiffness_n_per_m.z() * depth_m;  // 30 N
  // The table pushes the pad up with the predicted force, within 2 %.
  EXPECT_NEAR(F_W.z(), predicted_n, 0.02 * predicted_n) << F_W.transpose();
  // At rest the pad lies on the table top (rigid contact: sub-millimetre penetration).
  forward_kinematics(model, data, q);
  const double tcp_z = data.p_WL[static_cast<std::size_t>(chain.tip_link)].z();
  EXPECT_NEAR(tcp_z, table_top_z, 1e-3);
  // And the force equals the spring's own prediction from where the pad really is.
  EXPECT_NEAR(F_W.z(), params.stiffness_n_per_m.z() * (tcp_z - target.X_WT.translation().z()),
              0.02 * predicted_n);
  EXPECT_LT(qdot.norm(), 1e-3);  // settled
  RecordProperty("force_z_n", as_text(F_W.z()));
  RecordProperty("tcp_z_m", as_text(tcp_z));
}

}  // namespace
}  // namespace tandem
