#pragma once

// A weld of one multibody link to a rigid body: the six rows of btMultiBodyFixedConstraint with
// the link's world frame and the Jacobian of all six rows computed in one pass per step.
//
// btMultiBodyFixedConstraint (Bullet 3.24) recomputes the world pivot and frame of the link for
// each of its six rows (localPosToWorld and localFrameToWorld walk the chain to the base each
// time), converts the relative rotation to Euler angles six times and fills each row's Jacobian
// with a separate walk down the chain. For the ARMAR-III box grasp that was half of a 1 ms step.
// This class walks the chain once, computes the frames and the 6 x (6 + dofs) Jacobian from that
// walk, and hands Bullet each row with its Jacobian (fillMultiBodyConstraint copies it and computes
// the response). The rows, their order, error terms and limits are Bullet's; only the arithmetic is
// shared.

#include <BulletDynamics/Featherstone/btMultiBodyFixedConstraint.h>

#include <vector>

namespace tandem {

class LinkWeldConstraint final : public btMultiBodyFixedConstraint {
 public:
  /// Welds link `link` of `body` (pivot and frame in the link's COM frame) to `other` (pivot and
  /// frame in its COM frame), as btMultiBodyFixedConstraint's multibody-rigid body constructor.
  /// Joints on the path from `link` to the base must be revolute, prismatic or fixed.
  LinkWeldConstraint(btMultiBody* body, int link, btRigidBody* other, const btVector3& pivot_in_a,
                     const btVector3& pivot_in_b, const btMatrix3x3& frame_in_a,
                     const btMatrix3x3& frame_in_b);

  void createConstraintRows(btMultiBodyConstraintArray& constraint_rows,
                            btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info_global) override;

  /// Recomputes the world pivot and frame of the link and the Jacobian rows from the current
  /// joint positions (createConstraintRows calls it; public so that tests can compare the rows).
  void update_rows();

  /// Row r (0-2: world x, y, z of the pivot's velocity; 3-5: angular velocity about the columns of
  /// frame_world()), 6 + dofs entries in Bullet's layout (base omega, base v, joint rates).
  const btScalar* jacobian_row(int row) const { return &jacobian_[row * jacobian_cols_]; }
  int jacobian_cols() const { return jacobian_cols_; }
  const btVector3& pivot_world() const { return pivot_W_; }
  const btMatrix3x3& frame_world() const { return frame_W_; }

 private:
  int jacobian_cols_ = 0;
  std::vector<int> chain_;          // link, parent, ..., the child of the base
  std::vector<btMatrix3x3> R_LW_;   // world to link frame, per chain entry (base first)
  std::vector<btVector3> p_WL_;     // link COM frame origin in world, per chain entry
  std::vector<btScalar> jacobian_;  // 6 rows x jacobian_cols_
  btVector3 pivot_W_{0, 0, 0};
  btMatrix3x3 frame_W_ = btMatrix3x3::getIdentity();
};

}  // namespace tandem
