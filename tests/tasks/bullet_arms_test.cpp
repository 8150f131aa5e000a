// BulletArmsWorld: arms of Bullet robots under impedance, each with its own controller through
// the episode loop. Two arms of one ARMAR-III hold still only if the robot's gravity term is
// added once; a resting arm's wrist reads zero once the tool's weight is subtracted; a pad
// pressed into a table reads the impedance's force, as the environment feels it.
#include "tandem/tasks/bullet_arms.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/robots/ik.hpp"
#include "tandem/robots/kinematics.hpp"
#include "tandem/tasks/armar3_start.hpp"
#include "tandem/tasks/assets.hpp"
#include "tandem/tasks/task.hpp"

namespace tandem {
namespace {

AssetCache& assets() {
  static AssetCache cache(DataDir{TANDEM_SOURCE_DIR, DataDirOrigin::kBuildTree});
  return cache;
}

// Holds the TCP where it was first observed (or at a fixed target), recording what it saw.
class HoldController final : public ArmController {
 public:
  explicit HoldController(double rotational_damping) : rotational_damping_(rotational_damping) {}
  void step(const ArmObservation& o, const PeerMessage*, ArmCommand& command) override {
    if (!has_target_) {
      target_ = o.X_WTcp;
      has_target_ = true;
    }
    if (o.tick == 0) first_ = o.X_WTcp;
    last_ = o;
    command.mode = CommandMode::kImpedance;
    command.X_WT = target_;
    command.V_WT_W.setZero();
    command.stiffness_n_per_m = stiffness_;
    command.damping_ns_per_m = Eigen::Vector3d::Constant(80.0);
    command.stiffness_nm_per_rad = Eigen::Vector3d::Constant(50.0);
    command.damping_nms_per_rad = Eigen::Vector3d::Constant(rotational_damping_);
  }
  void set_target(const Eigen::Isometry3d& X_WT) {
    target_ = X_WT;
    has_target_ = true;
  }
  Eigen::Vector3d stiffness_ = Eigen::Vector3d::Constant(1000.0);
  double rotational_damping_;
  bool has_target_ = false;
  Eigen::Isometry3d target_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d first_ = Eigen::Isometry3d::Identity();
  ArmObservation last_;
};

class NoHooks final : public EpisodeHooks {
 public:
  Status after_tick(const ArmObservation&, bool) override { return Status::ok(); }
};

EpisodeStats run(BulletArmsWorld& world, std::span<ArmController* const> arms, double seconds) {
  RandomStreams streams(1);
  TraceRecorder trace;
  TaskContext context{streams, trace, nullptr, &assets()};
  EpisodeClock clock = EpisodeClock::from_rates(1e-3, 500.0);
  clock.ticks = clock.ticks_in(seconds);
  NoHooks hooks;
  return run_episode(clock, world, arms, PeerChannelParams{}, PeerTopology::none(arms.size()),
                     hooks, context);
}

TEST(BulletArms, TwoArmsOfOneRobotHoldStillWithItsGravityAddedOnce) {
  SceneSpec spec;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).matrix();
  X_WB.translation() = Eigen::Vector3d(1.0, -2.0, 0.0);
  spec.robots.push_back({"armar", "robots/armar3/armar3.urdf", X_WB, true, {}});
  spec.sensors.push_back({"right_wrist", "armar", "right_hand"});
  spec.sensors.push_back({"left_wrist", "armar", "left_hand"});
  BulletArmsWorld world(build_scene(spec, assets()), {{"armar", "right_arm", "right_wrist"},
                                                      {"armar", "left_arm", "left_wrist"}});
  const RobotModel& model = *world.scene().robot_model("armar");
  const Eigen::VectorXd q0 = armar3_start_configuration(model);
  world.set_robot_configuration(0, q0);
  // 2 N m s/rad: ARMAR-III's light wrist is past the explicit step's stability bound at 6.
  HoldController right(2.0);
  HoldController left(2.0);
  ArmController* const arms[] = {&right, &left};
  const EpisodeStats stats = run(world, arms, 1.0);
  ASSERT_TRUE(stats.status.is_ok()) << stats.status.to_string();
  // Gravity twice would sag the hands by centimetres (robots' bullet_consistency_test measures
  // > 1 cm); held once, the residual is the torques' one-tick hold: well under 1 mm.
  for (const HoldController* arm : {&right, &left}) {
    const double drift = (arm->last_.X_WTcp.translation() - arm->first_.translation()).norm();
    EXPECT_LT(drift, 1e-3);
    // At rest, nothing touching: the wrist minus the hand's weight reads nothing (0.05 N of a
    // several-newton weight).
    EXPECT_LT(arm->last_.F_env_W.head<3>().norm(), 0.05) << arm->last_.F_env_W.transpose();
    EXPECT_LT(arm->last_.F_env_W.tail<3>().norm(), 0.01) << arm->last_.F_env_W.transpose();
    EXPECT_EQ(arm->last_.F_env_joint_W, Vector6d::Zero());  // not asked for (ArmSpec)
  }
  EXPECT_EQ(right.last_.q.size(), 7);
}

TEST(BulletArms, APadPressedIntoATableReadsTheImpedanceForce) {
  const double table_top_z = 0.30;
  const double depth_m = 0.03;
  SceneSpec spec;
  spec.world.solver_iterations = 50;
  spec.robots.push_back({"lwr", "robots/lwr/lwr.urdf", Eigen::Isometry3d::Identity(), true, {}});
  BodySpec table;
  table.name = "table";
  table.size_m = Eigen::Vector3d(0.5, 0.6, table_top_z);
  table.mass_kg = 0.0;
  table.X_WB.translation() = Eigen::Vector3d(0.55, 0.0, table_top_z / 2);
  spec.bodies.push_back(table);
  spec.sensors.push_back({"wrist", "lwr", "lwr_pad"});
  ArmSpec arm_spec{"lwr", "arm", "wrist"};
  arm_spec.joint_torque_wrench = true;
  BulletArmsWorld world(build_scene(spec, assets()), {arm_spec});
  const RobotModel& model = *world.scene().robot_model("lwr");
  // Start hovering 4 cm above the table, the pad facing down.
  Eigen::Isometry3d X_WTarget = Eigen::Isometry3d::Identity();
  X_WTarget.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitY()).matrix();
  X_WTarget.translation() = Eigen::Vector3d(0.55, 0.05, table_top_z + 0.04);
  Eigen::VectorXd q(7);
  q << 0.0, 0.6, 0.0, -1.4, 0.0, 1.0, 0.0;
  RobotData data(model);
  ASSERT_EQ(solve_ik(model, data, model.chain("arm"), X_WTarget, IkParams{}, q).status,
            IkStatus::kConverged);
  world.set_robot_configuration(0, q);
  HoldController arm(4.0);
  arm.stiffness_ = Eigen::Vector3d(800.0, 800.0, 1000.0);
  Eigen::Isometry3d pressed = X_WTarget;
  pressed.translation().z() = table_top_z - depth_m;
  arm.set_target(pressed);
  ArmController* const arms[] = {&arm};
  const EpisodeStats stats = run(world, arms, 4.0);
  ASSERT_TRUE(stats.status.is_ok()) << stats.status.to_string();
  // The pad pushes down on the table with K depth = 30 N (2 %, as the robots' test of the same
  // set-up); the tool's own weight is not in it.
  const Eigen::Vector3d& f = arm.last_.F_env_W.head<3>();
  EXPECT_NEAR(f.z(), -1000.0 * depth_m, 0.02 * 1000.0 * depth_m) << f.transpose();
  EXPECT_LT(f.head<2>().norm(), 0.05 * 1000.0 * depth_m);
  // The joint torques read the same push on the table (at the pad's face, the TCP, where its TCP
  // equivalent is exact): the residual of the last step is the contact's impulse over it, as the
  // wrist's reading. Measured: the normal force equal to 0.5 mN; along the table they differ by
  // 0.29 N and about z by 0.12 N m, a cause not traced (the wrist reads the tool's inertia, -m a,
  // the residual does not). Bounds: 0.01 N normal, 0.5 N and 0.3 N m for the rest.
  const Vector6d& F_joint = arm.last_.F_env_joint_W;
  const Vector6d difference = F_joint - arm.last_.F_env_W;
  EXPECT_LT(std::abs(difference.z()), 0.01) << F_joint.transpose() << "\n"
                                            << arm.last_.F_env_W.transpose();
  EXPECT_LT(difference.head<2>().norm(), 0.5);
  EXPECT_LT(difference.tail<3>().norm(), 0.3);
  std::printf("joint torques less the wrist: %g N normal, %g N along, %g N m\n", difference.z(),
              difference.head<2>().norm(), difference.tail<3>().norm());
}

