// World::step, the F/T sensors, link velocities, kinematics refreshes and the sensor noise model
// allocate nothing once a scene has warmed up: malloc is counted
// (tests/support/malloc_counter.hpp), which covers operator new, Eigen and Bullet's btAlignedAlloc
// alike. Bullet's arrays grow only when contacts or constraints increase; the warm-up lets them
// reach their size.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "malloc_counter.hpp"
#include "tandem/engine/ft_noise.hpp"
#include "tandem/engine/world.hpp"

namespace tandem {
namespace {

Eigen::Isometry3d translation(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

TEST(NoAllocation, WorldStepWithTwoRobotsGraspsSensorsContactsAndACloth) {
  const UrdfModel model =
      load_urdf(std::filesystem::path(TANDEM_SOURCE_DIR) / "tests/engine/data/arm2.urdf");
  World world;
  world.add_ground();
  // Two arms facing each other 1.2 m apart, each with a wrist sensor; the left one holds a box,
  // the right one a bar from which a cloth hangs onto the floor.
  const MultiBodyHandle left =
      world.add_multibody(model, Eigen::Isometry3d::Identity(), true, "left");
  Eigen::Isometry3d X_WRight = translation(1.2, 0.0, 0.0);
  X_WRight.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const MultiBodyHandle right = world.add_multibody(model, X_WRight, true, "right");
  const Eigen::Vector2d q0(0.5, -0.9);
  std::vector<MultiBody*> arms = {&world.multibody(left), &world.multibody(right)};
  for (MultiBody* arm : arms) arm->set_joint_positions(q0);
  const int hand = arms[0]->link_index("hand");
  const BodyHandle box = world.add_box("box", Eigen::Vector3d(0.1, 0.1, 0.1), 2.0,
                                       arms[0]->link_pose(hand) * translation(0.04, 0.0, -0.07));
  world.make_grasp(left, hand, box);
  const Eigen::Vector3d p_bar = arms[1]->link_pose(hand) * Eigen::Vector3d(0.04, 0.0, -0.04);
  const BodyHandle bar = world.add_box("bar", Eigen::Vector3d(0.02, 0.3, 0.02), 0.1,
                                       translation(p_bar.x(), p_bar.y(), p_bar.z()));
  world.make_grasp(right, hand, bar);
  SoftPatchParams cloth;
  cloth.corner00_W = p_bar + Eigen::Vector3d(0.0, -0.15, -0.011);
  cloth.corner01_W = p_bar + Eigen::Vector3d(0.0, 0.15, -0.011);
  cloth.corner10_W = cloth.corner00_W + Eigen::Vector3d(0.0, 0.0, -0.3);
  cloth.corner10_W.z() = 0.01;
  cloth.nodes_x = 6;
  cloth.nodes_y = 4;
  cloth.mass_kg = 0.2;
  cloth.damping = 0.05;
  const SoftBodyHandle patch = world.add_soft_patch("cloth", cloth);
  world.anchor_soft_node(patch, cloth.corner00_W, bar);
  world.anchor_soft_node(patch, cloth.corner01_W, bar);
  world.add_box("crate", Eigen::Vector3d(0.2, 0.2, 0.2), 1.0, translation(0.6, 0.6, 0.1));
  const SensorHandle sensors[] = {
      world.add_ft_sensor(left, hand, Eigen::Isometry3d::Identity()),
      world.add_ft_sensor(right, arms[1]->link_index("flange"), Eigen::Isometry3d::Identity())};
  Eigen::VectorXd q(2), qd(2), tau(2);
  Eigen::Vector3d v_W;
  Eigen::Vector3d w_W;
  double sum = 0.0;
  auto step = [&] {
    for (MultiBody* arm : arms) {
      arm->joint_positions(q);
      arm->joint_velocities(qd);
      tau = 1000.0 * (q0 - q) - 20.0 * qd;
      arm->add_joint_torques(tau);
    }
    const bool ok = world.step();
    for (SensorHandle s : sensors) sum += world.sensor_wrench(s)[2];
    for (MultiBody* arm : arms) {
      arm->link_velocity(hand, v_W, w_W);
      sum += v_W.z() + w_W.y();
      arm->joint_positions(q);
      arm->set_joint_positions(q);  // same state; runs the kinematics refresh
    }
    sum += world.soft_node_position(patch, 3).z();
    return ok;
  };
  for (int i = 0; i < 500; ++i) ASSERT_TRUE(step()) << world.status().to_string();
  bool ok = true;
  const long mallocs = test::count_mallocs([&] {
    for (int i = 0; i < 500; ++i) ok = step() && ok;
  });
  EXPECT_TRUE(ok) << world.status().to_string();
  EXPECT_EQ(mallocs, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

// A cloth dragged 1 m over a table by a bar it is anchored to: Bullet builds its soft-rigid
// distance field cell by cell as the nodes reach new parts of the table (0.75 m cells), so the
// drag allocates, unless prepare_soft_contacts() built the table's cells before.
long mallocs_dragging_a_cloth(bool prepared) {
  World world;
  world.add_ground();
  const double top_m = 0.5;
  world.add_box("table", Eigen::Vector3d(2.5, 1.0, top_m), 0.0, translation(0.5, 0.0, 0.5 * top_m));
  const BodyHandle bar = world.add_box("bar", Eigen::Vector3d(0.04, 0.4, 0.02), 0.5,
                                       translation(-0.5, 0.0, top_m + 0.011));
  SoftPatchParams cloth;
  cloth.corner00_W = Eigen::Vector3d(-0.5, -0.2, top_m + 0.006);
  cloth.corner10_W = Eigen::Vector3d(-0.1, -0.2, top_m + 0.006);
  cloth.corner01_W = Eigen::Vector3d(-0.5, 0.2, top_m + 0.006);
  cloth.nodes_x = 5;
  cloth.nodes_y = 5;
  cloth.mass_kg = 0.3;
  const SoftBodyHandle patch = world.add_soft_patch("cloth", cloth);
  for (int k = 0; k < 5; ++k) {
    world.anchor_soft_node(patch, Eigen::Vector3d(-0.5, -0.2 + 0.1 * k, top_m + 0.006), bar);
  }
  if (prepared) world.prepare_soft_contacts(patch);
  // Settle, then drag along x at 0.5 m/s for 2 s.
  for (int i = 0; i < 300; ++i) EXPECT_TRUE(world.step()) << world.status().to_string();
  double sum = 0.0;
  const long mallocs = test::count_mallocs([&] {
    for (int i = 0; i < 2000; ++i) {
      world.set_body_velocity(bar, Eigen::Vector3d(0.5, 0.0, 0.0), Eigen::Vector3d::Zero());
      world.step();
      sum += world.soft_node_position(patch, 12).x();
    }
  });
  EXPECT_TRUE(world.status().is_ok()) << world.status().to_string();
  // The cloth went along, over the table.
  EXPECT_GT(world.soft_node_position(patch, 12).x(), 0.5);
  EXPECT_GT(world.soft_node_position(patch, 12).z(), top_m);
  EXPECT_TRUE(std::isfinite(sum));
  return mallocs;
}

TEST(NoAllocation, ASoftPatchPreparedForItsContactsMovesWithoutAllocating) {
  if (!test::kMallocCounterEnabled) {
    GTEST_SKIP() << "malloc is not countable under AddressSanitizer";
  }
  EXPECT_GT(mallocs_dragging_a_cloth(false), 0);
  EXPECT_EQ(mallocs_dragging_a_cloth(true), 0);
}

TEST(NoAllocation, CounterSeesAllocations) {
  if (!test::kMallocCounterEnabled)
    GTEST_SKIP() << "malloc is not countable under AddressSanitizer";
  const long mallocs = test::count_mallocs([] {
    std::vector<double> v(100, 1.0);
    volatile double sink = v[50];
    (void)sink;
  });
  EXPECT_EQ(mallocs, 1);
}

TEST(NoAllocation, FtNoiseApply) {
  FtNoiseParams p;
  p.force_noise_std_n = 0.1;
  p.dropout_probability = 0.1;
  p.spike_probability = 0.1;
  p.spike_force_n = 5.0;
  FtNoiseModel model(p);
  std::mt19937_64 rng(3);
  Eigen::Matrix<double, 6, 1> w = Eigen::Matrix<double, 6, 1>::Ones();
  double sum = 0.0;
  const long mallocs = test::count_mallocs([&] {
    for (int i = 0; i < 1000; ++i) sum += model.apply(w, rng).wrench_S[0];
  });
  EXPECT_EQ(mallocs, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

// A prepared grasp is engaged and released during the run without allocating, the first time
// included: in a fresh world the first engagement happens inside a run's loop (a task's grasp
// phase), so the warm-up covers no weld.
TEST(NoAllocation, PreparedGraspsEngageAndReleaseWithoutAllocating) {
  const UrdfModel model =
      load_urdf(std::filesystem::path(TANDEM_SOURCE_DIR) / "tests/engine/data/arm2.urdf");
  World world;
  world.add_ground();
  const MultiBodyHandle arm = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
  world.multibody(arm).set_joint_positions(Eigen::Vector2d(0.5, -0.9));
  const int hand = world.multibody(arm).link_index("hand");
  const BodyHandle box =
      world.add_box("box", Eigen::Vector3d(0.1, 0.1, 0.1), 2.0,
                    world.multibody(arm).link_pose(hand) * translation(0.04, 0.0, -0.07));
  const GraspHandle grasp = world.prepare_grasp(arm, hand, box);
  // Warm-up without the weld: the box falls and lands (contacts reach their size).
  for (int i = 0; i < 300; ++i) ASSERT_TRUE(world.step());
  const long allocations = test::count_mallocs([&] {
    for (int cycle = 0; cycle < 3; ++cycle) {
      world.engage(grasp);
      for (int i = 0; i < 20; ++i) world.step();
      world.release(grasp);
      for (int i = 0; i < 20; ++i) world.step();
    }
  });
  EXPECT_EQ(allocations, 0);
  ASSERT_EQ(world.events().size(), 6U);
  EXPECT_EQ(world.events()[0].text, "grasp arm2.hand box");
  EXPECT_EQ(world.events()[1].text, "release arm2.hand box");
}

}  // namespace
}  // namespace tandem
