#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tandem/robots/robot_data.hpp"
#include "tandem/robots/robot_model.hpp"

namespace tandem {

/// Weighted damped pseudo-inverse (R 2.2): the joint step dq minimising
///   |J dq - e|^2 + lambda^2 |dq|_W^2,   |dq|_W^2 = dq^T W dq,  W = diag(weights),
/// dq = W^-1 J^T (J W^-1 J^T + lambda^2 I)^-1 e. A large weight makes a dof move little; a
/// weight of +inf freezes it. J is m x n with m <= 6, e has size m, weights and dq size n.
/// No allocation.
void weighted_damped_pseudo_inverse(const Eigen::Ref<const Eigen::MatrixXd>& J,
                                    const Eigen::Ref<const Eigen::VectorXd>& weights,
                                    double damping, const Eigen::Ref<const Eigen::VectorXd>& e,
                                    Eigen::Ref<Eigen::VectorXd> dq);

/// Settings of solve_ik().
struct IkParams {
  int max_iterations = 500;
  double position_tolerance_m = 1e-4;
  double orientation_tolerance_rad = 1e-3;
  /// Solve for the full pose; false: position only (the orientation is free).
  bool orientation = true;
  /// lambda of the damped pseudo-inverse [dimensionless; J mixes m and rad].
  double damping = 1e-2;
  /// Largest change of one dof in one iteration [rad] or [m]; larger steps are scaled down.
  double max_step = 0.2;
  /// Per chain dof weights W (size chain.num_dofs(), > 0); empty means all ones. The report's
  /// chair-pushing chain (right_arm_chair) uses diag(100 I3, 10 I2, I7).
  Eigen::VectorXd weights;

  /// Throws InputError for non-positive tolerances or iterations, negative damping, a weight
  /// vector of the wrong size or with a weight <= 0.
  void validate(const KinematicChain& chain) const;
};

enum class IkStatus {
  kConverged,      ///< within both tolerances
  kMaxIterations,  ///< iteration budget spent; q holds the best configuration found
};

struct IkResult {
  IkStatus status = IkStatus::kMaxIterations;
  int iterations = 0;
  double position_error_m = 0.0;
  double orientation_error_rad = 0.0;
};

/// Moves the chain dofs of q (full configuration, in: start, out: solution) so that the chain
/// tip reaches X_BTarget (the target pose in the model's root frame B, like forward_kinematics;
/// a target in the world is X_WB.inverse() * X_WTarget), by iterating weighted damped
/// pseudo-inverse steps. Every iterate stays inside the joint limits: dofs at a limit whose step
/// points outwards are frozen for that step. Dofs off the chain and locked dofs are not changed.
/// The returned q is the best iterate.
IkResult solve_ik(const RobotModel& model, RobotData& data, const KinematicChain& chain,
                  const Eigen::Isometry3d& X_BTarget, const IkParams& params,
                  Eigen::Ref<Eigen::VectorXd> q);

/// The report's weights for a platform + torso + arm chain: 100 for each prismatic or platform
/// yaw dof, 10 for hip dofs, 1 for arm dofs; as diag(100 I3, 10 I2, I7) for right_arm_chair.
/// Classifies dofs by joint name prefix (`platform_`, `hip_`, other).
Eigen::VectorXd report_ik_weights(const RobotModel& model, const KinematicChain& chain);

}  // namespace tandem
