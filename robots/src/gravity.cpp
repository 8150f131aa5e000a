#include "tandem/robots/gravity.hpp"

#include <string>

#include "tandem/core/input_error.hpp"

namespace tandem {

void gravity_torques(const RobotModel& model, RobotData& data, const Eigen::Vector3d& g_W,
                     Eigen::Ref<Eigen::VectorXd> tau) {
  if (tau.size() != model.num_dofs()) {
    throw InputError("gravity_torques: robot '" + model.name() + "' has " +
                     std::to_string(model.num_dofs()) + " dofs, got a torque vector of size " +
                     std::to_string(tau.size()));
  }
  const int n = model.num_links();
  for (int l = 0; l < n; ++l) {
    const RobotLink& link = model.links()[static_cast<std::size_t>(l)];
    const auto i = static_cast<std::size_t>(l);
    data.subtree_mass_kg[i] = link.mass_kg;
    data.subtree_moment_W[i].noalias() =
        link.mass_kg * (data.p_WL[i] + data.R_WL[i] * link.p_LCom_L);
  }
  // Children have larger indices than their parents: accumulate leaves first.
  for (int l = n - 1; l > 0; --l) {
    const RobotLink& link = model.links()[static_cast<std::size_t>(l)];
    const auto i = static_cast<std::size_t>(l);
    const auto p = static_cast<std::size_t>(link.parent);
    data.subtree_mass_kg[p] += data.subtree_mass_kg[i];
    data.subtree_moment_W[p] += data.subtree_moment_W[i];
    if (link.dof < 0) {
      continue;
    }
    const Eigen::Vector3d a_W = data.R_WL[i] * link.axis_L;
    if (link.joint_type == JointType::kRevolute) {
      // Moment of the subtree's weight about the joint origin.
      const Eigen::Vector3d r_m = data.subtree_moment_W[i] - data.subtree_mass_kg[i] * data.p_WL[i];
      tau[link.dof] = -a_W.dot(r_m.cross(g_W));
    } else {
      tau[link.dof] = -data.subtree_mass_kg[i] * a_W.dot(g_W);
    }
  }
}

}  // namespace tandem
