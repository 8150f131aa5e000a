#include "tandem/robots/dynamics.hpp"

#include <Eigen/Cholesky>
#include <string>

#include "tandem/core/input_error.hpp"
#include "tandem/robots/kinematics.hpp"

namespace tandem {

namespace {

void require_size(const RobotModel& model, Eigen::Index size, const char* what) {
  if (size != model.num_dofs()) {
    throw InputError(std::string("inverse_dynamics: robot '") + model.name() + "' has " +
                     std::to_string(model.num_dofs()) + " dofs, got " + what + " of size " +
                     std::to_string(size));
  }
}

}  // namespace

void inverse_dynamics(const RobotModel& model, RobotData& data, const Eigen::Isometry3d& X_WB,
                      const Eigen::Vector3d& g_W, const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qd,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd,
                      Eigen::Ref<Eigen::VectorXd> tau) {
  require_size(model, qd.size(), "qd");
  require_size(model, qdd.size(), "qdd");
  require_size(model, tau.size(), "tau");
  forward_kinematics(model, data, q);
  const int n = model.num_links();
  // Forward: angular velocity and acceleration of each link and the acceleration of its origin,
  // all in B; the base accelerates up at -g (gravity as a base acceleration).
  data.w_B[0].setZero();
  data.dw_B[0].setZero();
  data.dv_B[0] = -(X_WB.linear().transpose() * g_W);
  for (int l = 1; l < n; ++l) {
    const RobotLink& link = model.links()[static_cast<std::size_t>(l)];
    const auto i = static_cast<std::size_t>(l);
    const auto p = static_cast<std::size_t>(link.parent.value);
    const Eigen::Vector3d r = data.p_BL[i] - data.p_BL[p];
    const Eigen::Vector3d& w_p = data.w_B[p];
    data.w_B[i] = w_p;
    data.dw_B[i] = data.dw_B[p];
    data.dv_B[i] = data.dv_B[p] + data.dw_B[p].cross(r) + w_p.cross(w_p.cross(r));
    if (link.dof.valid()) {
      const Eigen::Vector3d a = data.R_BL[i] * link.axis_L;
      const Eigen::Vector3d a_qd = a * qd[link.dof.value];
      const Eigen::Vector3d a_qdd = a * qdd[link.dof.value];
      if (link.joint_type == JointType::kRevolute) {
        data.w_B[i] += a_qd;
        data.dw_B[i] += a_qdd + w_p.cross(a_qd);
      } else {
        data.dv_B[i] += a_qdd + 2.0 * w_p.cross(a_qd);
      }
    }
  }
  // Each link's rate of change of momentum: force, and moment about its origin.
  for (int l = 0; l < n; ++l) {
    const RobotLink& link = model.links()[static_cast<std::size_t>(l)];
    const auto i = static_cast<std::size_t>(l);
    const Eigen::Matrix3d& R = data.R_BL[i];
    const Eigen::Vector3d c = R * link.p_LCom_L;
    const Eigen::Vector3d& w = data.w_B[i];
    const Eigen::Vector3d a_c = data.dv_B[i] + data.dw_B[i].cross(c) + w.cross(w.cross(c));
    const Eigen::Matrix3d I_B = R * link.inertia_Com_L * R.transpose();
    data.f_B[i] = link.mass_kg * a_c;
    data.n_B[i] = I_B * data.dw_B[i] + w.cross(I_B * w) + c.cross(data.f_B[i]);
  }
  // Backward: children have larger indices than their parents.
  for (int l = n - 1; l > 0; --l) {
    const RobotLink& link = model.links()[static_cast<std::size_t>(l)];
    const auto i = static_cast<std::size_t>(l);
    const auto p = static_cast<std::size_t>(link.parent.value);
    if (link.dof.valid()) {
      const Eigen::Vector3d a = data.R_BL[i] * link.axis_L;
      tau[link.dof.value] =
          link.joint_type == JointType::kRevolute ? a.dot(data.n_B[i]) : a.dot(data.f_B[i]);
    }
    data.f_B[p] += data.f_B[i];
    data.n_B[p] += data.n_B[i] + (data.p_BL[i] - data.p_BL[p]).cross(data.f_B[i]);
  }
}

void joint_torque_residual(const RobotModel& model, RobotData& data, const Eigen::Isometry3d& X_WB,
                           const Eigen::Vector3d& g_W, const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qd,
                           const Eigen::Ref<const Eigen::VectorXd>& qd_next, double dt_s,
                           const Eigen::Ref<const Eigen::VectorXd>& tau_motor,
                           Eigen::Ref<Eigen::VectorXd> tau_ext) {
  require_size(model, qd_next.size(), "qd_next");
  require_size(model, tau_motor.size(), "tau_motor");
  require_size(model, tau_ext.size(), "tau_ext");
  data.tau = (qd_next - qd) / dt_s;
  inverse_dynamics(model, data, X_WB, g_W, q, qd, data.tau, tau_ext);
  tau_ext -= tau_motor;
}

Vector6d tip_wrench_from_joint_torques(const RobotModel& model, RobotData& data,
                                       const KinematicChain& chain, const Eigen::Isometry3d& X_WB,
                                       const Eigen::Ref<const Eigen::VectorXd>& tau_chain,
                                       double damping) {
  const int n = chain.num_dofs();
  if (tau_chain.size() != n) {
    throw InputError("tip_wrench_from_joint_torques: chain has " + std::to_string(n) +
                     " dofs, got " + std::to_string(tau_chain.size()) + " torques");
  }
  auto J_W = data.J.leftCols(n);
  chain_jacobian_W(model, data, chain, X_WB, J_W);
  return damped_tip_wrench(J_W, tau_chain, damping);
}

Vector6d damped_tip_wrench(const Eigen::Ref<const Eigen::Matrix<double, 6, Eigen::Dynamic>>& J_W,
                           const Eigen::Ref<const Eigen::VectorXd>& tau, double damping) {
  Eigen::Matrix<double, 6, 6> A = J_W * J_W.transpose();
  A.diagonal().array() += damping * damping;
  const Vector6d b = J_W * tau;
  return A.ldlt().solve(b);
}

}  // namespace tandem
