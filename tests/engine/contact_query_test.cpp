// World::contact_between: the per-pair normal force, friction force and contact points, against
// statics (a resting box carries its weight; on a slope friction carries m g sin(theta)), for
// rigid bodies, a link and a whole multibody, and without allocating.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "malloc_counter.hpp"
#include "tandem/engine/world.hpp"

namespace tandem {
namespace {

constexpr double kG = 9.81;

Eigen::Isometry3d pose(double x, double y, double z, double angle_about_y = 0.0) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle_about_y, Eigen::Vector3d::UnitY()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

void run(World& world, int steps) {
  for (int i = 0; i < steps; ++i) ASSERT_TRUE(world.step()) << world.status().to_string();
}

// At rest the contact impulses per step carry the weight exactly up to the solver's residual:
// 10 solver iterations on a resting box leave well under 1 % (the wrist tests use the same).
TEST(ContactQuery, ABoxRestingOnTheGroundCarriesItsWeight) {
  World world;
  const BodyHandle ground = world.add_ground();
  const double mass = 2.0;
  const BodyHandle box =
      world.add_box("box", Eigen::Vector3d(0.2, 0.1, 0.1), mass, pose(0.0, 0.0, 0.0501));
  const BodyHandle far =
      world.add_box("far", Eigen::Vector3d(0.1, 0.1, 0.1), mass, pose(2.0, 0.0, 0.0501));
  run(world, 1000);
  const ContactSummary c = world.contact_between(box, ground);
  EXPECT_NEAR(c.normal_force_n, mass * kG, 0.01 * mass * kG);
  EXPECT_LT(c.friction_force_W.norm(), 0.01 * mass * kG);
  EXPECT_LT((c.force_on_a_W - Eigen::Vector3d(0.0, 0.0, mass * kG)).norm(), 0.01 * mass * kG);
  // A face on a plane: Bullet keeps up to 4 manifold points, on the box's bottom face (z = 0
  // within the settling penetration, a few tenths of a millimetre).
  ASSERT_GE(c.num_points, 3);
  for (int k = 0; k < std::min(c.num_points, ContactSummary::kMaxPoints); ++k) {
    EXPECT_NEAR(c.points_W[static_cast<std::size_t>(k)].z(), 0.0, 2e-3);
    EXPECT_LE(std::abs(c.points_W[static_cast<std::size_t>(k)].x()), 0.1 + 1e-3);
  }
  // The other way round: the same normal force, the force on the ground opposite.
  const ContactSummary back = world.contact_between(ground, box);
  EXPECT_EQ(back.normal_force_n, c.normal_force_n);
  EXPECT_LT((back.force_on_a_W + c.force_on_a_W).norm(), 1e-12);
  // Bodies that do not touch: nothing.
  const ContactSummary none = world.contact_between(box, far);
  EXPECT_EQ(none.num_points, 0);
  EXPECT_EQ(none.normal_force_n, 0.0);
  EXPECT_TRUE(none.force_on_a_W.isZero(0.0));
}

// A box at rest on a static plank tilted by theta below the friction angle (tan 10 deg = 0.18 <
// friction 0.5): the normal force is m g cos(theta), friction m g sin(theta) up the slope, and
// together they carry the weight. 2 % for the slow creep Bullet's friction cone allows.
TEST(ContactQuery, OnASlopeFrictionCarriesTheDownhillWeight) {
  World world;
  const double theta = 10.0 * std::numbers::pi / 180.0;
  const double mass = 1.5;
  const BodyHandle plank =
      world.add_box("plank", Eigen::Vector3d(1.0, 0.4, 0.02), 0.0, pose(0.0, 0.0, 0.5, theta));
  // The box's centre 0.06 m above the plank's top face, along the plank's normal.
  const Eigen::Isometry3d X_WPlank = pose(0.0, 0.0, 0.5, theta);
  const BodyHandle box =
      world.add_box("box", Eigen::Vector3d(0.1, 0.1, 0.1), mass, X_WPlank * pose(0.0, 0.0, 0.0601));
  run(world, 1500);
  const ContactSummary c = world.contact_between(box, plank);
  const double weight = mass * kG;
  EXPECT_NEAR(c.normal_force_n, weight * std::cos(theta), 0.02 * weight);
  EXPECT_NEAR(c.friction_force_W.norm(), weight * std::sin(theta), 0.02 * weight);
  EXPECT_LT((c.force_on_a_W - Eigen::Vector3d(0.0, 0.0, weight)).norm(), 0.02 * weight);
  // Friction acts along the slope, uphill: perpendicular to the plank's normal, rising.
  const Eigen::Vector3d normal_W = X_WPlank.linear().col(2);
  EXPECT_LT(std::abs(c.friction_force_W.normalized().dot(normal_W)), 1e-6);
  EXPECT_GT(c.friction_force_W.z(), 0.0);
}

// A plate resting on the hand of a two-link arm: the pair (plate, hand link) and (plate, whole
// arm) carry the plate's weight; (plate, upper arm link) carries nothing. Querying allocates
// nothing.
TEST(ContactQuery, LinksAndWholeMultibodiesAreBodiesToo) {
  const UrdfModel model =
      load_urdf(std::filesystem::path(TANDEM_SOURCE_DIR) / "tests/engine/data/arm2.urdf");
  World world;
  const MultiBodyHandle h = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
  MultiBody& arm = world.multibody(h);
  const Eigen::Vector2d q0(0.4, -0.4);  // the hand level
  arm.set_joint_positions(q0);
  const int hand = arm.link_index("hand");
  const int upper = arm.link_index("upper");
  ASSERT_GE(upper, 0);
  const double mass = 1.0;
  const BodyHandle plate = world.add_box("plate", Eigen::Vector3d(0.06, 0.06, 0.02), mass,
                                         arm.link_pose(hand) * pose(0.04, 0.0, 0.0201));
  for (int i = 0; i < 2000; ++i) {
    arm.add_joint_torques(1000.0 * (q0 - arm.joint_positions()) - 20.0 * arm.joint_velocities());
    ASSERT_TRUE(world.step()) << world.status().to_string();
  }
  const ContactSummary link = world.contact_between(plate, BodyRef(h, hand));
  const ContactSummary whole = world.contact_between(plate, h);
  EXPECT_NEAR(link.normal_force_n, mass * kG, 0.01 * mass * kG);
  EXPECT_NEAR(link.force_on_a_W.z(), mass * kG, 0.01 * mass * kG);
  EXPECT_EQ(whole.normal_force_n, link.normal_force_n);
  EXPECT_EQ(whole.num_points, link.num_points);
  EXPECT_EQ(world.contact_between(plate, BodyRef(h, upper)).num_points, 0);

  if (test::kMallocCounterEnabled) {
    const test::MallocCounter counter;
    double sum = 0.0;
    for (int i = 0; i < 100; ++i) sum += world.contact_between(plate, h).normal_force_n;
    EXPECT_EQ(counter.count(), 0);
    EXPECT_GT(sum, 0.0);
  }
}

}  // namespace
}  // namespace tandem
