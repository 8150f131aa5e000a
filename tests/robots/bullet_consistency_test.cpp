// The kinematic model against Bullet: the same URDF loaded into a btMultiBody (engine World)
// must give the same link frames, for robots standing anywhere in W and for two robots in one
// world, and the Cartesian impedance law must press on a table with the force, and come to rest
// at the place, that its stiffness and set-point predict.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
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

Eigen::Isometry3d pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

Eigen::Matrix3d rot(double angle_rad, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle_rad, axis).matrix();
}

// Not the identity on any axis: turned about z and tilted about x, and off the origin.
Eigen::Isometry3d tilted_base() {
  return pose(rot(2.1, Eigen::Vector3d::UnitZ()) * rot(0.35, Eigen::Vector3d::UnitX()),
              Eigen::Vector3d(0.8, -1.3, 0.4));
}

void expect_fk_equals_bullet(const std::filesystem::path& urdf_path, std::uint64_t seed) {
  const UrdfModel urdf = load_urdf(urdf_path);
  const RobotModel model(urdf);
  RobotData data(model);
  World world;
  const Eigen::Isometry3d X_WB = tilted_base();
  const MultiBodyHandle handle = world.add_multibody(urdf, X_WB, true);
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
      const LinkIndex link(l);  // the engine's MultiBody counts links with plain ints
      const Eigen::Matrix4d diff =
          body.link_pose(l).matrix() - link_pose_W(data, X_WB, link).matrix();
      EXPECT_LT(diff.cwiseAbs().maxCoeff(), 1e-9) << model.link(link).name;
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
// would accelerate them at ~1 rad/s^2 and move them by ~0.5 rad in the 1 s simulated). On a
// tilted base, gravity reaches the joints only through X_WB.
void expect_gravity_compensation_holds(const std::filesystem::path& urdf_path,
                                       const Eigen::Isometry3d& X_WB) {
  const UrdfModel urdf = load_urdf(urdf_path);
  const RobotModel model(urdf);
  RobotData data(model);
  World world;
  MultiBody& body = world.multibody(world.add_multibody(urdf, X_WB, true));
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
    gravity_torques(model, data, X_WB, world.params().gravity_W, tau);
    body.add_joint_torques(tau);
    ASSERT_TRUE(world.step()) << world.status().to_string();
  }
  body.joint_positions(q);
  // Rounding-level residual accelerations only: 1e-6 rad after 1000 steps.
  EXPECT_LT((q - q0).cwiseAbs().maxCoeff(), 1e-6) << urdf_path.filename();
}

TEST(BulletConsistency, GravityCompensationHoldsTheRobotStill) {
  expect_gravity_compensation_holds(kSource / "robots/lwr/lwr.urdf", Eigen::Isometry3d::Identity());
  expect_gravity_compensation_holds(kSource / "robots/armar3/armar3.urdf",
                                    Eigen::Isometry3d::Identity());
  expect_gravity_compensation_holds(kSource / "robots/lwr/lwr.urdf", tilted_base());
  expect_gravity_compensation_holds(kSource / "robots/armar3/armar3.urdf", tilted_base());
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
  const IkResult ik = solve_ik(model, data, chain, X_WTarget, IkParams{}, q);  // base at W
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
  const int pad = model.link_index("lwr_pad").value;
  const SensorHandle sensor = world.add_ft_sensor(robot, pad, Eigen::Isometry3d::Identity());

  CartesianImpedanceParams params;
  params.stiffness_n_per_m = Eigen::Vector3d(800.0, 800.0, 1000.0);
  params.stiffness_nm_per_rad = Eigen::Vector3d::Constant(50.0);
  params.damping_ns_per_m = Eigen::Vector3d::Constant(80.0);
  params.damping_nms_per_rad = Eigen::Vector3d::Constant(4.0);
  params.joint_damping = 0.5;
  const Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  CartesianTarget target;
  target.X_WT = X_WTarget;
  target.X_WT.translation().z() = table_top_z - depth_m;

  Eigen::VectorXd qdot(7);
  Eigen::VectorXd tau(7);
  Eigen::VectorXd tau_gravity(7);
  for (int step = 0; step < 4000; ++step) {
    body.joint_positions(q);
    body.joint_velocities(qdot);
    cartesian_impedance_torques(model, data, chain, X_WB, q, qdot, target, params, tau);
    gravity_torques(model, data, X_WB, world.params().gravity_W, tau_gravity);
    body.add_joint_torques(tau + tau_gravity);
    ASSERT_TRUE(world.step()) << world.status().to_string();
  }
  // The sensor also reads the pad's own weight (the tool is the pad): subtract it.
  const Eigen::Isometry3d X_WPad = body.link_pose(pad);
  const Wrench F_S = world.sensor_wrench(sensor) -
                     gravity_wrench_S(urdf.links[static_cast<std::size_t>(pad)].mass_kg,
                                      X_WPad.inverse() * body.com_pose(pad).translation(),
                                      X_WPad.linear(), world.params().gravity_W);
  const Eigen::Vector3d F_W = X_WPad.linear() * F_S.head<3>();
  const double predicted_n = params.stiffness_n_per_m.z() * depth_m;  // 30 N
  // The table pushes the pad up with the predicted force, within 2 %.
  EXPECT_NEAR(F_W.z(), predicted_n, 0.02 * predicted_n) << F_W.transpose();
  // At rest the pad lies on the table top (rigid contact: sub-millimetre penetration).
  forward_kinematics(model, data, q);
  const double tcp_z = tip_pose_W(data, chain, X_WB).translation().z();
  EXPECT_NEAR(tcp_z, table_top_z, 1e-3);
  // And the force equals the spring's own prediction from where the pad really is.
  EXPECT_NEAR(F_W.z(), params.stiffness_n_per_m.z() * (tcp_z - target.X_WT.translation().z()),
              0.02 * predicted_n);
  EXPECT_LT(qdot.norm(), 1e-3);  // settled
  RecordProperty("force_z_n", as_text(F_W.z()));
  RecordProperty("tcp_z_m", as_text(tcp_z));
}

