#include "tandem/robots/cartesian_impedance.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "input_error_message.hpp"
#include "tandem/robots/gravity.hpp"
#include "tandem/robots/kinematics.hpp"

namespace tandem {
namespace {

const std::filesystem::path kSource = TANDEM_SOURCE_DIR;
constexpr double kPi = std::numbers::pi;
constexpr double kL1 = 0.5;  // [m] base joint to elbow joint
constexpr double kL2 = 0.4;  // [m] elbow joint to TCP

// A planar 2-link arm: two revolute joints about z of B, links along x (kL1, kL2), the TCP at
// the end.
RobotModel planar_two_link() {
  const std::string urdf = R"(<robot name="planar">
  <link name="base"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="upper"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="fore"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tcp"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/></joint>
  <joint name="tcp_fixed" type="fixed"><parent link="fore"/><child link="tcp"/>
    <origin xyz="0.4 0 0"/></joint>
</robot>
)";
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("tandem_planar_" + std::to_string(::getpid()) + ".urdf");
  std::ofstream(path) << urdf;
  const UrdfModel model = load_urdf(path);
  std::filesystem::remove(path);
  return RobotModel(model, {{"arm", "base", "tcp", {}, "test"}});
}

Eigen::Isometry3d rz(double angle_rad, const Eigen::Vector3d& p_m) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitZ()).matrix();
  X.translation() = p_m;
  return X;
}

// tau = J^T (K e + D e_dot + F_ff) - c qdot for the planar arm, written out by hand in W. The
// base stands at X_WB = Trans(t) Rz(psi), so the links point at a1 = psi + q1 and a12 = a1 + q2:
//   p = t + [l1 cos a1 + l2 cos a12, l1 sin a1 + l2 sin a12, 0],   R_WTcp = Rz(a12),
//   J_v = [-(l1 sin a1 + l2 sin a12)  -l2 sin a12;  l1 cos a1 + l2 cos a12  l2 cos a12;  0  0],
//   J_w = [0 0; 0 0; 1 1].
// Only F_x, F_y and M_z reach the joints. The target frame T is Rz(90 deg) in W: its x axis is
// W's y and its y axis W's -x, so diagonal gains (kx, ky, kz) in T act as (ky, kx, kz) in W.
struct PlanarCase {
  double psi = 0.5;  // 28.6 deg, so B's axes are not W's
  Eigen::Vector3d t = Eigen::Vector3d(0.3, -0.2, 0.1);
  double q1 = 0.4;
  double q2 = 0.6;  // a12 = 1.5 rad, 4 deg short of the target's 90 deg
  double qd1 = 0.3;
  double qd2 = -0.5;
  Eigen::Vector3d p_WT = Eigen::Vector3d(0.3 + 0.1, -0.2 + 0.75, 0.1);
  double theta_T = kPi / 2;
  Vector6d V_WT_W = (Vector6d() << 0.05, -0.02, 0.0, 0.0, 0.0, 0.1).finished();
  Vector6d F_ff = (Vector6d() << 2.0, -1.0, 0.0, 0.0, 0.0, 0.5).finished();
  CartesianImpedanceParams params;

  PlanarCase() {
    params.stiffness_n_per_m = Eigen::Vector3d(300.0, 900.0, 500.0);
    params.stiffness_nm_per_rad = Eigen::Vector3d(20.0, 30.0, 40.0);
    params.damping_ns_per_m = Eigen::Vector3d(20.0, 50.0, 30.0);
    params.damping_nms_per_rad = Eigen::Vector3d(1.0, 2.0, 3.0);
    params.joint_damping = 0.7;
  }

