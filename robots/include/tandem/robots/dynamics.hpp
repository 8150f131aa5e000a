#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tandem/core/spatial.hpp"
#include "tandem/robots/robot_data.hpp"
#include "tandem/robots/robot_model.hpp"

namespace tandem {

/// Inverse dynamics by recursive Newton-Euler: the joint torques [N m] and forces [N]
///   tau = M(q) qdd + C(q, qd) qd + g(q)
/// that give the robot the joint accelerations qdd at (q, qd), for a base at rest at X_WB in
/// gravity g_W [m/s^2, in W]. At qd = qdd = 0 it is gravity_torques(). Runs forward_kinematics()
/// of q; sizes of q, qd, qdd and tau are model.num_dofs(). O(links), no allocation. Throws
/// InputError for a size mismatch.
void inverse_dynamics(const RobotModel& model, RobotData& data, const Eigen::Isometry3d& X_WB,
                      const Eigen::Vector3d& g_W, const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qd,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd,
                      Eigen::Ref<Eigen::VectorXd> tau);

/// The joint-torque residual of one step of a simulated or real robot: with the motors' torques
/// tau_motor over a step from (q, qd) that ended at the velocities qd_next after dt_s,
///   tau_ext = M(q) (qd_next - qd) / dt + C(q, qd) qd + g(q) - tau_motor,
/// the joint torques of the external forces on the robot (J^T F summed over them). Exact for a
/// semi-implicit Euler step (Bullet's) of a model that matches the robot. Writes tau_ext (size
/// num_dofs); uses data.tau as scratch. No allocation.
void joint_torque_residual(const RobotModel& model, RobotData& data, const Eigen::Isometry3d& X_WB,
                           const Eigen::Vector3d& g_W, const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qd,
                           const Eigen::Ref<const Eigen::VectorXd>& qd_next, double dt_s,
                           const Eigen::Ref<const Eigen::VectorXd>& tau_motor,
                           Eigen::Ref<Eigen::VectorXd> tau_ext);

/// The wrench F_W = [f; tau] (N; N m, force at the chain's tip origin, both in W) on the tip that
/// best explains the chain's joint torques tau_chain (chain order) as J_W^T F_W: the damped
/// least-squares solution F_W = (J_W J_W^T + damping^2 I)^-1 J_W tau_chain (a damped
/// pseudo-inverse of J_W^T; damping in m, 1e-3 biases F by about (damping / sigma_min)^2). A force
/// on a link proximal to the tip has no exact tip equivalent (its torques on the joints beyond
/// that link are zero): what comes out is the least-squares one. Needs forward_kinematics() of the
/// chain's path; uses data.J as scratch. No allocation.
/// The damped least-squares wrench of tip_wrench_from_joint_torques() for a given tip Jacobian
/// J_W (6 x n, in W) and joint torques tau (size n): (J_W J_W^T + damping^2 I)^-1 J_W tau. A
/// column of J_W set to zero, with its torque, leaves that joint out. No allocation.
Vector6d damped_tip_wrench(const Eigen::Ref<const Eigen::Matrix<double, 6, Eigen::Dynamic>>& J_W,
                           const Eigen::Ref<const Eigen::VectorXd>& tau, double damping);

Vector6d tip_wrench_from_joint_torques(const RobotModel& model, RobotData& data,
                                       const KinematicChain& chain, const Eigen::Isometry3d& X_WB,
                                       const Eigen::Ref<const Eigen::VectorXd>& tau_chain,
                                       double damping);

}  // namespace tandem
