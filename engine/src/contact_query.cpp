// World::contact_between: per-pair contact forces and points from the manifolds of the last step.
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include "tandem/core/check.hpp"
#include "world_impl.hpp"

namespace tandem {

using detail::to_eigen;

namespace {

// Whether collision object `object` belongs to `ref`, resolved to Bullet pointers.
struct ResolvedRef {
  BodyRef::Kind kind;
  const btCollisionObject* rigid = nullptr;
  const btMultiBody* multibody = nullptr;
  int bullet_link = -2;

  bool matches(const btCollisionObject* object) const {
    if (kind == BodyRef::Kind::kRigid) return object == rigid;
    const btMultiBodyLinkCollider* collider = btMultiBodyLinkCollider::upcast(object);
    if (collider == nullptr || collider->m_multiBody != multibody) return false;
    return kind == BodyRef::Kind::kMultiBody || collider->m_link == bullet_link;
  }
};

}  // namespace

ContactSummary World::contact_between(BodyRef a, BodyRef b) const {
  auto resolve = [this](const BodyRef& ref) {
    ResolvedRef r{ref.kind};
    if (ref.kind == BodyRef::Kind::kRigid) {
      TANDEM_CHECK(ref.index >= 0 && ref.index < num_bodies(), "body handle of this world");
      r.rigid = bodies_[static_cast<std::size_t>(ref.index)]->rigid.get();
    } else {
      TANDEM_CHECK(ref.index >= 0 && ref.index < static_cast<int>(multibodies_.size()),
                   "multibody handle of this world");
      const MultiBody& mb = *multibodies_[static_cast<std::size_t>(ref.index)];
      r.multibody = &mb.bullet();
      if (ref.kind == BodyRef::Kind::kLink) {
        TANDEM_CHECK(ref.link >= 0 && ref.link < mb.num_links(), "link of the multibody");
        r.bullet_link = MultiBody::bullet_link(ref.link);
      }
    }
    return r;
  };
  const ResolvedRef ra = resolve(a);
  const ResolvedRef rb = resolve(b);
  const double inv_dt = 1.0 / params_.step_s;
  ContactSummary out;
  btDispatcher& dispatcher = *impl_->dispatcher;
  for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
    const btCollisionObject* body0 = manifold->getBody0();
    const btCollisionObject* body1 = manifold->getBody1();
    const bool a0 = ra.matches(body0) && rb.matches(body1);
    const bool a1 = ra.matches(body1) && rb.matches(body0);
    if (a0 == a1) continue;  // not this pair (or both refs hold both objects)
    // Bullet's normal points from body 1 to body 0: +impulse acts on body 0.
    const double sign = a0 ? 1.0 : -1.0;
    for (int k = 0; k < manifold->getNumContacts(); ++k) {
      const btManifoldPoint& pt = manifold->getContactPoint(k);
      if (pt.getDistance() > 0.0 && pt.m_appliedImpulse == 0.0) continue;
      const Eigen::Vector3d friction =
          (sign * inv_dt) * to_eigen(pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                                     pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2);
      out.normal_force_n += pt.m_appliedImpulse * inv_dt;
      out.friction_force_W += friction;
      out.force_on_a_W +=
          (sign * pt.m_appliedImpulse * inv_dt) * to_eigen(pt.m_normalWorldOnB) + friction;
      if (out.num_points < ContactSummary::kMaxPoints) {
        out.points_W[static_cast<std::size_t>(out.num_points)] =
            to_eigen(a0 ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
      }
      ++out.num_points;
    }
  }
  return out;
}

void World::contact_points(std::vector<ContactPoint>& out) const {
  out.clear();
  const double inv_dt = 1.0 / params_.step_s;
  btDispatcher& dispatcher = *impl_->dispatcher;
  for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
    for (int k = 0; k < manifold->getNumContacts(); ++k) {
      const btManifoldPoint& pt = manifold->getContactPoint(k);
      if (pt.getDistance() > 0.0 && pt.m_appliedImpulse == 0.0) continue;
      ContactPoint c;
      c.p_W = to_eigen(pt.getPositionWorldOnB());
      c.force_W = inv_dt * to_eigen(pt.m_normalWorldOnB * pt.m_appliedImpulse +
                                    pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                                    pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2);
      out.push_back(c);
    }
  }
}

}  // namespace tandem
