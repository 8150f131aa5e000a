// MultiBody: names and indices, joint state round trips, link and centre-of-mass poses against
// the URDF written out by hand (the planar arm of tests/engine/data/arm2.urdf), subtrees, a
// placed base, and bad sizes.
#include "tandem/engine/multibody.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/world.hpp"

namespace tandem {
namespace {

UrdfModel arm2() {
  return load_urdf(std::filesystem::path(TANDEM_SOURCE_DIR) / "tests/engine/data/arm2.urdf");
}

// Poses of size ~1 m composed from a few rotations: rounding near 1e-16, asserted at 1e-12.
constexpr double kPoseTolerance = 1e-12;

TEST(MultiBody, NamesAndIndicesFollowTheUrdf) {
  const UrdfModel model = arm2();
  World world;
  const MultiBody& arm =
      world.multibody(world.add_multibody(model, Eigen::Isometry3d::Identity(), true, "arm"));
  EXPECT_EQ(arm.name(), "arm");
  EXPECT_EQ(arm.num_links(), 5);
  EXPECT_EQ(arm.num_dofs(), 2);  // the fixed wrist and hand mount carry no dof
  EXPECT_EQ(arm.link_index("base"), 0);
  EXPECT_EQ(arm.link_index("hand"), model.link_index("hand"));
  EXPECT_EQ(arm.link_index("nope"), -1);
  EXPECT_EQ(arm.dof_index("shoulder"), 0);
  EXPECT_EQ(arm.dof_index("elbow"), 1);
  EXPECT_EQ(arm.dof_index("wrist"), -1);  // fixed
  EXPECT_EQ(arm.dof_name(1), "elbow");
  const int upper = arm.link_index("upper");
  const int hand = arm.link_index("hand");
  const int flange = arm.link_index("flange");
  EXPECT_TRUE(arm.is_in_subtree(hand, upper));
  EXPECT_TRUE(arm.is_in_subtree(hand, hand));
  EXPECT_TRUE(arm.is_in_subtree(hand, flange));
  EXPECT_FALSE(arm.is_in_subtree(upper, hand));
  EXPECT_TRUE(arm.is_in_subtree(upper, 0));
}

// Both joints turn about y: at q = (a, b) the elbow sits at 0.4 m along the upper arm turned by
// a, and the flange 0.3 m further along the forearm turned by a + b (a rotation about +y by
// theta takes x to (cos theta, 0, -sin theta)). The base stands at X_WB.
TEST(MultiBody, LinkPosesAreTheUrdfKinematicsAtThePlacedBase) {
  const UrdfModel model = arm2();
  World world;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WB.translation() = Eigen::Vector3d(0.3, -0.2, 0.1);
  MultiBody& arm = world.multibody(world.add_multibody(model, X_WB, true));
  const double a = 0.6;
  const double b = -1.1;
  arm.set_joint_positions(Eigen::Vector2d(a, b));
  auto along = [](double theta) { return Eigen::Vector3d(std::cos(theta), 0.0, -std::sin(theta)); };
  const Eigen::Vector3d p_shoulder_B(0.0, 0.0, 0.5);
  const Eigen::Vector3d p_elbow_B = p_shoulder_B + 0.4 * along(a);
  const Eigen::Vector3d p_flange_B = p_elbow_B + 0.3 * along(a + b);
  const Eigen::Matrix3d R_B_fore = Eigen::AngleAxisd(a + b, Eigen::Vector3d::UnitY()).matrix();
  const int fore = arm.link_index("fore");
  const int hand = arm.link_index("hand");
  EXPECT_LT((arm.base_pose().matrix() - X_WB.matrix()).cwiseAbs().maxCoeff(), kPoseTolerance);
  EXPECT_LT((arm.link_pose(fore).translation() - X_WB * p_elbow_B).norm(), kPoseTolerance);
  EXPECT_LT((arm.link_pose(fore).linear() - X_WB.linear() * R_B_fore).cwiseAbs().maxCoeff(),
            kPoseTolerance);
  EXPECT_LT((arm.link_pose(hand).translation() - X_WB * p_flange_B).norm(), kPoseTolerance);
  // The hand's centre of mass is 0.04 m along the hand's x: com_pose and com_to_link agree.
  const Eigen::Vector3d p_com_W = arm.link_pose(hand) * Eigen::Vector3d(0.04, 0.0, 0.0);
  EXPECT_LT((arm.com_pose(hand).translation() - p_com_W).norm(), kPoseTolerance);
  EXPECT_LT(((arm.com_pose(hand) * arm.com_to_link(hand)).matrix() - arm.link_pose(hand).matrix())
                .cwiseAbs()
                .maxCoeff(),
            kPoseTolerance);
}

TEST(MultiBody, JointStateRoundTripsAndBadSizesAreErrors) {
  const UrdfModel model = arm2();
  World world;
  MultiBody& arm = world.multibody(world.add_multibody(model, Eigen::Isometry3d::Identity(), true));
  arm.set_joint_positions(Eigen::Vector2d(0.25, -0.5));
  arm.set_joint_velocities(Eigen::Vector2d(1.5, -2.0));
  EXPECT_EQ(arm.joint_positions(), Eigen::Vector2d(0.25, -0.5));
  EXPECT_EQ(arm.joint_velocities(), Eigen::Vector2d(1.5, -2.0));
  Eigen::VectorXd q(2);
  arm.joint_positions(q);
  EXPECT_EQ(q, Eigen::Vector2d(0.25, -0.5));
  // The frame origin of the forearm moves with the shoulder rate about y at 0.4 m: |v| = 0.6 m/s.
  Eigen::Vector3d v_W;
  Eigen::Vector3d w_W;
  arm.link_velocity(arm.link_index("fore"), v_W, w_W);
  EXPECT_NEAR(v_W.norm(), 0.4 * 1.5, 1e-12);
  EXPECT_LT((w_W - Eigen::Vector3d(0.0, 1.5 - 2.0, 0.0)).norm(), 1e-12);
  EXPECT_THROW(arm.set_joint_positions(Eigen::Vector3d::Zero()), InputError);
}

TEST(MultiBody, AFloatingBaseMovesWhereItIsPut) {
  const UrdfModel model =
      load_urdf(std::filesystem::path(TANDEM_SOURCE_DIR) / "tests/engine/data/mesh_crate.urdf");
  World world;
  MultiBody& crate =
      world.multibody(world.add_multibody(model, Eigen::Isometry3d::Identity(), false));
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1.0, 1.0, 0.0).normalized()).matrix();
  X.translation() = Eigen::Vector3d(1.0, 2.0, 3.0);
  crate.set_base_pose(X);
  EXPECT_LT((crate.base_pose().matrix() - X.matrix()).cwiseAbs().maxCoeff(), kPoseTolerance);
}

}  // namespace
}  // namespace tandem
