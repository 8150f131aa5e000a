#include "joint_velocity_limit.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <cassert>
#include <cmath>

namespace tandem::detail {

namespace {
// Impulse bound of a row [N m s | N s]: large enough never to bind (the limit is hard).
constexpr double kMaxImpulse = 1e12;
// A side's row is made only when the joint's rate, as the step predicts it before constraints,
// is past this fraction of the limit towards that side. Further from the limit a row would carry
// no impulse (only another constraint of the same step could push the rate that far), and each
// row costs O(dofs) to set up: with every joint of a humanoid rowed each step, the rows were half
// of the step's time.
constexpr double kActivation = 0.5;
}  // namespace

JointVelocityLimit::JointVelocityLimit(btMultiBody* body, int link, double limit)
    : btMultiBodyConstraint(body, nullptr, link, -1, 2, true, MULTIBODY_CONSTRAINT_LIMIT),
      limit_(limit) {
  assert(limit > 0.0);
  assert(body->getLink(link).m_dofCount == 1);
  setMaxAppliedImpulse(kMaxImpulse);
}

void JointVelocityLimit::finalizeMultiDof() {
  allocateJacobiansMultiDof();
  const int dof = 6 + m_bodyA->getLink(m_linkA).m_dofOffset;
  jacobianA(0)[dof] = 1.0;
  jacobianA(1)[dof] = -1.0;
  m_numDofsFinalized = m_jacSizeBoth;
}

int JointVelocityLimit::getIslandIdA() const {
  // As Bullet's joint-limit constraint: the island of the link's collider, -1 without one.
  const btMultiBodyLinkCollider* collider = m_bodyA->getLink(m_linkA).m_collider;
  return collider != nullptr ? collider->getIslandTag() : -1;
}

void JointVelocityLimit::createConstraintRows(btMultiBodyConstraintArray& constraint_rows,
                                              btMultiBodyJacobianData& data,
                                              const btContactSolverInfo& info_global) {
  if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
  const btScalar qdot = m_bodyA->getJointVel(m_linkA);
  const bool near_lower = !(qdot > -kActivation * limit_);  // NaN rows too
  const bool near_upper = !(qdot < kActivation * limit_);
  if (!near_lower && !near_upper) return;
  const btVector3 unused(0, 0, 0);
  // Row 0 has the Jacobian +1 on the joint rate, row 1 has -1: the row's relative velocity is
  // +qdot, then -qdot; both must stay >= -limit.
  for (int row = 0; row < getNumRows(); ++row) {
    if ((row == 0 && !near_lower) || (row == 1 && !near_upper)) continue;
    btMultiBodySolverConstraint& c = constraint_rows.expandNonInitializing();
    c.m_orgConstraint = this;
    c.m_orgDofIndex = row;
    c.m_multiBodyA = m_bodyA;
    c.m_multiBodyB = nullptr;
    // No body B: its side is the solver's fixed body, which no impulse moves.
    c.m_solverBodyIdA = data.m_fixedBodyId;
    c.m_solverBodyIdB = data.m_fixedBodyId;
    const btScalar rel_vel =
        fillMultiBodyConstraint(c, data, jacobianA(row), nullptr, unused, unused, unused, unused,
                                0.0, info_global, 0.0, m_maxAppliedImpulse);
    // The target is the bound itself, with no position term: rhs = (-limit - v) / (J M^-1 J^T).
    // A NaN rate (a NaN torque) gets no impulse, so that it does not spread to the other
    // velocities of the body and the divergence check names the joint it came from.
    c.m_rhs = std::isfinite(rel_vel) ? (-limit_ - rel_vel) * c.m_jacDiagABInv : 0.0;
    c.m_rhsPenetration = 0.0;
  }
}

}  // namespace tandem::detail
