#include "tandem/engine/link_weld_constraint.hpp"

#include <BulletDynamics/ConstraintSolver/btGeneric6DofSpring2Constraint.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace tandem {

namespace {
constexpr int kRows = 6;
}  // namespace

LinkWeldConstraint::LinkWeldConstraint(btMultiBody* body, int link, btRigidBody* other,
                                       const btVector3& pivot_in_a, const btVector3& pivot_in_b,
                                       const btMatrix3x3& frame_in_a, const btMatrix3x3& frame_in_b)
    : btMultiBodyFixedConstraint(body, link, other, pivot_in_a, pivot_in_b, frame_in_a,
                                 frame_in_b) {
  if (link < 0 || link >= body->getNumLinks()) {
    throw std::invalid_argument("LinkWeldConstraint: link " + std::to_string(link) +
                                " out of range");
  }
  for (int l = link; l != -1; l = body->getParent(l)) {
    const auto type = body->getLink(l).m_jointType;
    if (type != btMultibodyLink::eRevolute && type != btMultibodyLink::ePrismatic &&
        type != btMultibodyLink::eFixed) {
      throw std::invalid_argument("LinkWeldConstraint: joint of link " + std::to_string(l) +
                                  " is not revolute, prismatic or fixed");
    }
    chain_.push_back(l);
  }
  std::reverse(chain_.begin(), chain_.end());
  R_LW_.resize(chain_.size());
  p_WL_.resize(chain_.size());
  jacobian_cols_ = 6 + body->getNumDofs();
  jacobian_.assign(static_cast<std::size_t>(kRows * jacobian_cols_), 0.0);
}

void LinkWeldConstraint::update_rows() {
  const btMultiBody& mb = *m_bodyA;
  // One walk from the base: R_LW (world to link), p_WL (link COM frame origin), as Bullet's
  // forwardKinematics composes them (r_i is the parent-to-link offset in the link frame).
  const btMatrix3x3 R_BW(mb.getWorldToBaseRot());
  const btVector3 p_WB = mb.getBasePos();
  {
    btMatrix3x3 R = R_BW;
    btVector3 p = p_WB;
    for (std::size_t k = 0; k < chain_.size(); ++k) {
      const int i = chain_[k];
      R = btMatrix3x3(mb.getParentToLocalRot(i)) * R;
      p += R.transpose() * mb.getRVector(i);
      R_LW_[k] = R;
      p_WL_[k] = p;
    }
  }
  const btMatrix3x3 R_WA = R_LW_.back().transpose();
  pivot_W_ = p_WL_.back() + R_WA * m_pivotInA;
  frame_W_ = R_WA * m_frameInA;

  std::fill(jacobian_.begin(), jacobian_.end(), 0.0);
  const int cols = jacobian_cols_;
  // Base columns: angular (p - p_WB) x n_lin + n_ang, linear n_lin.
  const btVector3 p_BP = pivot_W_ - p_WB;
  for (int r = 0; r < 3; ++r) {
    btVector3 n(0, 0, 0);
    n[r] = 1;
    const btVector3 w = p_BP.cross(n);
    btScalar* row = &jacobian_[static_cast<std::size_t>(r * cols)];
    for (int c = 0; c < 3; ++c) {
      row[c] = w[c];
      row[3 + c] = n[c];
    }
    btScalar* ang = &jacobian_[static_cast<std::size_t>((3 + r) * cols)];
    const btVector3 axis = frame_W_.getColumn(r);
    for (int c = 0; c < 3; ++c) ang[c] = axis[c];
  }
  // Joint columns: a revolute joint moves the pivot by top x p_L + bottom and turns by top (both in
  // the link frame), a prismatic one moves it by bottom.
  for (std::size_t k = 0; k < chain_.size(); ++k) {
    const btMultibodyLink& link = mb.getLink(chain_[k]);
    if (link.m_dofCount == 0) continue;
    const btMatrix3x3& R_LW = R_LW_[k];
    const btVector3 p_L = R_LW * (pivot_W_ - p_WL_[k]);
    btVector3 v_L = link.getAxisBottom(0);
    btVector3 w_L(0, 0, 0);
    if (link.m_jointType == btMultibodyLink::eRevolute) {
      w_L = link.getAxisTop(0);
      v_L += w_L.cross(p_L);
    }
    const btMatrix3x3 R_WL = R_LW.transpose();
    const btVector3 v_W = R_WL * v_L;
    const btVector3 w_W = R_WL * w_L;
    const int col = 6 + link.m_dofOffset;
    for (int r = 0; r < 3; ++r) {
      jacobian_[static_cast<std::size_t>(r * cols + col)] = v_W[r];
      jacobian_[static_cast<std::size_t>((3 + r) * cols + col)] = frame_W_.getColumn(r).dot(w_W);
    }
  }
}

void LinkWeldConstraint::createConstraintRows(btMultiBodyConstraintArray& constraint_rows,
                                              btMultiBodyJacobianData& data,
                                              const btContactSolverInfo& info_global) {
  update_rows();
  const btVector3 pivot_B = m_rigidBodyB->getCenterOfMassTransform() * m_pivotInB;
  const btMatrix3x3 frame_B = m_frameInB.transpose() * btMatrix3x3(m_rigidBodyB->getOrientation());
  const btMatrix3x3 relative = frame_W_.inverse() * frame_B;
  btVector3 angle_error;
  btGeneric6DofSpring2Constraint::matrixToEulerXYZ(relative, angle_error);
  for (int i = 0; i < kRows; ++i) {
    btMultiBodySolverConstraint& row = constraint_rows.expandNonInitializing();
    row.m_orgConstraint = this;
    row.m_orgDofIndex = i;
    row.m_relpos1CrossNormal.setValue(0, 0, 0);
    row.m_contactNormal1.setValue(0, 0, 0);
    row.m_relpos2CrossNormal.setValue(0, 0, 0);
    row.m_contactNormal2.setValue(0, 0, 0);
    row.m_angularComponentA.setValue(0, 0, 0);
    row.m_angularComponentB.setValue(0, 0, 0);
    row.m_solverBodyIdA = data.m_fixedBodyId;
    row.m_solverBodyIdB = m_rigidBodyB->getCompanionId();
    btScalar* jac = &jacobian_[static_cast<std::size_t>(i * jacobian_cols_)];
    btVector3 normal_lin(0, 0, 0);
    btVector3 normal_ang(0, 0, 0);
    if (i < 3) {
      normal_lin[i] = 1;
      const btScalar error = (pivot_W_ - pivot_B).dot(normal_lin);
      fillMultiBodyConstraint(row, data, jac, nullptr, normal_ang, normal_lin, pivot_W_, pivot_B,
                              error, info_global, -m_maxAppliedImpulse, m_maxAppliedImpulse);
    } else {
      normal_ang = frame_W_.getColumn(i % 3);
      fillMultiBodyConstraint(row, data, jac, nullptr, normal_ang, normal_lin, pivot_W_, pivot_B,
                              angle_error[i % 3], info_global, -m_maxAppliedImpulse,
                              m_maxAppliedImpulse, true);
    }
  }
}

}  // namespace tandem
