#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tandem/core/spatial.hpp"
#include "tandem/robots/robot_data.hpp"
#include "tandem/robots/robot_model.hpp"

namespace tandem {

/// Axes in which the per-axis stiffness and damping act.
enum class ImpedanceFrame {
  kWorld,   ///< the axes of the world W
  kTarget,  ///< the axes of the desired TCP frame T
};

/// Cartesian impedance of a chain's tip: a spring-damper per translational and rotational axis.
/// Gravity is not part of it: gravity_torques() is a robot-level term, added once per robot by
/// whoever sums the torques of its arms.
struct CartesianImpedanceParams {
  Eigen::Vector3d stiffness_n_per_m = Eigen::Vector3d::Constant(1000.0);
  Eigen::Vector3d stiffness_nm_per_rad = Eigen::Vector3d::Constant(100.0);
  Eigen::Vector3d damping_ns_per_m = Eigen::Vector3d::Constant(60.0);
  Eigen::Vector3d damping_nms_per_rad = Eigen::Vector3d::Constant(6.0);
  /// Joint-space viscous damping on the chain dofs [N m s/rad] (or [N s/m]); steadies the null
  /// space of a redundant chain.
  double joint_damping = 0.0;
  ImpedanceFrame frame = ImpedanceFrame::kWorld;
  /// Null-space posture stiffness [N m/rad] (or [N/m]) per chain dof, towards `q_nullspace`; 0:
  /// none. A redundant arm's elbow otherwise drifts wherever the task's forces push it, into its
  /// joint limits.
  double nullspace_stiffness = 0.0;
  /// The posture the null-space term pulls towards, one entry per chain dof in chain order (size
  /// chain.num_dofs() when nullspace_stiffness > 0).
  Eigen::VectorXd q_nullspace;

  /// Throws InputError if a stiffness or damping is negative or not finite.
  void validate() const;
};

/// Desired state of the tip, in the world W.
struct CartesianTarget {
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();  ///< desired TCP pose T in W
  Vector6d V_WT_W = Vector6d::Zero();  ///< desired twist [m/s; rad/s] of T, in W
  Vector6d F_W = Vector6d::Zero();     ///< feed-forward wrench on the environment [N; N m] in W
};

/// Joint torques of the impedance law for the configuration q and velocities qdot (full robot,
/// size num_dofs) of a robot whose base B stands at X_WB in W:
///   F = K_p (p_T - p) + D_p (v_T - v) + F_ff,   M = K_r r(R, R_T) + D_r (w_T - w) + M_ff,
///   tau = J^T [F; M] - joint_damping qdot_chain + N^T k_n (q_nullspace - q_chain),
/// with p, R the TCP pose in W, J the chain Jacobian in W, [v; w] = J qdot_chain the TCP twist of
/// the chain dofs (the other dofs are taken at rest), r the rotation error vector
/// (rotation_error). K and D are diagonal in the axes of `params.frame`: W or the target frame T.
/// N^T = I - J^T (J J^T + l^2 I)^-1 J projects the posture torque into the chain's null space
/// (l = kNullspaceDamping, a damped pseudo-inverse so that it stays bounded at singularities): it
/// moves the elbow without a wrench at the TCP.
/// The impedance part only: no gravity (see gravity_torques()). Dofs off the chain get 0. Runs the
/// full forward_kinematics() itself, so gravity_torques() may follow without another. No
/// allocation. Writes tau (size num_dofs).
///
/// For two arms of one robot: one call per arm, then tau = tau_right + tau_left +
/// gravity_torques(model, data, X_WB, g_W) once.
/// The damping l of the null-space projection's pseudo-inverse (units of J: m and 1).
inline constexpr double kNullspaceDamping = 0.01;

void cartesian_impedance_torques(const RobotModel& model, RobotData& data,
                                 const KinematicChain& chain, const Eigen::Isometry3d& X_WB,
                                 const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                 const CartesianTarget& target_W,
                                 const CartesianImpedanceParams& params,
                                 Eigen::Ref<Eigen::VectorXd> tau);

}  // namespace tandem
