#include "joint_velocity_limit.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <cassert>
#include <cmath>

namespace tandem::detail {

namespace {
// Impulse bound of a row [N m s | N s]: large enough never to bind (the limit is hard).
constexpr double kMaxImpulse = 1e12;
}  // namespace

JointVelocityLimit::JointVelocityLimit(btMultiBody* body, int link, double limit)
    : btMultiBodyJointLimitConstraint(body, link, -limit, limit) {
  assert(limit > 0.0);
  assert(body->getLink(link).m_dofCount == 1);
  setMaxAppliedImpulse(kMaxImpulse);
}

void JointVelocityLimit::createConstraintRows(btMultiBodyConstraintArray& constraint_rows,
                                              btMultiBodyJacobianData& data,
                                              const btContactSolverInfo& info_global) {
  if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
  const btVector3 unused(0, 0, 0);
  // Row 0 has the Jacobian +1 on the joint rate (body A), row 1 has -1 (body B, the same
  // multibody): the row's relative velocity is +qdot, then -qdot; both must stay >= -limit.
  for (int row = 0; row < getNumRows(); ++row) {
    btMultiBodySolverConstraint& c = constraint_rows.expandNonInitializing();
    c.m_orgConstraint = this;
    c.m_orgDofIndex = row;
    c.m_multiBodyA = m_bodyA;
    c.m_multiBodyB = m_bodyB;
    const btScalar rel_vel =
        fillMultiBodyConstraint(c, data, jacobianA(row), jacobianB(row), unused, unused, unused,
                                unused, 0.0, info_global, 0.0, m_maxAppliedImpulse);
    // The target is the bound itself, with no position term: rhs = (-limit - v) / (J M^-1 J^T).
    // A NaN rate (a NaN torque) gets no impulse, so that it does not spread to the other
    // velocities of the body and the divergence check names the joint it came from.
    c.m_rhs = std::isfinite(rel_vel) ? (-m_upperBound - rel_vel) * c.m_jacDiagABInv : 0.0;
    c.m_rhsPenetration = 0.0;
  }
}

}  // namespace tandem::detail