  Eigen::Vector2d closed_form(ImpedanceFrame frame) const {
    const double a1 = psi + q1;
    const double a12 = psi + q1 + q2;
    const double px = t.x() + kL1 * std::cos(a1) + kL2 * std::cos(a12);
    const double py = t.y() + kL1 * std::sin(a1) + kL2 * std::sin(a12);
    const double j11 = -(kL1 * std::sin(a1) + kL2 * std::sin(a12));
    const double j12 = -kL2 * std::sin(a12);
    const double j21 = kL1 * std::cos(a1) + kL2 * std::cos(a12);
    const double j22 = kL2 * std::cos(a12);
    const double vx = j11 * qd1 + j12 * qd2;
    const double vy = j21 * qd1 + j22 * qd2;
    const double wz = qd1 + qd2;
    const bool world = frame == ImpedanceFrame::kWorld;
    const Eigen::Vector3d& k = params.stiffness_n_per_m;
    const Eigen::Vector3d& d = params.damping_ns_per_m;
    const double kx = world ? k.x() : k.y();
    const double ky = world ? k.y() : k.x();
    const double dx = world ? d.x() : d.y();
    const double dy = world ? d.y() : d.x();
    const double fx = kx * (p_WT.x() - px) + dx * (V_WT_W[0] - vx) + F_ff[0];
    const double fy = ky * (p_WT.y() - py) + dy * (V_WT_W[1] - vy) + F_ff[1];
    const double mz = params.stiffness_nm_per_rad.z() * (theta_T - a12) +
                      params.damping_nms_per_rad.z() * (V_WT_W[5] - wz) + F_ff[5];
    return {j11 * fx + j21 * fy + mz - params.joint_damping * qd1,
            j12 * fx + j22 * fy + mz - params.joint_damping * qd2};
  }

  Eigen::Vector2d library(ImpedanceFrame frame) const {
    const RobotModel model = planar_two_link();
    RobotData data(model);
    CartesianTarget target;
    target.X_WT = rz(theta_T, p_WT);
    target.V_WT_W = V_WT_W;
    target.F_W = F_ff;
    CartesianImpedanceParams p = params;
    p.frame = frame;
    Eigen::VectorXd tau(2);
    cartesian_impedance_torques(model, data, model.chain("arm"), rz(psi, t),
                                Eigen::Vector2d(q1, q2), Eigen::Vector2d(qd1, qd2), target, p, tau);
    return tau;
  }
};

TEST(CartesianImpedance, PlanarArmEqualsClosedFormInBothFrames) {
  const PlanarCase c;
  const Eigen::Vector2d world = c.library(ImpedanceFrame::kWorld);
  const Eigen::Vector2d target = c.library(ImpedanceFrame::kTarget);
  // The same ~60 operations in another order on values below 50 (N, m, N m): round-off is a few
  // ulps of 50, ~1e-14 N m; 1e-12 leaves margin, while a sign, a swapped axis or a missing R_WB
  // (gains in B's axes: psi = 0.5 rad) changes the torques by more than 0.1 N m.
  EXPECT_LT((world - c.closed_form(ImpedanceFrame::kWorld)).cwiseAbs().maxCoeff(), 1e-12)
      << world.transpose() << " vs " << c.closed_form(ImpedanceFrame::kWorld).transpose();
  EXPECT_LT((target - c.closed_form(ImpedanceFrame::kTarget)).cwiseAbs().maxCoeff(), 1e-12)
      << target.transpose() << " vs " << c.closed_form(ImpedanceFrame::kTarget).transpose();
  // The two frames really differ here: (kx, ky) = (300, 900) swap under the 90 deg turn.
  EXPECT_GT((world - target).cwiseAbs().maxCoeff(), 1.0);
}

