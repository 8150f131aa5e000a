#include "tandem/robots/kinematics.hpp"

#include <cmath>
#include <string>

#include "tandem/core/check.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

void check_q(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (q.size() != model.num_dofs()) {
    throw InputError("forward_kinematics: robot '" + model.name() + "' has " +
                     std::to_string(model.num_dofs()) + " dofs, got a configuration of size " +
                     std::to_string(q.size()));
  }
}

inline void update_link(const RobotModel& model, RobotData& data,
                        const Eigen::Ref<const Eigen::VectorXd>& q, LinkIndex l) {
  const RobotLink& link = model.links()[static_cast<std::size_t>(l.value)];
  const auto p = static_cast<std::size_t>(link.parent.value);
  const auto i = static_cast<std::size_t>(l.value);
  const Eigen::Matrix3d& R_BP = data.R_BL[p];
  data.p_BL[i].noalias() = data.p_BL[p] + R_BP * link.p_PJ;
  Eigen::Matrix3d R_BJ;
  if (link.R_PJ_is_identity) {
    R_BJ = R_BP;
  } else {
    R_BJ.noalias() = R_BP * link.R_PJ;
  }
  switch (link.joint_type) {
    case JointType::kRevolute: {
      const double angle = q[link.dof.value];
      const double c = std::cos(angle);
      const double s = link.axis_sign * std::sin(angle);
      Eigen::Matrix3d& R_BL = data.R_BL[i];
      if (link.axis_index >= 0) {
        // Rotation about a coordinate axis: mix the two other columns of R_BJ.
        const int a = link.axis_index;
        const int u = (a + 1) % 3;
        const int v = (a + 2) % 3;
        R_BL.col(a) = R_BJ.col(a);
        R_BL.col(u) = c * R_BJ.col(u) + s * R_BJ.col(v);
        R_BL.col(v) = c * R_BJ.col(v) - s * R_BJ.col(u);
        break;
      }
      const Eigen::Vector3d& n = link.axis_L;
      const double sn = std::sin(angle);
      const double t = 1.0 - c;
      Eigen::Matrix3d R_JL;
      R_JL << c + t * n.x() * n.x(), t * n.x() * n.y() - sn * n.z(), t * n.x() * n.z() + sn * n.y(),
          t * n.x() * n.y() + sn * n.z(), c + t * n.y() * n.y(), t * n.y() * n.z() - sn * n.x(),
          t * n.x() * n.z() - sn * n.y(), t * n.y() * n.z() + sn * n.x(), c + t * n.z() * n.z();
      R_BL.noalias() = R_BJ * R_JL;
      break;
    }
    case JointType::kPrismatic:
      data.R_BL[i] = R_BJ;
      data.p_BL[i].noalias() += R_BJ * (link.axis_L * q[link.dof.value]);
      break;
    case JointType::kFixed:
      data.R_BL[i] = R_BJ;
      break;
  }
}

}  // namespace

void forward_kinematics(const RobotModel& model, RobotData& data,
                        const Eigen::Ref<const Eigen::VectorXd>& q) {
  check_q(model, q);
  data.R_BL[0].setIdentity();
  data.p_BL[0].setZero();
  for (int l = 1; l < model.num_links(); ++l) {
    update_link(model, data, q, LinkIndex(l));
  }
}

void forward_kinematics(const RobotModel& model, RobotData& data,
                        const Eigen::Ref<const Eigen::VectorXd>& q, const KinematicChain& chain) {
  check_q(model, q);
  data.R_BL[0].setIdentity();
  data.p_BL[0].setZero();
  for (const LinkIndex l : chain.path_links) {
    update_link(model, data, q, l);
  }
}

Eigen::Isometry3d link_pose(const RobotData& data, LinkIndex link) {
  TANDEM_CHECK(link.valid() && static_cast<std::size_t>(link.value) < data.p_BL.size(),
               "link of this robot");
  Eigen::Isometry3d X_BL = Eigen::Isometry3d::Identity();
  X_BL.linear() = data.R_BL[static_cast<std::size_t>(link.value)];
  X_BL.translation() = data.p_BL[static_cast<std::size_t>(link.value)];
  return X_BL;
}

Eigen::Isometry3d link_pose_W(const RobotData& data, const Eigen::Isometry3d& X_WB,
                              LinkIndex link) {
  return X_WB * link_pose(data, link);
}

Eigen::Isometry3d tip_pose_W(const RobotData& data, const KinematicChain& chain,
                             const Eigen::Isometry3d& X_WB) {
  return link_pose_W(data, X_WB, chain.tip_link);
}

