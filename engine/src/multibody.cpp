#include "tandem/engine/multibody.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <cassert>

#include "bullet_shapes.hpp"
#include "multibody_detail.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {

using detail::to_bt;
using detail::to_eigen;

MultiBody::~MultiBody() = default;

int MultiBody::dof_index(std::string_view joint_name) const {
  return model_.dof_of_joint(model_.joint_index(joint_name));
}

const std::string& MultiBody::dof_name(int dof) const {
  assert(dof >= 0 && dof < num_dofs());
  // Bullet link b is the child of joint b (joints are ordered like their child links).
  return model_.joints[static_cast<std::size_t>(dof_links_[static_cast<std::size_t>(dof)])].name;
}

Eigen::VectorXd MultiBody::joint_positions() const {
  Eigen::VectorXd q(num_dofs());
  joint_positions(q);
  return q;
}

void MultiBody::joint_positions(Eigen::Ref<Eigen::VectorXd> q) const {
  assert(q.size() == num_dofs());
  for (int k = 0; k < num_dofs(); ++k) {
    q[k] = body_->getJointPos(dof_links_[static_cast<std::size_t>(k)]);
  }
}

Eigen::VectorXd MultiBody::joint_velocities() const {
  Eigen::VectorXd qd(num_dofs());
  joint_velocities(qd);
  return qd;
}

void MultiBody::joint_velocities(Eigen::Ref<Eigen::VectorXd> qd) const {
  assert(qd.size() == num_dofs());
  for (int k = 0; k < num_dofs(); ++k) {
    qd[k] = body_->getJointVel(dof_links_[static_cast<std::size_t>(k)]);
  }
}

namespace {
void check_size(const MultiBody& mb, Eigen::Index size, const char* what) {
  if (size != mb.num_dofs()) {
    throw InputError("multibody '" + mb.name() + "': " + what + " needs " +
                     std::to_string(mb.num_dofs()) + " values, got " + std::to_string(size));
  }
}
}  // namespace

void MultiBody::set_joint_positions(const Eigen::Ref<const Eigen::VectorXd>& q) {
  check_size(*this, q.size(), "set_joint_positions");
  for (int k = 0; k < num_dofs(); ++k) {
    body_->setJointPos(dof_links_[static_cast<std::size_t>(k)], q[k]);
  }
  refresh_kinematics();
}

void MultiBody::set_joint_velocities(const Eigen::Ref<const Eigen::VectorXd>& qd) {
  check_size(*this, qd.size(), "set_joint_velocities");
  for (int k = 0; k < num_dofs(); ++k) {
    body_->setJointVel(dof_links_[static_cast<std::size_t>(k)], qd[k]);
  }
}

void MultiBody::add_joint_torques(const Eigen::Ref<const Eigen::VectorXd>& tau) {
  check_size(*this, tau.size(), "add_joint_torques");
  tau_commanded_ += tau;
}

Eigen::Isometry3d MultiBody::com_pose(int link) const {
  assert(link >= 0 && link < num_links());
  // Every link has a collider (World::add_multibody guarantees it); Bullet keeps its transform
  // at the link's centre-of-mass frame after each step, refresh_kinematics() after each set.
  const btCollisionObject* collider = colliders_[static_cast<std::size_t>(link)].get();
  return to_eigen(collider->getWorldTransform());
}

Eigen::Isometry3d MultiBody::link_pose(int link) const {
  return com_pose(link) * X_CL_[static_cast<std::size_t>(link)];
}

void MultiBody::link_velocity(int link, Eigen::Vector3d& v_W, Eigen::Vector3d& w_W) const {
  assert(link >= 0 && link < num_links());
  btVector3 omega_C;
  btVector3 v_C;
  detail::link_com_velocity_local(*body_, bullet_link(link), omega_C, v_C);
  const Eigen::Matrix3d R = com_pose(link).linear();
  const Eigen::Vector3d w = R * to_eigen(omega_C);
  const Eigen::Vector3d v_com = R * to_eigen(v_C);
  const Eigen::Vector3d p_CL_W = R * X_CL_[static_cast<std::size_t>(link)].translation();
  w_W = w;
  v_W = v_com + w.cross(p_CL_W);
}

void MultiBody::set_base_pose(const Eigen::Isometry3d& X_WBase) {
  body_->setBaseWorldTransform(to_bt(X_WBase * X_CL_[0].inverse()));
  refresh_kinematics();
}

bool MultiBody::is_in_subtree(int link, int ancestor) const {
  while (link >= 0) {
    if (link == ancestor) return true;
    const int joint = model_.links[static_cast<std::size_t>(link)].parent_joint;
    if (joint < 0) return false;
    link = model_.joints[static_cast<std::size_t>(joint)].parent_link;
  }
  return false;
}

void MultiBody::refresh_kinematics() {
  body_->forwardKinematics(scratch_->world_to_local, scratch_->local_origin);
  body_->updateCollisionObjectWorldTransforms(scratch_->world_to_local, scratch_->local_origin);
}

void MultiBody::apply_joint_torques() {
  for (std::size_t k = 0; k < dof_links_.size(); ++k) {
    const Eigen::Index d = static_cast<Eigen::Index>(k);
    double tau = tau_commanded_[d];
    const double effort = dof_effort_[k];
    if (effort > 0.0) tau = std::clamp(tau, -effort, effort);
    tau_applied_[d] = tau;
    const int b = dof_links_[k];
    if (dof_damping_[k] > 0.0) tau -= dof_damping_[k] * body_->getJointVel(b);
    if (tau != 0.0) body_->addJointTorque(b, tau);
  }
  tau_commanded_.setZero();
}

void MultiBody::apply_link_forces() {
  if (!has_link_forces_) return;
  for (int link = 0; link < num_links(); ++link) {
    const btVector3 f = to_bt(Eigen::Vector3d(link_force_W_.col(link)));
    const btVector3 tau = to_bt(Eigen::Vector3d(link_torque_W_.col(link)));
    const int b = bullet_link(link);
    if (b < 0) {
      body_->addBaseForce(f);
      body_->addBaseTorque(tau);
    } else {
      body_->addLinkForce(b, f);
      body_->addLinkTorque(b, tau);
    }
  }
}

void MultiBody::clear_link_forces() {
  if (!has_link_forces_) return;
  link_force_W_.setZero();
  link_torque_W_.setZero();
  has_link_forces_ = false;
}

}  // namespace tandem