TEST(CartesianImpedance, ZeroAtRestOnTheTargetAndOnlyOnChainDofs) {
  const RobotModel model = load_robot_model(kSource / "robots/armar3/armar3.urdf");
  RobotData data(model);
  const KinematicChain& chain = model.chain("right_arm");
  const Eigen::Isometry3d X_WB = rz(kPi / 2, Eigen::Vector3d(2.0, 1.0, 0.0));
  Eigen::VectorXd q = model.neutral_configuration();
  q[model.dof_index("right_elbow").value] = -0.6;
  const Eigen::VectorXd qdot = Eigen::VectorXd::Zero(model.num_dofs());
  forward_kinematics(model, data, q);
  CartesianTarget target;
  target.X_WT = tip_pose_W(data, chain, X_WB);
  Eigen::VectorXd tau(model.num_dofs());
  cartesian_impedance_torques(model, data, chain, X_WB, q, qdot, target, {}, tau);
  // On the target and at rest the spring is at its rest length: rounding-level torques only
  // (the pose goes through X_WB and back, ~1e-16 m, times 1000 N/m and a 1 m lever).
  EXPECT_LT(tau.cwiseAbs().maxCoeff(), 1e-10);
  // 1 cm off along W's x: torques on the arm's dofs only.
  target.X_WT.translation().x() += 0.01;
  cartesian_impedance_torques(model, data, chain, X_WB, q, qdot, target, {}, tau);
  for (int k = 0; k < model.num_dofs(); ++k) {
    const bool on_chain =
        std::find(chain.dofs.begin(), chain.dofs.end(), DofIndex(k)) != chain.dofs.end();
    if (!on_chain) {
      EXPECT_EQ(tau[k], 0.0) << model.dof(DofIndex(k)).joint_name;
    }
  }
  EXPECT_GT(tau.cwiseAbs().maxCoeff(), 1.0);
}

// Two arms of ARMAR-III, each with its own impedance call, plus the robot's gravity once: the
// same torques as the whole robot written out in one expression, tau = sum over both arms of
// S_arm^T J_W^T F_W + g(q), with J_W the TCP frame Jacobians (all dofs) rotated into W, S_arm
// the selection of that arm's chain dofs and F_W each arm's wrench computed here.
TEST(CartesianImpedance, TwoArmsPlusOneGravityTermEqualWholeRobot) {
  const RobotModel model = load_robot_model(kSource / "robots/armar3/armar3.urdf");
  RobotData data(model);
  const Eigen::Isometry3d X_WB = rz(-kPi / 2, Eigen::Vector3d(-1.0, 3.0, 0.2));
  const Eigen::Vector3d g_W(0.0, 0.0, -9.81);
  Eigen::VectorXd q = model.neutral_configuration();
  Eigen::VectorXd qdot = Eigen::VectorXd::Zero(model.num_dofs());
  for (int k = 0; k < model.num_dofs(); ++k) {
    q[k] =
        std::clamp(0.3 * std::sin(1.7 * k + 0.2), model.lower_limits()[k], model.upper_limits()[k]);
    qdot[k] = 0.2 * std::cos(0.9 * k);
  }
  CartesianImpedanceParams params;
  params.stiffness_n_per_m = Eigen::Vector3d(500.0, 700.0, 900.0);
  params.joint_damping = 0.3;
  const KinematicChain* arms[2] = {&model.chain("right_arm"), &model.chain("left_arm")};
  const Eigen::Vector3d offsets_W[2] = {Eigen::Vector3d(0.03, -0.02, 0.05),
                                        Eigen::Vector3d(-0.01, 0.04, -0.02)};

  Eigen::VectorXd tau_sum = Eigen::VectorXd::Zero(model.num_dofs());
  Eigen::VectorXd tau_whole = Eigen::VectorXd::Zero(model.num_dofs());
  Eigen::VectorXd tau(model.num_dofs());
  Eigen::MatrixXd J_B(6, model.num_dofs());
  for (int a = 0; a < 2; ++a) {
    const KinematicChain& chain = *arms[a];
    forward_kinematics(model, data, q);
    CartesianTarget target;
    target.X_WT = tip_pose_W(data, chain, X_WB);
    target.X_WT.translation() += offsets_W[a];
    target.X_WT.linear() =
        Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()).matrix() * target.X_WT.linear();
    cartesian_impedance_torques(model, data, chain, X_WB, q, qdot, target, params, tau);
    tau_sum += tau;

    frame_jacobian(model, data, chain.tip_link, J_B);
    Eigen::MatrixXd J_W(6, model.num_dofs());
    J_W.topRows<3>() = X_WB.linear() * J_B.topRows<3>();
    J_W.bottomRows<3>() = X_WB.linear() * J_B.bottomRows<3>();
    Eigen::VectorXd qdot_chain = Eigen::VectorXd::Zero(model.num_dofs());
    for (const DofIndex d : chain.dofs) {
      qdot_chain[d.value] = qdot[d.value];
    }
    const Vector6d V_W = J_W * qdot_chain;
    const Eigen::Isometry3d X_WTcp = tip_pose_W(data, chain, X_WB);
    Vector6d F_W;
    F_W.head<3>() =
        params.stiffness_n_per_m.cwiseProduct(target.X_WT.translation() - X_WTcp.translation()) -
        params.damping_ns_per_m.cwiseProduct(V_W.head<3>());
    F_W.tail<3>() = params.stiffness_nm_per_rad.cwiseProduct(
                        rotation_error(X_WTcp.linear(), target.X_WT.linear())) -
                    params.damping_nms_per_rad.cwiseProduct(V_W.tail<3>());
    const Eigen::VectorXd tau_arm = J_W.transpose() * F_W;
    for (const DofIndex d : chain.dofs) {
      tau_whole[d.value] += tau_arm[d.value] - params.joint_damping * qdot[d.value];
    }
  }
  forward_kinematics(model, data, q);
  Eigen::VectorXd tau_gravity(model.num_dofs());
  gravity_torques(model, data, X_WB, g_W, tau_gravity);
  tau_sum += tau_gravity;
  tau_whole += tau_gravity;
  // Same products in another order: torques up to ~100 N m (platform and hip hold the robot)
  // agree to round-off, ~1e-13; 1e-10 leaves margin. A gravity term counted in each arm call
  // would add g(q) on the arm dofs once more (several N m).
  EXPECT_LT((tau_sum - tau_whole).cwiseAbs().maxCoeff(), 1e-10);
  double arm_gravity = 0.0;
  for (const KinematicChain* chain : arms) {
    for (const DofIndex d : chain->dofs) {
      arm_gravity = std::max(arm_gravity, std::abs(tau_gravity[d.value]));
    }
  }
  EXPECT_GT(arm_gravity, 1.0);
}

