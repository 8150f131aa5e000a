// Kinematics of the robot models: FK + Jacobian of the chair-pushing chain, with the full-tree
// FK as the reference in the same binary, the same in the world frame of a placed base, plus
// gravity, the impedance law (alone, and with the robot's gravity term as one control tick) and
// the damped pseudo-inverse step. The model is built before the timed loop.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "tandem/robots/cartesian_impedance.hpp"
#include "tandem/robots/gravity.hpp"
#include "tandem/robots/ik.hpp"
#include "tandem/robots/kinematics.hpp"

namespace tandem {
namespace {

const std::filesystem::path kArmar =
    std::filesystem::path(TANDEM_SOURCE_DIR) / "robots/armar3/armar3.urdf";
const std::filesystem::path kLwr = std::filesystem::path(TANDEM_SOURCE_DIR) / "robots/lwr/lwr.urdf";

Eigen::VectorXd some_configuration(const RobotModel& model) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd q(model.num_dofs());
  for (int k = 0; k < model.num_dofs(); ++k) {
    const double lo = std::max(model.lower_limits()[k], -1.0);
    const double hi = std::min(model.upper_limits()[k], 1.0);
    q[k] = lo + (hi - lo) * unit(rng);
  }
  return q;
}

// A base pose away from the identity: rotated about z and x, translated.
Eigen::Isometry3d some_base_pose() {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = (Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
                      .matrix();
  X_WB.translation() = Eigen::Vector3d(1.0, -0.5, 0.2);
  return X_WB;
}

enum class JacobianFrame { kBase, kWorld };

// Times FK (the chain's path only, or the whole tree) + the chain's Jacobian in B or in W.
void time_fk_jacobian(benchmark::State& state, const RobotModel& model, const KinematicChain& chain,
                      bool whole_tree, JacobianFrame frame = JacobianFrame::kBase) {
  RobotData data(model);
  const Eigen::VectorXd q = some_configuration(model);
  const Eigen::Isometry3d X_WB = some_base_pose();
  Matrix6Xd J(6, chain.num_dofs());
  for (auto _ : state) {
    if (whole_tree) {
      forward_kinematics(model, data, q);
    } else {
      forward_kinematics(model, data, q, chain);
    }
    if (frame == JacobianFrame::kWorld) {
      chain_jacobian_W(model, data, chain, X_WB, J);
    } else {
      chain_jacobian(model, data, chain, J);
    }
    benchmark::DoNotOptimize(J.data());
    benchmark::ClobberMemory();
  }
  state.counters["dofs"] = chain.num_dofs();
}

// 13 dofs: platform x, y, yaw + hip pitch, roll, yaw + the 7-DOF right arm, world to right_tcp.
KinematicChain armar3_13dof(const RobotModel& model) {
  return model.make_chain({"right_arm_13dof", "world", "right_tcp", {}, ""});
}

void fk_jacobian_13dof(benchmark::State& state) {
  const RobotModel model = load_robot_model(kArmar);
  time_fk_jacobian(state, model, armar3_13dof(model), false);
}
BENCHMARK(fk_jacobian_13dof)->Name("kinematics/fk_jacobian_13dof");

// The same chain with its Jacobian rotated into W (a placed base).
void fk_jacobian_w_13dof(benchmark::State& state) {
  const RobotModel model = load_robot_model(kArmar);
  time_fk_jacobian(state, model, armar3_13dof(model), false, JacobianFrame::kWorld);
}
BENCHMARK(fk_jacobian_w_13dof)->Name("kinematics/fk_jacobian_w_13dof");

// The report's chair-pushing chain right_arm_chair: the same path with hip roll locked, 12 dofs.
void fk_jacobian_chair_12dof(benchmark::State& state) {
  const RobotModel model = load_robot_model(kArmar);
  time_fk_jacobian(state, model, model.chain("right_arm_chair"), false);
}
BENCHMARK(fk_jacobian_chair_12dof)->Name("kinematics/fk_jacobian_chair_12dof");

// Reference: FK of the whole tree (both arms, head, hands) before the same 13-dof Jacobian.
void fk_full_tree_jacobian_13dof(benchmark::State& state) {
  const RobotModel model = load_robot_model(kArmar);
  time_fk_jacobian(state, model, armar3_13dof(model), true);
}
BENCHMARK(fk_full_tree_jacobian_13dof)->Name("kinematics/fk_full_tree_jacobian_13dof");

void gravity_armar3(benchmark::State& state) {
  const RobotModel model = load_robot_model(kArmar);
  RobotData data(model);
  forward_kinematics(model, data, some_configuration(model));
  Eigen::VectorXd tau(model.num_dofs());
  const Eigen::Vector3d g_W(0.0, 0.0, -9.81);
  const Eigen::Isometry3d X_WB = some_base_pose();
  for (auto _ : state) {
    gravity_torques(model, data, X_WB, g_W, tau);
    benchmark::DoNotOptimize(tau.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(gravity_armar3)->Name("kinematics/gravity_armar3");

// The LWR impedance law: FK, Jacobian, wrench, J^T F; with `with_gravity` also the robot's
// gravity term, i.e. one control tick of a torque-controlled arm.
void time_impedance_lwr(benchmark::State& state, bool with_gravity) {
  const RobotModel model = load_robot_model(kLwr);
  RobotData data(model);
  const KinematicChain& chain = model.chain("arm");
  const Eigen::VectorXd q = some_configuration(model);
  const Eigen::VectorXd qdot = Eigen::VectorXd::Constant(7, 0.1);
  const Eigen::Isometry3d X_WB = some_base_pose();
  const Eigen::Vector3d g_W(0.0, 0.0, -9.81);
  CartesianTarget target;
  target.X_WT.translation() = X_WB * Eigen::Vector3d(0.5, 0.0, 0.4);
  const CartesianImpedanceParams params;
  Eigen::VectorXd tau(7);
  Eigen::VectorXd tau_gravity(7);
  for (auto _ : state) {
    cartesian_impedance_torques(model, data, chain, X_WB, q, qdot, target, params, tau);
    if (with_gravity) {
      gravity_torques(model, data, X_WB, g_W, tau_gravity);
      tau += tau_gravity;
    }
    benchmark::DoNotOptimize(tau.data());
    benchmark::ClobberMemory();
  }
}

void impedance_lwr(benchmark::State& state) { time_impedance_lwr(state, false); }
BENCHMARK(impedance_lwr)->Name("kinematics/impedance_lwr");

void impedance_gravity_lwr(benchmark::State& state) { time_impedance_lwr(state, true); }
BENCHMARK(impedance_gravity_lwr)->Name("kinematics/impedance_gravity_lwr");

// One resolved-rate step of the chair-pushing chain with the report's weights.
void damped_pinv_step_chair_12dof(benchmark::State& state) {
  const RobotModel model = load_robot_model(kArmar);
  RobotData data(model);
  const KinematicChain& chain = model.chain("right_arm_chair");
  forward_kinematics(model, data, some_configuration(model));
  Matrix6Xd J(6, chain.num_dofs());
  chain_jacobian(model, data, chain, J);
  const Eigen::VectorXd weights = report_ik_weights(model, chain);
  const Vector6d e = Vector6d::Constant(0.01);
  Eigen::VectorXd dq(chain.num_dofs());
  for (auto _ : state) {
    weighted_damped_pseudo_inverse(J, weights, 0.01, e, dq);
    benchmark::DoNotOptimize(dq.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(damped_pinv_step_chair_12dof)->Name("kinematics/damped_pinv_step_chair_12dof");

}  // namespace
}  // namespace tandem
