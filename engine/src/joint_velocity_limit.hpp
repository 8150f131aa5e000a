#pragma once

// The URDF velocity limit of a one-dof joint as a constraint (internal to tandem_engine).

#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>

namespace tandem::detail {

/// Keeps |qdot| <= limit for the joint of Bullet link `link`: two unilateral velocity rows on the
/// joint rate, qdot >= -limit and -qdot >= -limit, each solved with an impulse >= 0 (unbounded
/// above) and no position error. A row pushes only when the step would end beyond the limit, so
/// below it the solve is the same as without the constraint; at the limit the step ends at
/// exactly +-limit (to the solver's convergence). It is Bullet's joint-limit constraint (same
/// two Jacobian rows, same islands) with velocity bounds instead of position bounds.
class JointVelocityLimit final : public btMultiBodyJointLimitConstraint {
 public:
  JointVelocityLimit(btMultiBody* body, int link, double limit);

  void createConstraintRows(btMultiBodyConstraintArray& constraint_rows,
                            btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info_global) override;

  double limit() const { return m_upperBound; }
};

}  // namespace tandem::detail
