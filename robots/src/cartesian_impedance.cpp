#include "tandem/robots/cartesian_impedance.hpp"

#include <string>

#include "tandem/core/input_error.hpp"
#include "tandem/robots/gravity.hpp"
#include "tandem/robots/kinematics.hpp"

namespace tandem {
namespace {

void check_gains(const Eigen::Vector3d& gains, const char* name) {
  if (!gains.allFinite() || (gains.array() < 0.0).any()) {
    throw InputError(std::string("CartesianImpedanceParams: '") + name +
                     "' must be finite and >= 0 on every axis");
  }
}

}  // namespace

void CartesianImpedanceParams::validate() const {
  check_gains(stiffness_n_per_m, "stiffness_n_per_m");
  check_gains(stiffness_nm_per_rad, "stiffness_nm_per_rad");
  check_gains(damping_ns_per_m, "damping_ns_per_m");
  check_gains(damping_nms_per_rad, "damping_nms_per_rad");
  if (!(joint_damping >= 0.0) || !gravity_W_m_per_s2.allFinite()) {
    throw InputError(
        "CartesianImpedanceParams: 'joint_damping' must be >= 0 and gravity finite, got " +
        std::to_string(joint_damping));
  }
}

void cartesian_impedance_torques(const RobotModel& model, RobotData& data,
                                 const KinematicChain& chain,
                                 const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                 const CartesianTarget& target,
                                 const CartesianImpedanceParams& params,
                                 Eigen::Ref<Eigen::VectorXd> tau) {
  if (qdot.size() != model.num_dofs() || tau.size() != model.num_dofs()) {
    throw InputError("cartesian_impedance_torques: robot '" + model.name() + "' has " +
                     std::to_string(model.num_dofs()) + " dofs, got qdot of size " +
                     std::to_string(qdot.size()) + " and tau of size " +
                     std::to_string(tau.size()));
  }
  forward_kinematics(model, data, q);
  const int n = chain.num_dofs();
  auto J = data.J.leftCols(n);
  chain_jacobian(model, data, chain, J);

  Vector6d V_W = Vector6d::Zero();
  for (int k = 0; k < n; ++k) {
    V_W += J.col(k) * qdot[chain.dofs[static_cast<std::size_t>(k)]];
  }
  const auto tip = static_cast<std::size_t>(chain.tip_link);
  const Eigen::Vector3d dp_W = target.X_WT.translation() - data.p_WL[tip];
  const Eigen::Vector3d dr_W = rotation_error_W(data.R_WL[tip], target.X_WT.linear());
  const Vector6d dV_W = target.V_WT - V_W;

  Vector6d F_W = target.F_W;
  if (params.frame == ImpedanceFrame::kWorld) {
    F_W.head<3>() += params.stiffness_n_per_m.cwiseProduct(dp_W) +
                     params.damping_ns_per_m.cwiseProduct(dV_W.head<3>());
    F_W.tail<3>() += params.stiffness_nm_per_rad.cwiseProduct(dr_W) +
                     params.damping_nms_per_rad.cwiseProduct(dV_W.tail<3>());
  } else {
    const Eigen::Matrix3d R_WT = target.X_WT.linear();
    const Eigen::Matrix3d R_TW = R_WT.transpose();
    F_W.head<3>() += R_WT * (params.stiffness_n_per_m.cwiseProduct(R_TW * dp_W) +
                             params.damping_ns_per_m.cwiseProduct(R_TW * dV_W.head<3>()));
    F_W.tail<3>() += R_WT * (params.stiffness_nm_per_rad.cwiseProduct(R_TW * dr_W) +
                             params.damping_nms_per_rad.cwiseProduct(R_TW * dV_W.tail<3>()));
  }

  if (params.gravity_compensation) {
    gravity_torques(model, data, params.gravity_W_m_per_s2, tau);
  } else {
    tau.setZero();
  }
  for (int k = 0; k < n; ++k) {
    const int dof = chain.dofs[static_cast<std::size_t>(k)];
    tau[dof] += J.col(k).dot(F_W) - params.joint_damping * qdot[dof];
  }
}

}  // namespace tandem
