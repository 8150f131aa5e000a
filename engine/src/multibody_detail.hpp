#pragma once

// Allocation-free kinematics helpers over a btMultiBody (internal to tandem_engine).

#include <BulletDynamics/Featherstone/btMultiBody.h>

namespace tandem::detail {

/// Preallocated arrays for btMultiBody::forwardKinematics and the collider update, so that
/// MultiBody::refresh_kinematics allocates nothing after construction.
struct KinematicsScratch {
  btAlignedObjectArray<btQuaternion> world_to_local;
  btAlignedObjectArray<btVector3> local_origin;
  explicit KinematicsScratch(int num_links) {
    world_to_local.resize(num_links + 1);
    local_origin.resize(num_links + 1);
  }
};

/// One step of the recursion of link_com_velocity_local() from the parent's velocities (in the
/// parent's COM frame) to link `b`'s: rotate into b's frame, add w x r for the COM offset r, add
/// the joint's own rate.
inline void child_com_velocity_local(const btMultiBody& body, int b, const btVector3& omega_parent,
                                     const btVector3& vel_parent, btVector3& omega,
                                     btVector3& vel) {
  const btMultibodyLink& link = body.getLink(b);
  const btMatrix3x3 R_CCp(link.m_cachedRotParentToThis);
  omega = R_CCp * omega_parent;
  vel = R_CCp * vel_parent - link.m_cachedRVector.cross(omega);
  if (link.m_dofCount == 1) {
    const btScalar qd = body.getJointVel(b);
    omega += qd * link.getAxisTop(0);
    vel += qd * link.getAxisBottom(0);
  }
}

/// Angular velocity `omega` and centre-of-mass velocity `vel` of Bullet link `b` (-1: the base),
/// both in that link's centre-of-mass frame, from the base velocity and the joint rates of the
/// joints from the base to `b`. Same recursion as btMultiBody::compTreeLinkVelocities (which
/// computes every link into caller arrays) restricted to one chain, on the stack.
inline void link_com_velocity_local(const btMultiBody& body, int b, btVector3& omega,
                                    btVector3& vel) {
  if (b < 0) {
    omega = quatRotate(body.getWorldToBaseRot(), body.getBaseOmega());
    vel = quatRotate(body.getWorldToBaseRot(), body.getBaseVel());
    return;
  }
  const btMultibodyLink& link = body.getLink(b);
  btVector3 omega_parent;
  btVector3 vel_parent;
  link_com_velocity_local(body, link.m_parent, omega_parent, vel_parent);
  child_com_velocity_local(body, b, omega_parent, vel_parent, omega, vel);
}

}  // namespace tandem::detail
