#include "tandem/tasks/bullet_arms.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "tandem/core/check.hpp"
#include "tandem/core/format.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/robots/dynamics.hpp"
#include "tandem/robots/gravity.hpp"
#include "tandem/robots/kinematics.hpp"

namespace tandem {

namespace {

// Whether a joint limit may have acted on `dof` in the step that ended at (q, qdot): its rate at
// the velocity limit (World's velocity constraint holds it there exactly), or its position within
// kNearLimitRad of a position limit. The constraint's torque is in the residual, and no TCP force
// explains it.
constexpr double kNearLimitRad = 1e-3;
bool at_a_limit(const RobotDof& dof, double q, double qdot) {
  if (dof.velocity_limit > 0.0 && std::abs(qdot) >= (1.0 - 1e-9) * dof.velocity_limit) return true;
  return q <= dof.lower + kNearLimitRad || q >= dof.upper - kNearLimitRad;
}

}  // namespace

BulletArmsWorld::BulletArmsWorld(Scene scene, const std::vector<ArmSpec>& arms,
                                 const JointHold& hold)
    : scene_(std::move(scene)), hold_(hold) {
  const std::vector<std::string> robot_names = scene_.robot_names();
  std::vector<int> robot_slot(robot_names.size(), -1);
  for (std::size_t a = 0; a < arms.size(); ++a) {
    const ArmSpec& spec = arms[a];
    const std::string context = "arm " + std::to_string(a) + " (robot '" + spec.robot + "')";
    std::size_t r = 0;
    while (r < robot_names.size() && robot_names[r] != spec.robot) ++r;
    if (r == robot_names.size()) throw InputError(context + ": the scene has no such robot");
    if (robot_slot[r] < 0) {
      robot_slot[r] = static_cast<int>(robots_.size());
      const std::shared_ptr<const RobotModel>& model = scene_.robot_model(spec.robot);
      const MultiBodyHandle handle = scene_.robot(spec.robot);
      const int dofs = model->num_dofs();
      robots_.push_back(Robot{handle,
                              model,
                              RobotData(*model),
                              scene_.world().multibody(handle).base_pose(),
                              Eigen::VectorXd::Zero(dofs),
                              Eigen::VectorXd::Zero(dofs),
                              Eigen::VectorXd::Zero(dofs),
                              Eigen::VectorXd::Zero(dofs),
                              Eigen::VectorXd::Zero(dofs),
                              Eigen::VectorXd::Zero(dofs),
                              Eigen::VectorXd::Constant(dofs, hold_.stiffness),
                              Eigen::VectorXd::Constant(dofs, hold_.damping),
                              {},
                              true,
                              false,
                              RobotData(*model),
                              {},
                              {},
                              {},
                              -1});
    }
    Robot& robot = robots_[static_cast<std::size_t>(robot_slot[r])];
    Arm arm;
    arm.robot = robot_slot[r];
    with_context(context, [&] { arm.chain = &robot.model->chain(spec.chain); });
    const Scene::SensorPlacement& placement = with_context(
        context,
        [&]() -> const Scene::SensorPlacement& { return scene_.sensor_placement(spec.sensor); });
    if (placement.robot != spec.robot) {
      throw InputError(context + ": sensor '" + spec.sensor + "' is on robot '" + placement.robot +
                       "'");
    }
    arm.sensor = scene_.sensor(spec.sensor);
    arm.sensor_link = placement.link;
    arm.X_LS = placement.X_LS;
    // The tool: the sensor's link and every link distal to it (parents come first in the model).
    const RobotModel& model = *robot.model;
    for (int i = arm.sensor_link; i < model.num_links(); ++i) {
      int up = i;
      while (up > arm.sensor_link) up = model.link(LinkIndex{up}).parent.value;
      if (up == arm.sensor_link && model.link(LinkIndex{i}).mass_kg > 0.0) {
        arm.tool_links.push_back(i);
      }
    }
    arm.impedance.frame = spec.impedance_frame;
    arm.impedance.joint_damping = spec.joint_damping;
    arm.impedance.q_nullspace = Eigen::VectorXd::Zero(arm.chain->num_dofs());
    arm.tau = Eigen::VectorXd::Zero(robot.model->num_dofs());
    if (spec.joint_torque_wrench) {
      arm.joint_torque_wrench = true;
      arm.tau_chain = Eigen::VectorXd::Zero(arm.chain->num_dofs());
      if (!robot.senses_torques) {
        robot.senses_torques = true;
        robot.q_before = Eigen::VectorXd::Zero(robot.model->num_dofs());
        robot.qdot_before = Eigen::VectorXd::Zero(robot.model->num_dofs());
        robot.tau_ext = Eigen::VectorXd::Zero(robot.model->num_dofs());
      }
    }
    for (const ServoDof& servo : spec.servo_dofs) {
      const int dof = model.dof_index(servo.joint).value;
      if (dof < 0) {
        throw InputError(context + ": servo dof '" + servo.joint +
                         "' is no movable joint of the robot");
      }
      for (const DofIndex chain_dof : arm.chain->dofs) {
        if (chain_dof.value == dof) {
          throw InputError(context + ": servo dof '" + servo.joint + "' is in chain '" +
                           spec.chain + "'");
        }
      }
      arm.servo.push_back(dof);
      robot.hold_stiffness[dof] = servo.stiffness;
      robot.hold_damping[dof] = servo.damping;
    }
    arms_.push_back(std::move(arm));
  }
  for (std::size_t r = 0; r < robots_.size(); ++r) {
    Robot& robot = robots_[r];
    std::vector<char> commanded(static_cast<std::size_t>(robot.model->num_dofs()), 0);
    for (const Arm& arm : arms_) {
      if (arm.robot != static_cast<int>(r)) continue;
      for (const DofIndex dof : arm.chain->dofs) commanded[static_cast<std::size_t>(dof.value)] = 1;
    }
    for (int dof = 0; dof < robot.model->num_dofs(); ++dof) {
      if (!commanded[static_cast<std::size_t>(dof)]) robot.held.push_back(dof);
    }
    read_state(robot);
    robot.q_hold = robot.q;
    keep_posture(static_cast<int>(r));
  }
}

void BulletArmsWorld::keep_posture(int robot_slot) {
  const Robot& robot = robots_[static_cast<std::size_t>(robot_slot)];
  for (Arm& arm : arms_) {
    if (arm.robot != robot_slot) continue;
    for (int k = 0; k < arm.chain->num_dofs(); ++k) {
      arm.impedance.q_nullspace[k] = robot.q[arm.chain->dofs[static_cast<std::size_t>(k)].value];
    }
  }
}

void BulletArmsWorld::read_state(Robot& robot) {
  const MultiBody& body = scene_.world().multibody(robot.handle);
  body.joint_positions(robot.q);
  body.joint_velocities(robot.qdot);
  forward_kinematics(*robot.model, robot.data, robot.q);
}

void BulletArmsWorld::set_hold_target(int arm, DofIndex dof, double q) {
  TANDEM_CHECK(arm >= 0 && arm < arms(), "arm index of this world");
  Robot& robot = robots_[static_cast<std::size_t>(arms_[static_cast<std::size_t>(arm)].robot)];
  TANDEM_CHECK(std::find(robot.held.begin(), robot.held.end(), dof.value) != robot.held.end(),
               "a held dof: one that no arm commands");
  robot.q_hold[dof.value] = q;
}

void BulletArmsWorld::set_robot_configuration(int arm, const Eigen::Ref<const Eigen::VectorXd>& q) {
  TANDEM_CHECK(arm >= 0 && arm < arms(), "arm index of this world");
  Robot& robot = robots_[static_cast<std::size_t>(arms_[static_cast<std::size_t>(arm)].robot)];
  MultiBody& body = scene_.world().multibody(robot.handle);
  body.set_joint_positions(q);
  body.set_joint_velocities(Eigen::VectorXd::Zero(body.num_dofs()));
  read_state(robot);
  robot.q_hold = robot.q;
  robot.qdot_hold.setZero();
  robot.dirty = true;
  keep_posture(arms_[static_cast<std::size_t>(arm)].robot);
}

void BulletArmsWorld::set_tool_load(int arm, BodyHandle body, double mass_kg) {
  TANDEM_CHECK(arm >= 0 && arm < arms(), "arm index of this world");
  if (!std::isfinite(mass_kg) || mass_kg < 0.0) {
    throw InputError("arm " + std::to_string(arm) +
                     ": tool load mass must be finite and >= 0, got " + format_double(mass_kg));
  }
  Arm& a = arms_[static_cast<std::size_t>(arm)];
  a.load = body;
  a.load_mass_kg = mass_kg;
}

Eigen::Isometry3d BulletArmsWorld::tcp_pose(int arm) {
  TANDEM_CHECK(arm >= 0 && arm < arms(), "arm index of this world");
  const Arm& a = arms_[static_cast<std::size_t>(arm)];
  Robot& robot = robots_[static_cast<std::size_t>(a.robot)];
  read_state(robot);
  return tip_pose_W(robot.data, *a.chain, robot.X_WB);
}

const Eigen::Isometry3d& BulletArmsWorld::base_pose(int arm) const {
  TANDEM_CHECK(arm >= 0 && arm < arms(), "arm index of this world");
  return robots_[static_cast<std::size_t>(arms_[static_cast<std::size_t>(arm)].robot)].X_WB;
}

void BulletArmsWorld::observe(int arm, ArmObservation& o) {
  TANDEM_CHECK(arm >= 0 && arm < arms(), "arm index of this world");
  const Arm& a = arms_[static_cast<std::size_t>(arm)];
  Robot& robot = robots_[static_cast<std::size_t>(a.robot)];
  read_state(robot);
  const KinematicChain& chain = *a.chain;
  const int n = chain.num_dofs();
  if (o.q.size() != n) o.q.resize(n);
  if (o.qdot.size() != n) o.qdot.resize(n);
  for (int k = 0; k < n; ++k) {
    const int dof = chain.dofs[static_cast<std::size_t>(k)].value;
    o.q[k] = robot.q[dof];
    o.qdot[k] = robot.qdot[dof];
  }
  o.X_WTcp = tip_pose_W(robot.data, chain, robot.X_WB);
  o.V_WTcp_W = tip_twist_W(*robot.model, robot.data, chain, robot.X_WB, robot.qdot);

  const RobotModel& model = *robot.model;
  double mass_kg = 0.0;
  Eigen::Vector3d moment_W = Eigen::Vector3d::Zero();  // sum of m_i p_WCom_i
  for (const int i : a.tool_links) {
    const RobotLink& link = model.link(LinkIndex{i});
    const Eigen::Isometry3d X_WLi = link_pose_W(robot.data, robot.X_WB, LinkIndex{i});
    mass_kg += link.mass_kg;
    moment_W += link.mass_kg * (X_WLi * link.p_LCom_L);
  }
  if (a.load_mass_kg > 0.0) {
    mass_kg += a.load_mass_kg;
    moment_W += a.load_mass_kg * scene_.world().body_pose(a.load).translation();
  }
  if (scene_.world().steps() == 0) {
    o.F_env_W.setZero();  // no reading yet
    o.F_env_joint_W.setZero();
    return;
  }
  const Eigen::Isometry3d X_WS =
      link_pose_W(robot.data, robot.X_WB, LinkIndex{a.sensor_link}) * a.X_LS;
  const Wrench& reading_S = scene_.world().sensor_wrench(a.sensor);
  const Eigen::Matrix3d& R_WS = X_WS.linear();
  const Eigen::Vector3d& p_WS = X_WS.translation();
  // The wrench on the tool from contacts and grasps: the reading minus the tool's weight.
  const Eigen::Vector3d weight_W = mass_kg * scene_.world().params().gravity_W;
  const Eigen::Vector3d p_WCom = mass_kg > 0.0 ? Eigen::Vector3d(moment_W / mass_kg) : p_WS;
  const Eigen::Vector3d f_contact_W = R_WS * reading_S.head<3>() - weight_W;
  const Eigen::Vector3d tau_contact_S_W =
      R_WS * reading_S.tail<3>() - (p_WCom - p_WS).cross(weight_W);
  // Moved to the TCP and negated: what the tool exerts on its environment.
  const Eigen::Vector3d tau_contact_Tcp_W =
      tau_contact_S_W + (p_WS - o.X_WTcp.translation()).cross(f_contact_W);
  o.F_env_W.head<3>() = -f_contact_W;
  o.F_env_W.tail<3>() = -tau_contact_Tcp_W;
  if (a.joint_torque_wrench) {
    joint_torque_wrench(arms_[static_cast<std::size_t>(arm)], robot, o.X_WTcp, o.F_env_joint_W);
  } else {
    o.F_env_joint_W.setZero();
  }
}

void BulletArmsWorld::joint_torque_wrench(Arm& a, Robot& robot, const Eigen::Isometry3d& X_WTcp,
                                          Vector6d& F_env_W) {
  const World& world = scene_.world();
  const RobotModel& model = *robot.model;
  if (robot.residual_step != world.steps()) {
    // robot.qdot is the velocity after the step (read_state()).
    joint_torque_residual(model, robot.dynamics, robot.X_WB, world.params().gravity_W,
                          robot.q_before, robot.qdot_before, robot.qdot, world.params().step_s,
                          world.multibody(robot.handle).applied_joint_torques(), robot.tau_ext);
    robot.residual_step = world.steps();
  }  // robot.dynamics holds the kinematics of q_before
  // The wrench on the arm at the TCP that best explains the chain's residual, at the step's start
  // (as tip_wrench_from_joint_torques(), without the joints a limit held in the step).
  const KinematicChain& chain = *a.chain;
  const int n = chain.num_dofs();
  auto J_W = robot.dynamics.J.leftCols(n);
  chain_jacobian_W(model, robot.dynamics, chain, robot.X_WB, J_W);
  for (int k = 0; k < n; ++k) {
    const int dof = chain.dofs[static_cast<std::size_t>(k)].value;
    a.tau_chain[k] = robot.tau_ext[dof];
    if (at_a_limit(model.dofs()[static_cast<std::size_t>(dof)], robot.q[dof], robot.qdot[dof])) {
      a.tau_chain[k] = 0.0;
      J_W.col(k).setZero();
    }
  }
  F_env_W = -damped_tip_wrench(J_W, a.tau_chain, kJointWrenchDamping);
  if (a.load_mass_kg > 0.0) {
    // The held load's weight, on the arm through the weld: not the environment's.
    const Eigen::Vector3d weight_W = a.load_mass_kg * world.params().gravity_W;
    const Eigen::Vector3d p_WLoad = world.body_pose(a.load).translation();
    F_env_W.head<3>() += weight_W;
    F_env_W.tail<3>() += (p_WLoad - X_WTcp.translation()).cross(weight_W);
  }
}

void BulletArmsWorld::command(int arm, const ArmCommand& command) {
  TANDEM_CHECK(arm >= 0 && arm < arms(), "arm index of this world");
  Arm& a = arms_[static_cast<std::size_t>(arm)];
  Robot& robot = robots_[static_cast<std::size_t>(a.robot)];
  switch (command.mode) {
    case CommandMode::kImpedance:
    case CommandMode::kPosition:  // a Bullet arm tracks a position through its impedance
      a.target.X_WT = command.X_WT;
      a.target.V_WT_W = command.V_WT_W;
      a.target.F_W = command.F_ff_W;
      a.impedance.stiffness_n_per_m = command.stiffness_n_per_m;
      a.impedance.stiffness_nm_per_rad = command.stiffness_nm_per_rad;
      a.impedance.damping_ns_per_m = command.damping_ns_per_m;
      a.impedance.damping_nms_per_rad = command.damping_nms_per_rad;
      a.impedance.nullspace_stiffness = command.nullspace_stiffness_nm_per_rad;
      if (command.q_nullspace.size() > 0) {
        TANDEM_CHECK(command.q_nullspace.size() == a.impedance.q_nullspace.size(),
                     "one null-space posture entry per chain dof");
        a.impedance.q_nullspace = command.q_nullspace;
      }
      cartesian_impedance_torques(*robot.model, robot.data, *a.chain, robot.X_WB, robot.q,
                                  robot.qdot, a.target, a.impedance, a.tau);
      break;
    case CommandMode::kJointTorque: {
      const KinematicChain& chain = *a.chain;
      TANDEM_CHECK(command.tau.size() == chain.num_dofs(), "one torque per chain dof");
      a.tau.setZero();
      for (int k = 0; k < chain.num_dofs(); ++k) {
        a.tau[chain.dofs[static_cast<std::size_t>(k)].value] = command.tau[k];
      }
      break;
    }
  }
  if (command.servo_q.size() > 0) {
    TANDEM_CHECK(command.servo_q.size() == static_cast<Eigen::Index>(a.servo.size()),
                 "one servo position per servo dof of the arm");
    const bool with_velocity = command.servo_qdot.size() == command.servo_q.size();
    for (std::size_t k = 0; k < a.servo.size(); ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      robot.q_hold[a.servo[k]] = command.servo_q[i];
      robot.qdot_hold[a.servo[k]] = with_velocity ? command.servo_qdot[i] : 0.0;
    }
  }
  robot.dirty = true;
}

void BulletArmsWorld::sum_torques(Robot& robot) {
  forward_kinematics(*robot.model, robot.data, robot.q);
  gravity_torques(*robot.model, robot.data, robot.X_WB, scene_.world().params().gravity_W,
                  robot.tau);
  const int slot = static_cast<int>(&robot - robots_.data());
  for (const Arm& a : arms_) {
    if (a.robot == slot) robot.tau += a.tau;
  }
  robot.dirty = false;
}

void BulletArmsWorld::step() {
  World& world = scene_.world();
  for (Robot& robot : robots_) {
    if (robot.dirty) sum_torques(robot);
    MultiBody& body = world.multibody(robot.handle);
    if (robot.senses_torques) {
      body.joint_positions(robot.q_before);
      body.joint_velocities(robot.qdot_before);
    }
    if (!robot.held.empty()) {
      // The joint servo of the dofs no arm commands runs at the physics rate.
      body.joint_positions(robot.q);
      body.joint_velocities(robot.qdot);
      robot.tau_scratch = robot.tau;
      for (const int dof : robot.held) {
        robot.tau_scratch[dof] +=
            robot.hold_stiffness[dof] * (robot.q_hold[dof] - robot.q[dof]) +
            robot.hold_damping[dof] * (robot.qdot_hold[dof] - robot.qdot[dof]);
      }
      body.add_joint_torques(robot.tau_scratch);
    } else {
      body.add_joint_torques(robot.tau);
    }
  }
  world.step();
}

}  // namespace tandem
