#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tandem/robots/robot_data.hpp"
#include "tandem/robots/robot_model.hpp"

namespace tandem {

/// Joint torques [N m] and forces [N] that hold the whole robot still against gravity g_W
/// [m/s^2, in W] at the configuration of the last full forward_kinematics(), for a base standing
/// at X_WB: tau = -sum_b J_b^T m_b g_B over all links b, with J_b the Jacobian (in B) of b's centre
/// of mass and g_B = R_WB^T g_W. Written into tau (size num_dofs). O(links), no allocation.
///
/// It is a robot-level term: a robot with several arm controllers adds it once to the sum of
/// their cartesian_impedance_torques().
void gravity_torques(const RobotModel& model, RobotData& data, const Eigen::Isometry3d& X_WB,
                     const Eigen::Vector3d& g_W, Eigen::Ref<Eigen::VectorXd> tau);

}  // namespace tandem
