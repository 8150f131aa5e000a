#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "tandem/robots/cartesian_impedance.hpp"
#include "tandem/robots/robot_data.hpp"
#include "tandem/robots/robot_model.hpp"
#include "tandem/tasks/episode.hpp"
#include "tandem/tasks/scene.hpp"

namespace tandem {

/// A robot dof driven by a joint servo, a PD at every physics step towards a desired position
/// and velocity: tau = stiffness (q_d - q) + damping (qdot_d - qdot).
struct ServoDof {
  std::string joint;          ///< a joint name of the robot's model
  double stiffness = 2000.0;  ///< [N m/rad | N/m]
  double damping = 100.0;     ///< [N m s/rad | N s/m]
};

/// One arm of a Bullet scene: a named chain of a scene robot, and the wrist F/T sensor that
/// carries its tool.
struct ArmSpec {
  std::string robot;   ///< a RobotSpec::name of the scene
  std::string chain;   ///< a chain of that robot's model (its `.chains.toml`)
  std::string sensor;  ///< a SensorSpec::name of the scene; its link and every distal link are
                       ///< the tool, whose weight is subtracted from the reading
  /// Axes of the impedance gains of the arm's commands.
  ImpedanceFrame impedance_frame = ImpedanceFrame::kWorld;
  /// Joint-space damping on the chain dofs [N m s/rad].
  double joint_damping = 0.5;
  /// Dofs of the robot outside the chain that the arm's commands move through the robot's joint
  /// servo (a mobile platform's x, y and yaw): ArmCommand::servo_q and servo_qdot give their
  /// desired positions and velocities, in this order.
  std::vector<ServoDof> servo_dofs = {};
  /// Fill ArmObservation::F_env_joint_W: the robot's joint-torque residual is taken over the
  /// physics step before each observation (its joint positions and velocities are read before
  /// every physics step). Off: F_env_joint_W stays zero and nothing of it is computed.
  bool joint_torque_wrench = false;
};

/// The EpisodeWorld of Bullet tasks: a built Scene whose arms are driven by Cartesian impedance
/// (or joint torques) with the robot's gravity term added once per robot, however many arms it
/// has. Each control tick it turns every arm's command into joint torques at the configuration it
/// last observed and holds them over the tick's physics steps.
///
/// The dofs of a robot that no arm commands (a platform, a hip, a head) are held at the positions
/// of the last set_robot_configuration() by the robot's own joint servo, a PD at every physics
/// step (`JointHold`), on top of the gravity term. An arm's ArmSpec::servo_dofs are driven by the
/// same servo, with their own gains, towards the positions and velocities of the arm's last
/// command that gave them (ArmCommand::servo_q), else held where they were set.
///
/// Observation of an arm (ArmObservation): its chain's joint positions and velocities as
/// Bullet integrates them, its TCP pose and twist in W from the robot model at its base pose,
/// and its wrist reading turned into the wrench the tool exerts on its environment: the sensor
/// reading minus the tool's known static weight (its links' URDF masses and centres of mass, and
/// the load of a body it holds, set_tool_load()), negated, moved to the TCP and rotated into W.
/// The tool's inertia is not compensated: an accelerating tool reads -m a, as on a robot. Before
/// the world's first physics step the sensor has measured nothing and F_env_W is zero (the tool
/// stands at rest where set_robot_configuration() put it: it would read its weight, which is
/// subtracted).
///
/// With ArmSpec::joint_torque_wrench the arm also senses its environment through its joints: the
/// joint-torque residual of the robot's last physics step (robots/dynamics.hpp: the torques the
/// step's motion needed by the robot model, minus the torques the motors applied, gravity
/// compensation and joint servo included) is the joint torques of the external forces, exact for
/// Bullet's semi-implicit step of a model that matches the URDF. Its chain's part, through a damped
/// least-squares inverse of J^T at the step's start (damping kJointWrenchDamping), is the TCP
/// wrench on the arm; minus a held load's weight (set_tool_load()), negated, it is
/// F_env_joint_W. The tool's inertia is compensated there (it is in the model), a held load's is
/// not. A joint a limit held in the step (its rate at its velocity limit, or its position within
/// 1e-3 of a position limit) carries the limit's constraint torque, which no TCP force explains:
/// its row is left out of the least squares.
///
/// The observed TCP twist is the TCP's in W, every moving dof of the robot included; the twist the
/// impedance damps towards is the chain's own, relative to the chain's root link, so a controller
/// whose platform moves (ArmSpec::servo_dofs) subtracts the platform's part from the TCP twist it
/// commands.
/// Gains of the joint servo that holds a robot's dofs that no arm commands. The default damping
/// suits heavy dofs (a platform, a hip); a light one left to it (ARMAR-III's wrist, ~0.005 kg m^2
/// with the hand) is past the explicit step's stability bound at 1 ms and chatters against its
/// velocity limit: command such an arm instead (a joint PD of its own).
struct JointHold {
  double stiffness = 2000.0;  ///< [N m/rad | N/m]
  double damping = 100.0;     ///< [N m s/rad | N s/m]
};

class BulletArmsWorld final : public EpisodeWorld {
 public:
  /// Damping [m] of the least-squares inverse of J^T behind ArmObservation::F_env_joint_W: it
  /// biases the wrench by about (damping / sigma_min(J))^2, under 1e-5 away from singular poses.
  static constexpr double kJointWrenchDamping = 1e-3;

