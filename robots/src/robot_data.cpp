#include "tandem/robots/robot_data.hpp"

namespace tandem {

RobotData::RobotData(const RobotModel& model)
    : R_BL(static_cast<std::size_t>(model.num_links()), Eigen::Matrix3d::Identity()),
      p_BL(static_cast<std::size_t>(model.num_links()), Eigen::Vector3d::Zero()),
      subtree_mass_kg(static_cast<std::size_t>(model.num_links()), 0.0),
      subtree_moment_B(static_cast<std::size_t>(model.num_links()), Eigen::Vector3d::Zero()),
      w_B(static_cast<std::size_t>(model.num_links()), Eigen::Vector3d::Zero()),
      dw_B(static_cast<std::size_t>(model.num_links()), Eigen::Vector3d::Zero()),
      dv_B(static_cast<std::size_t>(model.num_links()), Eigen::Vector3d::Zero()),
      f_B(static_cast<std::size_t>(model.num_links()), Eigen::Vector3d::Zero()),
      n_B(static_cast<std::size_t>(model.num_links()), Eigen::Vector3d::Zero()),
      J(Matrix6Xd::Zero(6, model.num_dofs())),
      tau(Eigen::VectorXd::Zero(model.num_dofs())) {}

}  // namespace tandem