// ARMAR-III's right hand holds a 50 g sponge welded under it (table-wipe's tool). At rest in free
// air the raw wrist reading is the weight of hand and sponge in the sensor frame (the weld's
// constraint force carries the sponge); with the sponge's load data set, the observed wrench is
// zero: below 0.25 N at every tick of the last 0.2 s, half the sponge's 0.49 N weight, so an
// uncompensated sponge fails it (measured: 0.49 N without the load, under 0.1 N with it: the weld's
// iterative solve leaves a step-to-step jitter of about 0.08 N). Two orientations of the hand:
// table-wipe's start (wrist bent 0.85 rad, the hand 47 degrees below the horizontal) and the
// wrist bent 0.45 rad (the hand 23 degrees steeper). Before the first physics step the sensor has
// read nothing and the observed wrench is zero, not minus the tool's weight.
TEST(BulletArms, AHeldToolLoadIsCompensatedAtRestInFreeAir) {
  constexpr double kSpongeKg = 0.05;
  const double g = 9.81;
  for (const double wrist2_rad : {0.85, 0.45}) {
    for (const bool with_load : {false, true}) {
      SCOPED_TRACE("wrist2 " + std::to_string(wrist2_rad) + (with_load ? " with" : " without") +
                   " the load");
      SceneSpec spec;
      spec.robots.push_back(
          {"armar", "robots/armar3/armar3.urdf", Eigen::Isometry3d::Identity(), true, {}});
      spec.sensors.push_back({"wrist", "armar", "right_hand"});
      BodySpec sponge;
      sponge.name = "sponge";
      sponge.shape = BodyShape::kMesh;
      sponge.mesh = "meshes/sponge.stl";
      sponge.mass_kg = kSpongeKg;
      spec.bodies.push_back(sponge);
      ArmSpec arm_spec{"armar", "right_arm", "wrist"};
      arm_spec.joint_torque_wrench = true;
      BulletArmsWorld world(build_scene(spec, assets()), {arm_spec});
      const RobotModel& model = *world.scene().robot_model("armar");
      Eigen::VectorXd q = model.neutral_configuration();
      q[model.dof_index("right_shoulder1").value] = -0.15;
      q[model.dof_index("right_elbow").value] = -1.3;
      q[model.dof_index("right_wrist2").value] = wrist2_rad;
      world.set_robot_configuration(0, q);
      World& w = world.scene().world();
      const MultiBodyHandle armar = world.scene().robot("armar");
      const int hand = w.multibody(armar).link_index("right_hand");
      // The sponge level, 45 mm under the TCP (as table-wipe holds it), welded to the hand.
      Eigen::Isometry3d X_WSponge = Eigen::Isometry3d::Identity();
      X_WSponge.translation() = world.tcp_pose(0).translation() - Eigen::Vector3d(0, 0, 0.045);
      w.set_body_pose(world.scene().body("sponge"), X_WSponge);
      w.make_grasp(armar, hand, world.scene().body("sponge"));
      if (with_load) world.set_tool_load(0, world.scene().body("sponge"), kSpongeKg);
      ArmObservation o;
      world.observe(0, o);
      EXPECT_EQ(o.F_env_W, Vector6d::Zero());  // no reading before the first step
      EXPECT_EQ(o.F_env_joint_W, Vector6d::Zero());
      // table-wipe's impedance at 500 Hz, the hand held where it is.
      ArmCommand command;
      command.X_WT = o.X_WTcp;
      command.stiffness_n_per_m = Eigen::Vector3d(1000.0, 1000.0, 500.0);
      command.damping_ns_per_m = Eigen::Vector3d::Constant(60.0);
      command.stiffness_nm_per_rad = Eigen::Vector3d::Constant(100.0);
      command.damping_nms_per_rad = Eigen::Vector3d::Constant(1.0);
      double worst_n = 0.0;
      double worst_joint_n = 0.0;
      Eigen::Vector3d mean_N = Eigen::Vector3d::Zero();
      Eigen::Vector3d mean_joint_N = Eigen::Vector3d::Zero();
      for (int tick = 0; tick < 1000; ++tick) {
        world.observe(0, o);
        if (tick >= 900) {
          worst_n = std::max(worst_n, o.F_env_W.head<3>().norm());
          mean_N += o.F_env_W.head<3>() / 100.0;
          worst_joint_n = std::max(worst_joint_n, o.F_env_joint_W.head<3>().norm());
          mean_joint_N += o.F_env_joint_W.head<3>() / 100.0;
        }
        world.command(0, command);
        world.step();
        world.step();
      }
      EXPECT_LT(o.V_WTcp_W.head<3>().norm(), 1e-3);  // at rest
      // The raw reading: hand (0.7 kg) and sponge hanging from the sensor, in S.
      const Eigen::Isometry3d X_WS = w.multibody(armar).link_pose(hand);
      const Eigen::Vector3d weight_S =
          (0.7 + kSpongeKg) * (X_WS.linear().transpose() * Eigen::Vector3d(0.0, 0.0, -g));
      const Wrench& raw_S = w.sensor_wrench(world.scene().sensor("wrist"));
      EXPECT_LT((raw_S.head<3>() - weight_S).norm(), 0.25) << raw_S.transpose();
      // The joint torques read the same: the weld carries the sponge's weight into the arm, and
      // the load data subtracts it (same bounds).
      if (with_load) {
        EXPECT_LT(worst_n, 0.25) << mean_N.transpose();
        EXPECT_LT(worst_joint_n, 0.25) << mean_joint_N.transpose();
      } else {
        // The sponge's weight: the tool seems to pull up on its environment by m g.
        EXPECT_NEAR(mean_N.z(), kSpongeKg * g, 0.1) << mean_N.transpose();
        EXPECT_NEAR(mean_joint_N.z(), kSpongeKg * g, 0.1) << mean_joint_N.transpose();
      }
    }
  }
}