// Two LWRs in one world, the second turned 90 deg about z and moved: for each, the model's TCP
// pose and Jacobian in W (from its own base pose) and the TCP twist agree with Bullet's frames.
class TwoLwrsTest : public ::testing::Test {
 protected:
  TwoLwrsTest()
      : urdf_(load_urdf(kSource / "robots/lwr/lwr.urdf")),
        model_(urdf_, load_chain_specs(kSource / "robots/lwr/lwr.chains.toml")),
        chain_(model_.chain("arm")) {
    X_WBase_[0] = pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, -0.9, 0.0));
    X_WBase_[1] =
        pose(rot(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()), Eigen::Vector3d(0.4, 0.8, 0.05));
    for (int r = 0; r < 2; ++r) {
      handle_[r] = world_.add_multibody(urdf_, X_WBase_[r], true, "lwr_" + std::to_string(r));
    }
  }
  MultiBody& body(int r) { return world_.multibody(handle_[r]); }

  UrdfModel urdf_;
  RobotModel model_;
  const KinematicChain& chain_;
  World world_;
  Eigen::Isometry3d X_WBase_[2];
  MultiBodyHandle handle_[2];
};

TEST_F(TwoLwrsTest, TcpPoseJacobianAndTwistInWEqualBullet) {
  RobotData data(model_);
  std::mt19937_64 rng(kSeed + 7);
  SCOPED_TRACE("seed " + std::to_string(kSeed + 7));
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int tcp = chain_.tip_link.value;  // engine link index
  Matrix6Xd J_W(6, chain_.num_dofs());
  double max_jacobian_difference = 0.0;
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q[2];
    for (int r = 0; r < 2; ++r) {
      q[r] = Eigen::VectorXd(7);
      for (int k = 0; k < 7; ++k) {
        q[r][k] = 1.5 * unit(rng);
      }
      body(r).set_joint_positions(q[r]);
    }
    for (int r = 0; r < 2; ++r) {
      const Eigen::Isometry3d& X_WB = X_WBase_[r];
      forward_kinematics(model_, data, q[r]);
      // FK to 1e-9 as in ForwardKinematicsEqualsBulletLinkTransforms.
      EXPECT_LT((tip_pose_W(data, chain_, X_WB).matrix() - body(r).link_pose(tcp).matrix())
                    .cwiseAbs()
                    .maxCoeff(),
                1e-9)
          << "robot " << r;
      chain_jacobian_W(model_, data, chain_, X_WB, J_W);
      // Central differences of Bullet's TCP pose, h = 1e-6 rad: truncation ~h^2 = 1e-12 m/rad,
      // round-off of poses near 1 m ~1e-15 / 1e-6 = 1e-9; asserted at 1e-6.
      const double h = 1e-6;
      for (int k = 0; k < 7; ++k) {
        Eigen::VectorXd qp = q[r];
        Eigen::VectorXd qm = q[r];
        qp[k] += h;
        qm[k] -= h;
        body(r).set_joint_positions(qp);
        const Eigen::Isometry3d Xp = body(r).link_pose(tcp);
        body(r).set_joint_positions(qm);
        const Eigen::Isometry3d Xm = body(r).link_pose(tcp);
        Vector6d numeric;
        numeric.head<3>() = (Xp.translation() - Xm.translation()) / (2 * h);
        numeric.tail<3>() = rotation_error(Xm.linear(), Xp.linear()) / (2 * h);
        const double difference = (J_W.col(k) - numeric).cwiseAbs().maxCoeff();
        EXPECT_LT(difference, 1e-6) << "robot " << r << " dof " << k;
        max_jacobian_difference = std::max(max_jacobian_difference, difference);
      }
      body(r).set_joint_positions(q[r]);
      // Twist: Bullet's link velocity from the same joint velocities, to round-off (1e-9).
      Eigen::VectorXd qdot(7);
      for (int k = 0; k < 7; ++k) {
        qdot[k] = unit(rng);
      }
      body(r).set_joint_velocities(qdot);
      Eigen::Vector3d v_W;
      Eigen::Vector3d w_W;
      body(r).link_velocity(tcp, v_W, w_W);
      const Vector6d V_W = tip_twist_W(model_, data, chain_, X_WB, qdot);
      EXPECT_LT((V_W.head<3>() - v_W).cwiseAbs().maxCoeff(), 1e-9) << "robot " << r;
      EXPECT_LT((V_W.tail<3>() - w_W).cwiseAbs().maxCoeff(), 1e-9) << "robot " << r;
      body(r).set_joint_velocities(Eigen::VectorXd::Zero(7));
    }
  }
  RecordProperty("max_jacobian_difference", as_text(max_jacobian_difference));
}