  /// Takes the scene; throws InputError naming the arm for an unknown robot, chain or sensor,
  /// or a sensor on another robot.
  BulletArmsWorld(Scene scene, const std::vector<ArmSpec>& arms, const JointHold& hold = {});
  BulletArmsWorld(const BulletArmsWorld&) = delete;
  BulletArmsWorld& operator=(const BulletArmsWorld&) = delete;

  Plant plant() const override { return Plant::kBullet; }
  int arms() const override { return static_cast<int>(arms_.size()); }
  void observe(int arm, ArmObservation& observation) override;
  void command(int arm, const ArmCommand& command) override;
  void step() override;
  const Status& status() const override { return scene_.world().status(); }
  const World* bullet_world() const override { return &scene_.world(); }

  Scene& scene() { return scene_; }
  const Scene& scene() const { return scene_; }
  /// Sets an arm's robot joint positions (all the robot's dofs) at rest, before the episode.
  void set_robot_configuration(int arm, const Eigen::Ref<const Eigen::VectorXd>& q);
  /// Moves where the joint servo holds dof `dof` of an arm's robot, a dof that no arm commands
  /// (a torso turning while the arms carry): the servo pulls it there from the next physics
  /// step on. Does not allocate.
  void set_hold_target(int arm, DofIndex dof, double q);
  /// The load data of a body the arm's tool holds for good (a sponge welded to the hand): from
  /// now on observe() subtracts its weight, `mass_kg` at the body's origin (its centre of mass in
  /// Bullet), from the wrist's reading as it does the tool links'. Mass 0 removes the load. The
  /// weld itself is the task's (World::make_grasp); a load that is not welded to the tool reads
  /// minus its weight. Throws InputError for a negative or non-finite mass.
  void set_tool_load(int arm, BodyHandle body, double mass_kg);
  /// The TCP pose of an arm for the robot's current joint positions.
  Eigen::Isometry3d tcp_pose(int arm);
  /// The base pose X_WB of an arm's robot.
  const Eigen::Isometry3d& base_pose(int arm) const;

 private:
  struct Robot {
    MultiBodyHandle handle;
    std::shared_ptr<const RobotModel> model;
    RobotData data;
    Eigen::Isometry3d X_WB;
    Eigen::VectorXd q;
    Eigen::VectorXd qdot;
    Eigen::VectorXd tau;          // held over the tick's physics steps
    Eigen::VectorXd tau_scratch;  // one arm's or the gravity term
    Eigen::VectorXd q_hold;       // where the servo holds the dofs no arm commands
    Eigen::VectorXd qdot_hold;    // and at what velocity (servo-driven dofs)
    Eigen::VectorXd hold_stiffness;
    Eigen::VectorXd hold_damping;
    std::vector<int> held;  // those dofs
    bool dirty = true;      // a command arrived since tau was summed
    // Joint-torque sensing (some arm's ArmSpec::joint_torque_wrench): the state before the last
    // physics step, and the residual of that step, computed at most once per step.
    bool senses_torques = false;
    RobotData dynamics;  // scratch of the residual, apart from `data` (the observed state's)
    Eigen::VectorXd q_before;
    Eigen::VectorXd qdot_before;
    Eigen::VectorXd tau_ext;
    std::int64_t residual_step = -1;  // World::steps() of tau_ext
  };
  struct Arm {
    int robot = 0;
    const KinematicChain* chain = nullptr;
    SensorHandle sensor;
    int sensor_link = 0;
    Eigen::Isometry3d X_LS = Eigen::Isometry3d::Identity();
    std::vector<int> tool_links;  // the sensor's link and every link distal to it, with mass
    BodyHandle load;              // set_tool_load()
    double load_mass_kg = 0.0;
    CartesianImpedanceParams impedance;
    CartesianTarget target;
    Eigen::VectorXd tau;     // this arm's torques on its robot's dofs
    std::vector<int> servo;  // robot dofs of ArmSpec::servo_dofs
    bool joint_torque_wrench = false;
    Eigen::VectorXd tau_chain;  // the residual's chain part
  };
  void read_state(Robot& robot);
  // The arms of robot slot `robot_slot` keep its current posture as their null-space reference.
  void keep_posture(int robot_slot);
  void sum_torques(Robot& robot);
  // F_env_joint_W of arm `a` from its robot's residual over the last physics step.
  void joint_torque_wrench(Arm& a, Robot& robot, const Eigen::Isometry3d& X_WTcp,
                           Vector6d& F_env_W);

  Scene scene_;
  JointHold hold_;
  std::vector<Robot> robots_;
  std::vector<Arm> arms_;
};

}  // namespace tandem
