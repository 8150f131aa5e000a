#pragma once

#include <Eigen/Core>
#include <vector>

#include "tandem/core/spatial.hpp"
#include "tandem/robots/robot_model.hpp"

namespace tandem {

/// 6 x n Jacobian: rows 0-2 linear velocity of a point, rows 3-5 angular velocity; the frame in
/// which both are expressed is in the name of the function that fills it (B or W).
using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// Mutable scratch of the kinematic algorithms for one RobotModel (Pinocchio's Data). Sized once
/// at construction; the algorithms then run without heap allocation.
///
/// Everything here is in the model's root frame B (the robot base, the URDF's root link). Where
/// the robot stands in the world W is not part of the model: functions that need W take the base
/// pose X_WB.
struct RobotData {
  explicit RobotData(const RobotModel& model);

  /// Per link L: the orientation R_BL and origin p_BL [m] of L in B, written by
  /// forward_kinematics() (indexed by LinkIndex::value).
  std::vector<Eigen::Matrix3d> R_BL;
  std::vector<Eigen::Vector3d> p_BL;
  /// Per link: mass [kg] and first mass moment sum(m p_BCom) [kg m] in B of the subtree it roots.
  std::vector<double> subtree_mass_kg;
  std::vector<Eigen::Vector3d> subtree_moment_B;
  /// Per link, scratch of inverse_dynamics() (in B): angular velocity and acceleration, the
  /// acceleration of the link origin, and the force and moment (about the origin) it carries.
  std::vector<Eigen::Vector3d> w_B;
  std::vector<Eigen::Vector3d> dw_B;
  std::vector<Eigen::Vector3d> dv_B;
  std::vector<Eigen::Vector3d> f_B;
  std::vector<Eigen::Vector3d> n_B;
  /// Chain Jacobian scratch (6 x num_dofs of the model; chains use the leading columns).
  Matrix6Xd J;
  /// Joint-space scratch of size num_dofs.
  Eigen::VectorXd tau;
};

}  // namespace tandem