// Both robots held by impedance + gravity at a target offset from where they start, with a
// feed-forward force: without contact the wrench K (p_T - p) + F_ff vanishes at rest, so the TCP
// settles at p_T + K^-1 F_ff with K diagonal in W (robot 1) or in the target frame (robot 0,
// p_T + R_WT K^-1 R_WT^T F_ff), and at the target orientation. Gains in the wrong axes, or the
// base pose missed anywhere, would move the rest point by centimetres.
TEST_F(TwoLwrsTest, ImpedanceHoldsBothRobotsWhereTheClosedFormSays) {
  RobotData data(model_);
  CartesianImpedanceParams params[2];
  params[0].frame = ImpedanceFrame::kTarget;
  params[1].frame = ImpedanceFrame::kWorld;  // the turned robot: W's axes are not its base's
  CartesianTarget target[2];
  Eigen::Vector3d p_expected_W[2];
  Eigen::VectorXd q0(7);
  q0 << 0.2, 0.6, -0.1, -1.4, 0.1, 1.0, 0.3;
  const Eigen::Vector3d F_ff_W(4.0, -3.0, 2.0);
  for (int r = 0; r < 2; ++r) {
    params[r].stiffness_n_per_m = Eigen::Vector3d(400.0, 800.0, 1200.0);
    params[r].stiffness_nm_per_rad = Eigen::Vector3d::Constant(60.0);
    params[r].damping_ns_per_m = Eigen::Vector3d::Constant(60.0);
    params[r].damping_nms_per_rad = Eigen::Vector3d::Constant(4.0);
    params[r].joint_damping = 0.5;
    body(r).set_joint_positions(q0);
    forward_kinematics(model_, data, q0);
    target[r].X_WT = tip_pose_W(data, chain_, X_WBase_[r]);
    target[r].X_WT.translation() += Eigen::Vector3d(0.04, -0.03, 0.05);
    target[r].X_WT.linear() =
        rot(0.2, Eigen::Vector3d(1.0, 1.0, 0.0).normalized()) * target[r].X_WT.linear();
    target[r].F_W.head<3>() = F_ff_W;
    const Eigen::Matrix3d R_WG =
        r == 1 ? Eigen::Matrix3d(Eigen::Matrix3d::Identity()) : target[r].X_WT.rotation();
    p_expected_W[r] =
        target[r].X_WT.translation() +
        R_WG * params[r].stiffness_n_per_m.cwiseInverse().cwiseProduct(R_WG.transpose() * F_ff_W);
  }
  Eigen::VectorXd q(7);
  Eigen::VectorXd qdot(7);
  Eigen::VectorXd tau(7);
  Eigen::VectorXd tau_gravity(7);
  for (int step = 0; step < 4000; ++step) {
    for (int r = 0; r < 2; ++r) {
      body(r).joint_positions(q);
      body(r).joint_velocities(qdot);
      cartesian_impedance_torques(model_, data, chain_, X_WBase_[r], q, qdot, target[r], params[r],
                                  tau);
      gravity_torques(model_, data, X_WBase_[r], world_.params().gravity_W, tau_gravity);
      body(r).add_joint_torques(tau + tau_gravity);
    }
    ASSERT_TRUE(world_.step()) << world_.status().to_string();
  }
  for (int r = 0; r < 2; ++r) {
    body(r).joint_positions(q);
    body(r).joint_velocities(qdot);
    const Eigen::Isometry3d X_WTcp = body(r).link_pose(chain_.tip_link.value);
    const double position_error_m = (X_WTcp.translation() - p_expected_W[r]).norm();
    const double orientation_error_rad =
        rotation_error(X_WTcp.linear(), target[r].X_WT.linear()).norm();
    // After 4 s (damping ratio ~0.5 on the stiffest axis, time constants below 0.1 s) the rest
    // point is reached to well below the F/K offsets of 3.75-10 mm (measured ~1e-8 m): 1e-6 m,
    // 1e-4 rad.
    EXPECT_LT(position_error_m, 1e-6) << "robot " << r << ": " << X_WTcp.translation().transpose()
                                      << " vs " << p_expected_W[r].transpose();
    EXPECT_LT(orientation_error_rad, 1e-4) << "robot " << r;
    EXPECT_LT(qdot.norm(), 1e-3) << "robot " << r;
    RecordProperty("position_error_m_" + std::to_string(r), as_text(position_error_m));
  }
  // The two gain frames give two different rest points for the same offsets and force.
  EXPECT_GT(((p_expected_W[0] - target[0].X_WT.translation()) -
             (p_expected_W[1] - target[1].X_WT.translation()))
                .norm(),
            1e-3);
}