TEST(BulletArms, UnknownNamesAreInputErrors) {
  SceneSpec spec;
  spec.robots.push_back({"lwr", "robots/lwr/lwr.urdf", Eigen::Isometry3d::Identity(), true, {}});
  spec.sensors.push_back({"wrist", "lwr", "lwr_pad"});
  auto make = [&](const ArmSpec& arm) {
    BulletArmsWorld world(build_scene(spec, assets()), {arm});
  };
  EXPECT_THROW(make({"nobody", "arm", "wrist"}), InputError);
  EXPECT_THROW(make({"lwr", "no_chain", "wrist"}), InputError);
  EXPECT_THROW(make({"lwr", "arm", "no_sensor"}), InputError);
}

// Drives the platform along x at a constant speed through the arm's servo dofs, the hand carried
// along with it.
class DriveController final : public ArmController {
 public:
  explicit DriveController(double speed_m_per_s) : speed_m_per_s_(speed_m_per_s) {}
  void step(const ArmObservation& o, const PeerMessage*, ArmCommand& command) override {
    if (o.tick == 0) start_ = o.X_WTcp;
    last_ = o;
    const double x_m = speed_m_per_s_ * o.time_s;
    command.mode = CommandMode::kImpedance;
    command.X_WT = start_;
    command.X_WT.translation().x() += x_m;
    // The impedance damps the chain's own twist, relative to the torso, which the platform
    // carries along: zero here.
    command.V_WT_W.setZero();
    command.damping_nms_per_rad = Eigen::Vector3d::Constant(2.0);
    command.servo_q = Eigen::Vector3d(x_m, 0.0, 0.0);
    command.servo_qdot = Eigen::Vector3d(speed_m_per_s_, 0.0, 0.0);
  }
  double speed_m_per_s_;
  Eigen::Isometry3d start_ = Eigen::Isometry3d::Identity();
  ArmObservation last_;
};

