#pragma once

#include <Eigen/Core>

#include "tandem/robots/robot_model.hpp"

namespace tandem {

/// ARMAR-III's start configuration in the Bullet tasks: the neutral one with the elbows bent
/// (-0.6 rad), the arms slightly out (shoulder2 0.3 rad), the hip pitched 0.1 rad forward, and the
/// platform at (x, y, yaw) in W [m, rad].
inline Eigen::VectorXd armar3_start_configuration(const RobotModel& model,
                                                  double platform_x_m = 0.0,
                                                  double platform_y_m = 0.0,
                                                  double platform_yaw_rad = 0.0) {
  Eigen::VectorXd q0 = model.neutral_configuration();
  q0[model.dof_index("right_elbow").value] = -0.6;
  q0[model.dof_index("left_elbow").value] = -0.6;
  q0[model.dof_index("right_shoulder2").value] = 0.3;
  q0[model.dof_index("left_shoulder2").value] = 0.3;
  q0[model.dof_index("hip_pitch").value] = 0.1;
  q0[model.dof_index("platform_x").value] = platform_x_m;
  q0[model.dof_index("platform_y").value] = platform_y_m;
  q0[model.dof_index("platform_yaw").value] = platform_yaw_rad;
  return q0;
}

}  // namespace tandem