// Runs ARMAR-III (fixed base, turned and moved in W) for 1 s with both arms under impedance at
// their start poses and `gravity_terms` copies of the robot's gravity torques; returns the
// largest joint motion [rad | m].
double armar3_two_arm_hold_drift(int gravity_terms) {
  const UrdfModel urdf = load_urdf(kSource / "robots/armar3/armar3.urdf");
  const RobotModel model(urdf, load_chain_specs(kSource / "robots/armar3/armar3.chains.toml"));
  RobotData data(model);
  const Eigen::Isometry3d X_WB =
      pose(rot(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()), Eigen::Vector3d(1.0, -2.0, 0.0));
  World world;
  MultiBody& body = world.multibody(world.add_multibody(urdf, X_WB, true));
  Eigen::VectorXd q0 = model.neutral_configuration();
  q0[model.dof_index("right_elbow").value] = -0.6;
  q0[model.dof_index("left_elbow").value] = -0.6;
  q0[model.dof_index("right_shoulder2").value] = 0.3;
  q0[model.dof_index("left_shoulder2").value] = 0.3;
  q0[model.dof_index("hip_pitch").value] = 0.1;
  body.set_joint_positions(q0);
  const KinematicChain* arms[2] = {&model.chain("right_arm"), &model.chain("left_arm")};
  CartesianTarget targets[2];
  forward_kinematics(model, data, q0);
  for (int a = 0; a < 2; ++a) {
    targets[a].X_WT = tip_pose_W(data, *arms[a], X_WB);
  }
  // The defaults but for the rotational damping: the torques are explicit in the 1 ms step, and
  // 6 N m s/rad on ARMAR-III's light wrist and hand is past the stability bound of that step (an
  // arm at rest on its target then diverges from round-off within 1 s; 3 and below hold it).
  CartesianImpedanceParams params;
  params.damping_nms_per_rad = Eigen::Vector3d::Constant(2.0);
  params.joint_damping = 0.5;
  Eigen::VectorXd q = q0;
  Eigen::VectorXd qdot(model.num_dofs());
  Eigen::VectorXd tau_arm(model.num_dofs());
  Eigen::VectorXd tau_gravity(model.num_dofs());
  Eigen::VectorXd tau(model.num_dofs());
  for (int step = 0; step < 1000; ++step) {
    body.joint_positions(q);
    body.joint_velocities(qdot);
    tau.setZero();
    for (int a = 0; a < 2; ++a) {
      cartesian_impedance_torques(model, data, *arms[a], X_WB, q, qdot, targets[a], params,
                                  tau_arm);
      tau += tau_arm;
    }
    gravity_torques(model, data, X_WB, world.params().gravity_W, tau_gravity);
    tau += gravity_terms * tau_gravity;
    body.add_joint_torques(tau);
    if (!world.step()) {
      return std::numeric_limits<double>::infinity();
    }
  }
  body.joint_positions(q);
  return (q - q0).cwiseAbs().maxCoeff();
}

// Two arm controllers and one gravity term per robot: ARMAR-III stays put (rounding-level
// motion, as GravityCompensationHoldsTheRobotStill: 1e-6). Gravity added by each arm's call
// (twice) pushes the platform and hip, which no arm spring holds, far away.
TEST(BulletConsistency, Armar3TwoArmImpedancePlusOneGravityTermHoldsStill) {
  const double drift_once = armar3_two_arm_hold_drift(1);
  EXPECT_LT(drift_once, 1e-6);
  const double drift_twice = armar3_two_arm_hold_drift(2);
  EXPECT_GT(drift_twice, 1e-2);
  RecordProperty("drift_once", as_text(drift_once));
  RecordProperty("drift_twice", as_text(drift_twice));
}

}  // namespace
}  // namespace tandem
