#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tandem/core/spatial.hpp"
#include "tandem/core/typed_index.hpp"
#include "tandem/robots/robot_data.hpp"
#include "tandem/robots/robot_model.hpp"

namespace tandem {

/// Frames: B is the model's root frame (the robot base, the URDF's root link), W the world of a
/// scene in which the base stands at X_WB. Forward kinematics and the `_B` quantities are in B and
/// do not depend on where the robot stands; the `_W` functions take X_WB. The base is at rest in
/// W (a fixed-base robot): twists in W are those of the joints only.

/// Computes the pose of every link in B for the configuration q (size model.num_dofs(), rad and
/// m) into data.R_BL / data.p_BL. No allocation. Throws InputError if q has the wrong size.
void forward_kinematics(const RobotModel& model, RobotData& data,
                        const Eigen::Ref<const Eigen::VectorXd>& q);

/// Same, but updates only chain.path_links (the tip and its ancestors); the other links keep
/// stale poses. q is the full configuration.
void forward_kinematics(const RobotModel& model, RobotData& data,
                        const Eigen::Ref<const Eigen::VectorXd>& q, const KinematicChain& chain);

/// Pose X_BL of a link in B from the last forward_kinematics().
Eigen::Isometry3d link_pose(const RobotData& data, LinkIndex link);

/// Pose X_WL = X_WB X_BL of a link in W from the last forward_kinematics().
Eigen::Isometry3d link_pose_W(const RobotData& data, const Eigen::Isometry3d& X_WB, LinkIndex link);

/// Pose X_WTcp of the chain's tip (its TCP) in W from the last forward_kinematics() of its path.
Eigen::Isometry3d tip_pose_W(const RobotData& data, const KinematicChain& chain,
                             const Eigen::Isometry3d& X_WB);

/// Twist V_WTcp_W = [v_WTcpo; w_WTcp] [m/s; rad/s] of the chain's tip in W for the joint
/// velocities qdot (size num_dofs): the motion of every dof on the tip's path, chain dofs, locked
/// dofs and dofs above the chain root alike. Needs forward_kinematics() of the chain path. No
/// allocation.
Vector6d tip_twist_W(const RobotModel& model, const RobotData& data, const KinematicChain& chain,
                     const Eigen::Isometry3d& X_WB, const Eigen::Ref<const Eigen::VectorXd>& qdot);

/// Geometric Jacobian of the origin of link `link` w.r.t. all dofs, into J_B (6 x num_dofs):
/// [v_BLo; w_BL] = J_B qdot, in B. Columns of dofs that do not move the link are zero. Needs a
/// forward_kinematics() of the link's path. No allocation.
void frame_jacobian(const RobotModel& model, const RobotData& data, LinkIndex link,
                    Eigen::Ref<Eigen::MatrixXd> J_B);

/// Geometric Jacobian of the chain's tip origin w.r.t. the chain dofs, into J_B (6 x
/// chain.num_dofs()), in B, columns in chain order. Needs forward_kinematics() of the chain path.
void chain_jacobian(const RobotModel& model, const RobotData& data, const KinematicChain& chain,
                    Eigen::Ref<Eigen::MatrixXd> J_B);

/// The same Jacobian in W: J_W = diag(R_WB, R_WB) J_B, so that [v_WTcpo; w_WTcp] = J_W qdot_chain
/// for a base at rest at X_WB.
void chain_jacobian_W(const RobotModel& model, const RobotData& data, const KinematicChain& chain,
                      const Eigen::Isometry3d& X_WB, Eigen::Ref<Eigen::MatrixXd> J_W);

/// Orientation error of R_FA with respect to R_FC, both given in one frame F, as a rotation
/// vector in F: the axis-angle vector r_F with exp([r_F]) R_FA = R_FC, |r_F| <= pi.
Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R_FA, const Eigen::Matrix3d& R_FC);

}  // namespace tandem
