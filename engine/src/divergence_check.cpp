// The divergence check run after each step of a World: NaN or runaway state of any body, joint
// or soft-body node stops the world with a status naming it.
#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <cmath>

#include "world_impl.hpp"

namespace tandem {

using detail::apply_material;
using detail::require;
using detail::to_bt;
using detail::to_eigen;

void World::check_divergence() {
  const double max_p = params_.max_position_m;
  const double max_v = params_.max_speed_m_per_s;
  const double max_w = params_.max_angular_speed_rad_per_s;
  auto bad_vector = [](const btVector3& v, double limit) {
    return !(std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z())) ||
           v.length() > limit;
  };
  for (const auto& mb : multibodies_) {
    const btMultiBody& b = *mb->body_;
    if (bad_vector(b.getBasePos(), max_p) || bad_vector(b.getBaseVel(), max_v) ||
        bad_vector(b.getBaseOmega(), max_w)) {
      status_ = Status::diverged(mb->name_ + "." + mb->model_.links[0].name);
      return;
    }
    for (std::size_t k = 0; k < mb->dof_links_.size(); ++k) {
      const int link = mb->dof_links_[k];
      const double q = b.getJointPos(link);
      const double qd = b.getJointVel(link);
      const bool revolute =
          mb->model_.joints[static_cast<std::size_t>(link)].type == JointType::kRevolute;
      const double limit = revolute ? max_w : max_v;
      if (!std::isfinite(q) || !std::isfinite(qd) || std::abs(qd) > limit ||
          (!revolute && std::abs(q) > max_p)) {
        status_ = Status::diverged(mb->name_ + "." + mb->dof_name(static_cast<int>(k)));
        return;
      }
    }
  }
  for (const auto& body : bodies_) {
    const btRigidBody& rb = *body->rigid;
    if (rb.getInvMass() == 0.0) continue;
    if (bad_vector(rb.getCenterOfMassPosition(), max_p) ||
        bad_vector(rb.getLinearVelocity(), max_v) || bad_vector(rb.getAngularVelocity(), max_w)) {
      status_ = Status::diverged(body->name);
      return;
    }
  }
  for (const auto& soft : softs_) {
    const btSoftBody& sb = *soft->body;
    for (int i = 0; i < sb.m_nodes.size(); ++i) {
      if (bad_vector(sb.m_nodes[i].m_x, max_p) || bad_vector(sb.m_nodes[i].m_v, max_v)) {
        status_ = Status::diverged(soft->name);
        return;
      }
    }
  }
}

}  // namespace tandem
