// LinkWeldConstraint against the Bullet constraint it replaces: for random configurations of
// ARMAR-III (fixed base) and a floating KUKA LWR its frames and Jacobian rows equal Bullet's own
// localPosToWorld / localFrameToWorld / fillConstraintJacobianMultiDof, and the six solver rows it
// creates (Jacobians, unit-impulse responses, effective masses, right-hand sides, limits) equal
// those of btMultiBodyFixedConstraint for the same weld.
#include "tandem/engine/link_weld_constraint.hpp"

#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <btBulletDynamicsCommon.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "tandem/engine/world.hpp"

namespace tandem {
namespace {

const std::filesystem::path kSource = TANDEM_SOURCE_DIR;

// Both sides are double-precision products of the same ~15 rotations along the chain, in a
// different order: they agree to a few 1e-16 per unit of magnitude. 1e-12 leaves room for the
// ~1 m lever arms and still catches any wrong sign, axis or offset (those are O(0.1)).
constexpr double kTolerance = 1e-12;

double max_abs_difference(const btScalar* a, const btScalar* b, int n) {
  double m = 0.0;
  for (int i = 0; i < n; ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

double max_abs_difference(const btVector3& a, const btVector3& b) {
  return std::max({std::abs(a.x() - b.x()), std::abs(a.y() - b.y()), std::abs(a.z() - b.z())});
}

struct Case {
  const char* urdf;
  bool fixed_base;
  std::vector<const char*> links;  // links to weld
};

const Case kArmar3{"robots/armar3/armar3.urdf", true, {"right_hand", "left_hand", "right_tcp"}};
const Case kFloatingLwr{"robots/lwr/lwr.urdf", false, {"lwr_flange", "lwr_link_4", "lwr_tcp"}};

struct Robot {
  explicit Robot(const Case& c) {
    const UrdfModel urdf = load_urdf(kSource / c.urdf);
    const bool fixed_base = c.fixed_base;
    Eigen::Isometry3d X_WBase = Eigen::Isometry3d::Identity();
    X_WBase.translation() = Eigen::Vector3d(0.3, -0.2, 0.1);
    X_WBase.linear() =
        Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()).toRotationMatrix();
    handle = world.add_multibody(urdf, X_WBase, fixed_base);
    box_shape = std::make_unique<btBoxShape>(btVector3(0.15, 0.1, 0.1));
    btVector3 inertia;
    box_shape->calculateLocalInertia(2.0, inertia);
    box = std::make_unique<btRigidBody>(2.0, nullptr, box_shape.get(), inertia);
  }
  MultiBody& robot() { return world.multibody(handle); }
  void randomize(std::mt19937_64& rng) {
    const UrdfModel& model = robot().model();
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    Eigen::VectorXd q(robot().num_dofs());
    for (int k = 0; k < q.size(); ++k) {
      const UrdfJoint* joint = nullptr;
      for (const UrdfJoint& j : model.joints) {
        if (j.name == robot().dof_name(k)) joint = &j;
      }
      const double lo = std::max(joint->lower, -2.0);
      const double hi = std::min(joint->upper, 2.0);
      q[k] = lo + (hi - lo) * unit(rng);
    }
    robot().set_joint_positions(q);
    Eigen::VectorXd qd(q.size());
    for (int k = 0; k < qd.size(); ++k) qd[k] = 2.0 * unit(rng) - 1.0;
    robot().set_joint_velocities(qd);
    // The box a few millimetres and degrees away from the weld, moving: non-zero error terms.
    btTransform X_WBox;
    X_WBox.setOrigin(btVector3(0.5 + 0.01 * unit(rng), 0.1, 1.0));
    X_WBox.setRotation(btQuaternion(btVector3(1, 2, 3).normalized(), 0.05 * unit(rng)));
    box->setCenterOfMassTransform(X_WBox);
    box->setLinearVelocity(btVector3(0.1, -0.2, 0.05));
    box->setAngularVelocity(btVector3(0.3, 0.1, -0.2));
  }

  World world;
  MultiBodyHandle handle;
  std::unique_ptr<btBoxShape> box_shape;
  std::unique_ptr<btRigidBody> box;
};

const btVector3 kPivot(0.02, -0.03, 0.11);
const btMatrix3x3 kFrame(btQuaternion(btVector3(0.3, -1.0, 0.4).normalized(), 0.7));

class LinkWeldTest : public ::testing::TestWithParam<Case> {};

TEST_P(LinkWeldTest, FramesAndJacobianEqualBulletsForRandomConfigurations) {
  Robot scene(GetParam());
  btMultiBody& mb = scene.robot().bullet();
  std::mt19937_64 rng(GetParam().fixed_base ? 21 : 22);
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_m;
  for (const char* hand : GetParam().links) {
    const int link = MultiBody::bullet_link(scene.robot().link_index(hand));
    ASSERT_GE(link, 0) << hand;
    LinkWeldConstraint weld(&mb, link, scene.box.get(), kPivot, btVector3(0, 0, 0), kFrame,
                            btMatrix3x3::getIdentity());
    const int cols = weld.jacobian_cols();
    ASSERT_EQ(cols, 6 + mb.getNumDofs());
    std::vector<btScalar> expected(static_cast<std::size_t>(cols));
    for (int trial = 0; trial < 10; ++trial) {
      scene.randomize(rng);
      weld.update_rows();
      SCOPED_TRACE(std::string(hand) + ", trial " + std::to_string(trial));
      EXPECT_LT(max_abs_difference(weld.pivot_world(), mb.localPosToWorld(link, kPivot)),
                kTolerance);
      const btMatrix3x3 frame = mb.localFrameToWorld(link, kFrame);
      for (int c = 0; c < 3; ++c) {
        EXPECT_LT(max_abs_difference(weld.frame_world().getColumn(c), frame.getColumn(c)),
                  kTolerance);
      }
      for (int row = 0; row < 6; ++row) {
        btVector3 normal_lin(0, 0, 0);
        btVector3 normal_ang(0, 0, 0);
        if (row < 3) {
          normal_lin[row] = 1;
        } else {
          normal_ang = frame.getColumn(row - 3);
        }
        mb.fillConstraintJacobianMultiDof(link, weld.pivot_world(), normal_ang, normal_lin,
                                          expected.data(), scratch_r, scratch_v, scratch_m);
        EXPECT_LT(max_abs_difference(weld.jacobian_row(row), expected.data(), cols), kTolerance)
            << "row " << row;
      }
    }
  }
}

// The six solver rows of a constraint, created against a solver-body pool holding the box.
struct Rows {
  btMultiBodyConstraintArray rows;
  btMultiBodyJacobianData data;
  btAlignedObjectArray<btSolverBody> pool;
};

void create_rows(btMultiBodyConstraint& constraint, btMultiBody& mb, btRigidBody& box, Rows& out) {
  // Only the body pointer and the transform are read while rows are created; the rest is zeroed.
  btSolverBody body;
  const btVector3 zero(0, 0, 0);
  body.m_worldTransform.setIdentity();
  body.m_deltaLinearVelocity = zero;
  body.m_deltaAngularVelocity = zero;
  body.m_angularFactor = zero;
  body.m_linearFactor = zero;
  body.m_invMass = zero;
  body.m_pushVelocity = zero;
  body.m_turnVelocity = zero;
  body.m_linearVelocity = zero;
  body.m_angularVelocity = zero;
  body.m_externalForceImpulse = zero;
  body.m_externalTorqueImpulse = zero;
  body.m_originalBody = nullptr;
  btSolverBody fixed = body;
  body.m_originalBody = &box;
  body.m_worldTransform = box.getCenterOfMassTransform();
  out.pool.push_back(body);
  fixed.m_worldTransform.setIdentity();
  out.pool.push_back(fixed);
  box.setCompanionId(0);
  mb.setCompanionId(-1);
  out.data.m_solverBodyPool = &out.pool;
  out.data.m_fixedBodyId = 1;
  btContactSolverInfo info;
  info.m_timeStep = 1e-3;
  constraint.createConstraintRows(out.rows, out.data, info);
}

TEST_P(LinkWeldTest, SolverRowsEqualThoseOfBulletsFixedConstraint) {
  Robot scene(GetParam());
  btMultiBody& mb = scene.robot().bullet();
  std::mt19937_64 rng(GetParam().fixed_base ? 31 : 32);
  const int link = MultiBody::bullet_link(scene.robot().link_index(GetParam().links[0]));
  LinkWeldConstraint weld(&mb, link, scene.box.get(), kPivot, btVector3(0, 0, 0), kFrame,
                          btMatrix3x3::getIdentity());
  btMultiBodyFixedConstraint reference(&mb, link, scene.box.get(), kPivot, btVector3(0, 0, 0),
                                       kFrame, btMatrix3x3::getIdentity());
  weld.setMaxAppliedImpulse(1e6);
  reference.setMaxAppliedImpulse(1e6);
  const int cols = 6 + mb.getNumDofs();
  for (int trial = 0; trial < 10; ++trial) {
    scene.randomize(rng);
    SCOPED_TRACE("trial " + std::to_string(trial));
    Rows ours;
    Rows theirs;
    create_rows(weld, mb, *scene.box, ours);
    create_rows(reference, mb, *scene.box, theirs);
    ASSERT_EQ(ours.rows.size(), 6);
    ASSERT_EQ(theirs.rows.size(), 6);
    for (int r = 0; r < 6; ++r) {
      const btMultiBodySolverConstraint& a = ours.rows[r];
      const btMultiBodySolverConstraint& b = theirs.rows[r];
      SCOPED_TRACE("row " + std::to_string(r));
      EXPECT_EQ(a.m_orgDofIndex, b.m_orgDofIndex);
      EXPECT_LT(max_abs_difference(&ours.data.m_jacobians[a.m_jacAindex],
                                   &theirs.data.m_jacobians[b.m_jacAindex], cols),
                kTolerance);
      // Unit-impulse responses scale with the inverse inertia (~1e3 for the hand links).
      EXPECT_LT(max_abs_difference(&ours.data.m_deltaVelocitiesUnitImpulse[a.m_jacAindex],
                                   &theirs.data.m_deltaVelocitiesUnitImpulse[b.m_jacAindex], cols),
                1e-9);
      EXPECT_NEAR(a.m_jacDiagABInv, b.m_jacDiagABInv, 1e-12 * std::abs(b.m_jacDiagABInv));
      EXPECT_NEAR(a.m_rhs, b.m_rhs, 1e-10 * std::max(1.0, std::abs(b.m_rhs)));
      EXPECT_NEAR(a.m_rhsPenetration, b.m_rhsPenetration, 1e-10);
      EXPECT_LT(max_abs_difference(a.m_relpos2CrossNormal, b.m_relpos2CrossNormal), kTolerance);
      EXPECT_LT(max_abs_difference(a.m_contactNormal2, b.m_contactNormal2), kTolerance);
      EXPECT_LT(max_abs_difference(a.m_angularComponentB, b.m_angularComponentB), 1e-10);
      EXPECT_EQ(a.m_lowerLimit, b.m_lowerLimit);
      EXPECT_EQ(a.m_upperLimit, b.m_upperLimit);
      EXPECT_EQ(a.m_solverBodyIdB, b.m_solverBodyIdB);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, LinkWeldTest, ::testing::Values(kArmar3, kFloatingLwr),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           return param_info.param.fixed_base ? std::string("armar3_fixed_base")
                                                              : std::string("lwr_floating_base");
                         });

TEST(LinkWeldConstraint, RejectsALinkOutOfRange) {
  Robot scene(kArmar3);
  btMultiBody& mb = scene.robot().bullet();
  EXPECT_THROW(LinkWeldConstraint(&mb, mb.getNumLinks(), scene.box.get(), kPivot,
                                  btVector3(0, 0, 0), kFrame, btMatrix3x3::getIdentity()),
               std::invalid_argument);
}

}  // namespace
}  // namespace tandem