// The null-space posture term of a redundant arm (ARMAR-III's 7-dof right arm): with the TCP on
// its target, k_n (q_ref - q) projected by N^T = I - J^T (J J^T + l^2 I)^-1 J. It must equal the
// exact null-space projection of k_n (q_ref - q), pull the joints towards q_ref and exert no
// wrench at the TCP: J tau = l^2 (J J^T + l^2 I)^-1 J tau_0, at most (l / sigma_min)^2 of J tau_0;
// sigma_min of this J is above 0.1 (checked at 0.05), so (0.01 / 0.1)^2 = 1 %, and 2 % leaves
// margin. Without the term the torques are the plain law's.
TEST(CartesianImpedance, NullSpacePostureMovesNoTcpWrench) {
  const RobotModel model = load_robot_model(kSource / "robots/armar3/armar3.urdf");
  RobotData data(model);
  const KinematicChain& chain = model.chain("right_arm");
  const int n = chain.num_dofs();
  ASSERT_GT(n, 6);
  const Eigen::Isometry3d X_WB = rz(0.4, Eigen::Vector3d(0.5, -1.0, 0.0));
  Eigen::VectorXd q = model.neutral_configuration();
  Eigen::VectorXd q_ref(n);
  for (int k = 0; k < n; ++k) {
    const int dof = chain.dofs[static_cast<std::size_t>(k)].value;
    q[dof] = std::clamp(0.4 * std::sin(1.3 * k + 0.5), model.lower_limits()[dof],
                        model.upper_limits()[dof]);
    q_ref[k] = q[dof] + 0.3 * std::cos(2.1 * k);
  }
  q[model.dof_index("right_elbow").value] = -0.8;
  const Eigen::VectorXd qdot = Eigen::VectorXd::Zero(model.num_dofs());
  forward_kinematics(model, data, q);
  CartesianTarget target;
  target.X_WT = tip_pose_W(data, chain, X_WB);
  CartesianImpedanceParams params;
  Eigen::VectorXd plain(model.num_dofs());
  cartesian_impedance_torques(model, data, chain, X_WB, q, qdot, target, params, plain);
  params.nullspace_stiffness = 20.0;
  params.q_nullspace = q_ref;
  Eigen::VectorXd tau(model.num_dofs());
  cartesian_impedance_torques(model, data, chain, X_WB, q, qdot, target, params, tau);
  forward_kinematics(model, data, q);
  Eigen::MatrixXd J(6, n);
  chain_jacobian(model, data, chain, J);
  Eigen::VectorXd tau_chain(n);
  Eigen::VectorXd tau0(n);
  for (int k = 0; k < n; ++k) {
    const int dof = chain.dofs[static_cast<std::size_t>(k)].value;
    tau_chain[k] = tau[dof] - plain[dof];
    tau0[k] = params.nullspace_stiffness * (q_ref[k] - q[dof]);
  }
  // The exact projection onto J's null space, from the SVD: V_0 V_0^T tau_0 (V_0 the right
  // singular vectors past the 6th); the damped one differs from it by the same (l / sigma)^2.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
  EXPECT_GT(svd.singularValues().minCoeff(), 0.05);
  const Eigen::MatrixXd V0 = svd.matrixV().rightCols(n - 6);
  const Eigen::VectorXd exact = V0 * (V0.transpose() * tau0);
  EXPECT_LE((J * tau_chain).norm(), 0.02 * (J * tau0).norm())
      << (J * tau_chain).transpose() << " against " << (J * tau0).transpose();
  EXPECT_LE((tau_chain - exact).norm(), 0.02 * tau0.norm())
      << tau_chain.transpose() << " against " << exact.transpose();
  // Towards q_ref: tau . tau_0 = |V_0^T tau_0|^2 > 0.
  EXPECT_GT(exact.norm(), 0.1);
  EXPECT_GT(tau_chain.dot(tau0), 0.9 * exact.squaredNorm());

  params.nullspace_stiffness = 0.0;
  cartesian_impedance_torques(model, data, chain, X_WB, q, qdot, target, params, tau);
  EXPECT_EQ(tau, plain);
  params.nullspace_stiffness = 1.0;
  params.q_nullspace = Eigen::VectorXd::Zero(3);
  EXPECT_EQ(test::message_of([&] {
              cartesian_impedance_torques(model, data, chain, X_WB, q, qdot, target, params, tau);
            }),
            "cartesian_impedance_torques: chain 'right_arm' has " + std::to_string(n) +
                " dofs, got a null-space posture of size 3");
  params.nullspace_stiffness = -1.0;
  EXPECT_EQ(test::message_of([&] { params.validate(); }),
            "CartesianImpedanceParams: 'nullspace_stiffness' must be finite and >= 0, got -1");
}

TEST(CartesianImpedance, ParameterErrors) {
  CartesianImpedanceParams params;
  params.damping_ns_per_m.y() = -1.0;
  EXPECT_EQ(test::message_of([&] { params.validate(); }),
            "CartesianImpedanceParams: 'damping_ns_per_m' must be finite and >= 0 on every axis");
  params = {};
  params.joint_damping = -0.5;
  EXPECT_EQ(test::message_of([&] { params.validate(); }),
            "CartesianImpedanceParams: 'joint_damping' must be finite and >= 0, got -0.5");
}

}  // namespace
}  // namespace tandem
