#include "tandem/robots/kinematics.hpp"

#include <cmath>
#include <string>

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
                        const Eigen::Ref<const Eigen::VectorXd>& q, int l) {
  const RobotLink& link = model.links()[static_cast<std::size_t>(l)];
  const auto p = static_cast<std::size_t>(link.parent);
  const auto i = static_cast<std::size_t>(l);
  const Eigen::Matrix3d& R_WP = data.R_WL[p];
  data.p_WL[i].noalias() = data.p_WL[p] + R_WP * link.p_PJ;
  Eigen::Matrix3d R_WJ;
  if (link.R_PJ_is_identity) {
    R_WJ = R_WP;
  } else {
    R_WJ.noalias() = R_WP * link.R_PJ;
  }
  switch (link.joint_type) {
    case JointType::kRevolute: {
      const double angle = q[link.dof];
      const double c = std::cos(angle);
      const double s = link.axis_sign * std::sin(angle);
      Eigen::Matrix3d& R_WL = data.R_WL[i];
      if (link.axis_index >= 0) {
        // Rotation about a coordinate axis: mix the two other columns of R_WJ.
        const int a = link.axis_index;
        const int u = (a + 1) % 3;
        const int v = (a + 2) % 3;
        R_WL.col(a) = R_WJ.col(a);
        R_WL.col(u) = c * R_WJ.col(u) + s * R_WJ.col(v);
        R_WL.col(v) = c * R_WJ.col(v) - s * R_WJ.col(u);
        break;
      }
      const Eigen::Vector3d& n = link.axis_L;
      const double sn = std::sin(angle);
      const double t = 1.0 - c;
      Eigen::Matrix3d R_JL;
      R_JL << c + t * n.x() * n.x(), t * n.x() * n.y() - sn * n.z(), t * n.x() * n.z() + sn * n.y(),
          t * n.x() * n.y() + sn * n.z(), c + t * n.y() * n.y(), t * n.y() * n.z() - sn * n.x(),
          t * n.x() * n.z() - sn * n.y(), t * n.y() * n.z() + sn * n.x(), c + t * n.z() * n.z();
      R_WL.noalias() = R_WJ * R_JL;
      break;
    }
    case JointType::kPrismatic:
      data.R_WL[i] = R_WJ;
      data.p_WL[i].noalias() += R_WJ * (link.axis_L * q[link.dof]);
      break;
    case JointType::kFixed:
      data.R_WL[i] = R_WJ;
      break;
  }
}

}  // namespace

void forward_kinematics(const RobotModel& model, RobotData& data,
                        const Eigen::Ref<const Eigen::VectorXd>& q) {
  check_q(model, q);
  data.R_WL[0].setIdentity();
  data.p_WL[0].setZero();
  for (int l = 1; l < model.num_links(); ++l) {
    update_link(model, data, q, l);
  }
}

void forward_kinematics(const RobotModel& model, RobotData& data,
                        const Eigen::Ref<const Eigen::VectorXd>& q, const KinematicChain& chain) {
  check_q(model, q);
  data.R_WL[0].setIdentity();
  data.p_WL[0].setZero();
  for (int l : chain.path_links) {
    update_link(model, data, q, l);
  }
}

Eigen::Isometry3d link_pose(const RobotData& data, int link) {
  Eigen::Isometry3d X_WL = Eigen::Isometry3d::Identity();
  X_WL.linear() = data.R_WL[static_cast<std::size_t>(link)];
  X_WL.translation() = data.p_WL[static_cast<std::size_t>(link)];
  return X_WL;
}

namespace {

inline void fill_column(const RobotModel& model, const RobotData& data, int moved_link,
                        const Eigen::Vector3d& p_WTip, Eigen::Ref<Eigen::MatrixXd> J, int column) {
  const RobotLink& link = model.links()[static_cast<std::size_t>(moved_link)];
  const auto i = static_cast<std::size_t>(moved_link);
  const Eigen::Vector3d a_W =
      link.axis_index >= 0 ? Eigen::Vector3d(link.axis_sign * data.R_WL[i].col(link.axis_index))
                           : Eigen::Vector3d(data.R_WL[i] * link.axis_L);
  if (link.joint_type == JointType::kRevolute) {
    J.col(column).head<3>() = a_W.cross(p_WTip - data.p_WL[i]);
    J.col(column).tail<3>() = a_W;
  } else {
    J.col(column).head<3>() = a_W;
    J.col(column).tail<3>().setZero();
  }
}

}  // namespace

void frame_jacobian(const RobotModel& model, const RobotData& data, int link,
                    Eigen::Ref<Eigen::MatrixXd> J) {
  if (J.rows() != 6 || J.cols() != model.num_dofs()) {
    throw InputError("frame_jacobian: expected a 6 x " + std::to_string(model.num_dofs()) +
                     " matrix, got " + std::to_string(J.rows()) + " x " + std::to_string(J.cols()));
  }
  if (link < 0 || link >= model.num_links()) {
    throw InputError("frame_jacobian: link index " + std::to_string(link) + " outside [0, " +
                     std::to_string(model.num_links()) + ")");
  }
  J.setZero();
  const Eigen::Vector3d& p_WTip = data.p_WL[static_cast<std::size_t>(link)];
  for (int l = link; l > 0; l = model.links()[static_cast<std::size_t>(l)].parent) {
    const int dof = model.links()[static_cast<std::size_t>(l)].dof;
    if (dof >= 0) {
      fill_column(model, data, l, p_WTip, J, dof);
    }
  }
}

void chain_jacobian(const RobotModel& model, const RobotData& data, const KinematicChain& chain,
                    Eigen::Ref<Eigen::MatrixXd> J) {
  if (J.rows() != 6 || J.cols() != chain.num_dofs()) {
    throw InputError("chain_jacobian: chain '" + chain.name + "' needs a 6 x " +
                     std::to_string(chain.num_dofs()) + " matrix, got " + std::to_string(J.rows()) +
                     " x " + std::to_string(J.cols()));
  }
  const Eigen::Vector3d& p_WTip = data.p_WL[static_cast<std::size_t>(chain.tip_link)];
  for (int k = 0; k < chain.num_dofs(); ++k) {
    fill_column(model, data, chain.dof_links[static_cast<std::size_t>(k)], p_WTip, J, k);
  }
}

Eigen::Vector3d rotation_error_W(const Eigen::Matrix3d& R_WA, const Eigen::Matrix3d& R_WB) {
  const Eigen::AngleAxisd error(R_WB * R_WA.transpose());
  return error.angle() * error.axis();
}

}  // namespace tandem