namespace {

// Column of the geometric Jacobian of the point p_BTip for the joint that moves `moved`, in B.
inline Vector6d joint_column(const RobotModel& model, const RobotData& data, LinkIndex moved,
                             const Eigen::Vector3d& p_BTip) {
  const auto i = static_cast<std::size_t>(moved.value);
  const RobotLink& link = model.links()[i];
  const Eigen::Matrix3d& R_BL = data.R_BL[i];
  const Eigen::Vector3d a_B = link.axis_index >= 0
                                  ? Eigen::Vector3d(link.axis_sign * R_BL.col(link.axis_index))
                                  : Eigen::Vector3d(R_BL * link.axis_L);
  Vector6d column;
  if (link.joint_type == JointType::kRevolute) {
    column.head<3>() = a_B.cross(p_BTip - data.p_BL[i]);
    column.tail<3>() = a_B;
  } else {
    column.head<3>() = a_B;
    column.tail<3>().setZero();
  }
  return column;
}

}  // namespace

Vector6d tip_twist_W(const RobotModel& model, const RobotData& data, const KinematicChain& chain,
                     const Eigen::Isometry3d& X_WB, const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  if (qdot.size() != model.num_dofs()) {
    throw InputError("tip_twist_W: robot '" + model.name() + "' has " +
                     std::to_string(model.num_dofs()) + " dofs, got qdot of size " +
                     std::to_string(qdot.size()));
  }
  const Eigen::Vector3d& p_BTip = data.p_BL[static_cast<std::size_t>(chain.tip_link.value)];
  Vector6d V_B = Vector6d::Zero();
  for (const LinkIndex l : chain.path_links) {
    const RobotLink& link = model.links()[static_cast<std::size_t>(l.value)];
    if (!link.dof.valid()) {
      continue;
    }
    V_B += joint_column(model, data, l, p_BTip) * qdot[link.dof.value];
  }
  Vector6d V_W;
  V_W.head<3>().noalias() = X_WB.linear() * V_B.head<3>();
  V_W.tail<3>().noalias() = X_WB.linear() * V_B.tail<3>();
  return V_W;
}

void frame_jacobian(const RobotModel& model, const RobotData& data, LinkIndex link,
                    Eigen::Ref<Eigen::MatrixXd> J_B) {
  if (J_B.rows() != 6 || J_B.cols() != model.num_dofs()) {
    throw InputError("frame_jacobian: expected a 6 x " + std::to_string(model.num_dofs()) +
                     " matrix, got " + std::to_string(J_B.rows()) + " x " +
                     std::to_string(J_B.cols()));
  }
  if (link.value < 0 || link.value >= model.num_links()) {
    throw InputError("frame_jacobian: link index " + std::to_string(link.value) + " outside [0, " +
                     std::to_string(model.num_links()) + ")");
  }
  J_B.setZero();
  const Eigen::Vector3d& p_BTip = data.p_BL[static_cast<std::size_t>(link.value)];
  for (LinkIndex l = link; l.value > 0;
       l = model.links()[static_cast<std::size_t>(l.value)].parent) {
    const DofIndex dof = model.links()[static_cast<std::size_t>(l.value)].dof;
    if (dof.valid()) {
      J_B.col(dof.value) = joint_column(model, data, l, p_BTip);
    }
  }
}

void chain_jacobian(const RobotModel& model, const RobotData& data, const KinematicChain& chain,
                    Eigen::Ref<Eigen::MatrixXd> J_B) {
  if (J_B.rows() != 6 || J_B.cols() != chain.num_dofs()) {
    throw InputError("chain_jacobian: chain '" + chain.name + "' needs a 6 x " +
                     std::to_string(chain.num_dofs()) + " matrix, got " +
                     std::to_string(J_B.rows()) + " x " + std::to_string(J_B.cols()));
  }
  const Eigen::Vector3d& p_BTip = data.p_BL[static_cast<std::size_t>(chain.tip_link.value)];
  for (int k = 0; k < chain.num_dofs(); ++k) {
    J_B.col(k) = joint_column(model, data, chain.dof_links[static_cast<std::size_t>(k)], p_BTip);
  }
}

void chain_jacobian_W(const RobotModel& model, const RobotData& data, const KinematicChain& chain,
                      const Eigen::Isometry3d& X_WB, Eigen::Ref<Eigen::MatrixXd> J_W) {
  chain_jacobian(model, data, chain, J_W);
  const Eigen::Matrix3d R_WB = X_WB.linear();
  for (int k = 0; k < chain.num_dofs(); ++k) {
    const Eigen::Vector3d v_B = J_W.col(k).head<3>();
    const Eigen::Vector3d w_B = J_W.col(k).tail<3>();
    J_W.col(k).head<3>().noalias() = R_WB * v_B;
    J_W.col(k).tail<3>().noalias() = R_WB * w_B;
  }
}

Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R_FA, const Eigen::Matrix3d& R_FC) {
  const Eigen::AngleAxisd error(R_FC * R_FA.transpose());
  return error.angle() * error.axis();
}

}  // namespace tandem