TEST(BulletArms, AnArmsServoDofsFollowItsCommands) {
  SceneSpec spec;
  spec.robots.push_back({"armar",
                         "robots/armar3/armar3.urdf",
                         Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, 0.01)),
                         true,
                         {}});
  spec.sensors.push_back({"right_wrist", "armar", "right_hand"});
  ArmSpec arm{"armar", "right_arm", "right_wrist"};
  arm.servo_dofs = {{"platform_x", 40000.0, 4000.0},
                    {"platform_y", 40000.0, 4000.0},
                    {"platform_yaw", 8000.0, 800.0}};
  BulletArmsWorld world(build_scene(spec, assets()), {arm});
  const RobotModel& model = *world.scene().robot_model("armar");
  Eigen::VectorXd q0 = model.neutral_configuration();
  q0[model.dof_index("right_elbow").value] = -0.6;
  q0[model.dof_index("right_shoulder2").value] = 0.3;
  world.set_robot_configuration(0, q0);
  DriveController drive(0.3);
  ArmController* const arms[] = {&drive};
  const EpisodeStats stats = run(world, arms, 2.0);
  ASSERT_TRUE(stats.status.is_ok()) << stats.status.to_string();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.num_dofs());
  world.scene().world().multibody(world.scene().robot("armar")).joint_positions(q);
  // The servo's PD with the velocity fed forward (omega 15 rad/s, damping ratio 0.8 on the
  // robot's 165 kg) tracks a constant speed once the start's transient (a few 0.1 s) died out:
  // at 2 s the platform is where the last command put it, to the tick's 2 ms of travel (0.6 mm).
  const double commanded_m = 0.3 * (2.0 - 2e-3);
  EXPECT_NEAR(q[model.dof_index("platform_x").value], commanded_m, 2e-3);
  EXPECT_NEAR(q[model.dof_index("platform_y").value], 0.0, 1e-4);
  EXPECT_NEAR(q[model.dof_index("platform_yaw").value], 0.0, 1e-4);
  // The hand went along, its pose in W tracked to a few millimetres (the arm's impedance of
  // 1000 N/m against the hand's share of the servo's pull).
  EXPECT_NEAR(drive.last_.X_WTcp.translation().x() - drive.start_.translation().x(), commanded_m,
              5e-3);
  // The observed twist is the hand's in W, the platform's motion included.
  EXPECT_NEAR(drive.last_.V_WTcp_W.x(), 0.3, 0.01);
}

TEST(BulletArms, ServoDofsMustBeJointsOutsideTheChain) {
  SceneSpec spec;
  spec.robots.push_back(
      {"armar", "robots/armar3/armar3.urdf", Eigen::Isometry3d::Identity(), true, {}});
  spec.sensors.push_back({"right_wrist", "armar", "right_hand"});
  auto message = [&](const std::string& joint) -> std::string {
    ArmSpec arm{"armar", "right_arm", "right_wrist"};
    arm.servo_dofs = {{joint, 1000.0, 100.0}};
    try {
      BulletArmsWorld world(build_scene(spec, assets()), {arm});
    } catch (const InputError& e) {
      return e.what();
    }
    return "no InputError";
  };
  EXPECT_EQ(message("wheel"),
            "arm 0 (robot 'armar'): servo dof 'wheel' is no movable joint of the robot");
  EXPECT_EQ(message("right_elbow"),
            "arm 0 (robot 'armar'): servo dof 'right_elbow' is in chain 'right_arm'");
}

}  // namespace
}  // namespace tandem
