#include "tandem/robots/gravity.hpp"

#include <string>

#include "tandem/core/input_error.hpp"

namespace tandem {

void gravity_torques(const RobotModel& model, RobotData& data, const Eigen::Isometry3d& X_WB,
                     const Eigen::Vector3d& g_W, Eigen::Ref<Eigen::VectorXd> tau) {
  if (tau.size() != model.num_dofs()) {
    throw InputError("gravity_torques: robot '" + model.name() + "' has " +
                     std::to_string(model.num_dofs()) + " dofs, got a torque vector of size " +
                     std::to_string(tau.size()));
  }
  const Eigen::Vector3d g_B = X_WB.linear().transpose() * g_W;
  const int n = model.num_links();
  for (int l = 0; l < n; ++l) {
    const RobotLink& link = model.links()[static_cast<std::size_t>(l)];
    const auto i = static_cast<std::size_t>(l);
    data.subtree_mass_kg[i] = link.mass_kg;
    data.subtree_moment_B[i].noalias() =
        link.mass_kg * (data.p_BL[i] + data.R_BL[i] * link.p_LCom_L);
  }
  // Children have larger indices than their parents: accumulate leaves first.
  for (int l = n - 1; l > 0; --l) {
    const RobotLink& link = model.links()[static_cast<std::size_t>(l)];
    const auto i = static_cast<std::size_t>(l);
    const auto p = static_cast<std::size_t>(link.parent.value);
    data.subtree_mass_kg[p] += data.subtree_mass_kg[i];
    data.subtree_moment_B[p] += data.subtree_moment_B[i];
    if (!link.dof.valid()) {
      continue;
    }
    const Eigen::Vector3d a_B = data.R_BL[i] * link.axis_L;
    if (link.joint_type == JointType::kRevolute) {
      // Moment of the subtree's weight about the joint origin.
      const Eigen::Vector3d r_m = data.subtree_moment_B[i] - data.subtree_mass_kg[i] * data.p_BL[i];
      tau[link.dof.value] = -a_B.dot(r_m.cross(g_B));
    } else {
      tau[link.dof.value] = -data.subtree_mass_kg[i] * a_B.dot(g_B);
    }
  }
}

}  // namespace tandem
