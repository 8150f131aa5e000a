#include "tandem/robots/cartesian_impedance.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <string>

#include "tandem/core/format.hpp"
#include "tandem/core/input_error.hpp"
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
  if (!(joint_damping >= 0.0) || !std::isfinite(joint_damping)) {
    throw InputError("CartesianImpedanceParams: 'joint_damping' must be finite and >= 0, got " +
                     format_double(joint_damping));
  }
  if (!(nullspace_stiffness >= 0.0) || !std::isfinite(nullspace_stiffness)) {
    throw InputError(
        "CartesianImpedanceParams: 'nullspace_stiffness' must be finite and >= 0, got " +
        format_double(nullspace_stiffness));
  }
}

void cartesian_impedance_torques(const RobotModel& model, RobotData& data,
                                 const KinematicChain& chain, const Eigen::Isometry3d& X_WB,
                                 const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                 const CartesianTarget& target_W,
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
  auto J_B = data.J.leftCols(n);
  chain_jacobian(model, data, chain, J_B);

  // Everything is computed in B; the gains act in the axes of G (W or T).
  const Eigen::Matrix3d R_BW = X_WB.linear().transpose();
  const Eigen::Matrix3d R_BT = R_BW * target_W.X_WT.linear();
  const Eigen::Vector3d p_BT = R_BW * (target_W.X_WT.translation() - X_WB.translation());
  Vector6d V_B = Vector6d::Zero();
  for (int k = 0; k < n; ++k) {
    V_B += J_B.col(k) * qdot[chain.dofs[static_cast<std::size_t>(k)].value];
  }
  const auto tip = static_cast<std::size_t>(chain.tip_link.value);
  const Eigen::Vector3d dp_B = p_BT - data.p_BL[tip];
  const Eigen::Vector3d dr_B = rotation_error(data.R_BL[tip], R_BT);
  const Eigen::Vector3d dv_B = R_BW * target_W.V_WT_W.head<3>() - V_B.head<3>();
  const Eigen::Vector3d dw_B = R_BW * target_W.V_WT_W.tail<3>() - V_B.tail<3>();

  const Eigen::Matrix3d& R_BG = params.frame == ImpedanceFrame::kWorld ? R_BW : R_BT;
  const Eigen::Matrix3d R_GB = R_BG.transpose();
  Vector6d F_B;
  F_B.head<3>() = R_BG * (params.stiffness_n_per_m.cwiseProduct(R_GB * dp_B) +
                          params.damping_ns_per_m.cwiseProduct(R_GB * dv_B)) +
                  R_BW * target_W.F_W.head<3>();
  F_B.tail<3>() = R_BG * (params.stiffness_nm_per_rad.cwiseProduct(R_GB * dr_B) +
                          params.damping_nms_per_rad.cwiseProduct(R_GB * dw_B)) +
                  R_BW * target_W.F_W.tail<3>();

  tau.setZero();
  for (int k = 0; k < n; ++k) {
    const int dof = chain.dofs[static_cast<std::size_t>(k)].value;
    tau[dof] = J_B.col(k).dot(F_B) - params.joint_damping * qdot[dof];
  }
  if (params.nullspace_stiffness > 0.0) {
    if (params.q_nullspace.size() != n) {
      throw InputError("cartesian_impedance_torques: chain '" + chain.name + "' has " +
                       std::to_string(n) + " dofs, got a null-space posture of size " +
                       std::to_string(params.q_nullspace.size()));
    }
    // tau_0 = k_n (q_ref - q); N^T tau_0 = tau_0 - J^T y with (J J^T + l^2 I) y = J tau_0.
    Matrix6d A = kNullspaceDamping * kNullspaceDamping * Matrix6d::Identity();
    Vector6d J_tau0 = Vector6d::Zero();
    for (int k = 0; k < n; ++k) {
      const int dof = chain.dofs[static_cast<std::size_t>(k)].value;
      const double tau0 = params.nullspace_stiffness * (params.q_nullspace[k] - q[dof]);
      A.noalias() += J_B.col(k) * J_B.col(k).transpose();
      J_tau0 += J_B.col(k) * tau0;
    }
    const Vector6d y = A.ldlt().solve(J_tau0);
    for (int k = 0; k < n; ++k) {
      const int dof = chain.dofs[static_cast<std::size_t>(k)].value;
      const double tau0 = params.nullspace_stiffness * (params.q_nullspace[k] - q[dof]);
      tau[dof] += tau0 - J_B.col(k).dot(y);
    }
  }
}

}  // namespace tandem
