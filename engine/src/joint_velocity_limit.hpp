#pragma once

// The URDF velocity limit of a one-dof joint as a constraint (internal to tandem_engine).

#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>

namespace tandem::detail {

/// Keeps |qdot| <= limit for the joint of Bullet link `link`: two unilateral velocity rows on the
/// joint rate, qdot >= -limit and -qdot >= -limit, each solved with an impulse >= 0 (unbounded
/// above) and no position error. A row pushes only when the step would end beyond the limit, so
/// below it the solve is the same as without the constraint; at the limit the step ends at
/// exactly +-limit (to the solver's convergence). Bullet's joint-limit constraint has the same
/// two Jacobian rows and islands, but puts the second row on a "body B" that is the same
/// multibody, so that each of its rows is set up twice (M^-1 J^T for A and for B, each O(dofs));
/// here both rows are on body A alone, the second with the Jacobian negated.
class JointVelocityLimit final : public btMultiBodyConstraint {
 public:
  JointVelocityLimit(btMultiBody* body, int link, double limit);

  void finalizeMultiDof() override;
  int getIslandIdA() const override;
  int getIslandIdB() const override { return getIslandIdA(); }
  void createConstraintRows(btMultiBodyConstraintArray& constraint_rows,
                            btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info_global) override;
  void debugDraw(btIDebugDraw*) override {}

  double limit() const { return limit_; }

 private:
  double limit_;
};

}  // namespace tandem::detail
