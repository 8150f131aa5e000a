#include "tandem/engine/geometry_scene.hpp"

#include <gtest/gtest.h>

#include "tandem/engine/triangle_mesh.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

std::filesystem::path mesh_file(const std::string& name) {
  return std::filesystem::path(TANDEM_SOURCE_DIR) / "meshes" / name;
}

// FCL's GJK/EPA iterate to about 1e-6 m; exact answers below are met to that tolerance.
constexpr double kTol = 1e-6;

TEST(GeometryScene, BoxDistanceAndNearestPoints) {
  GeometryScene scene;
  const int a = scene.add_box("a", Eigen::Vector3d(1, 1, 1), at(0, 0, 0));
  const int b = scene.add_box("b", Eigen::Vector3d(1, 1, 1), at(3, 0.2, 0));
  const DistanceResult d = scene.distance(a, b);
  EXPECT_NEAR(d.distance_m, 2.0, kTol);
  EXPECT_NEAR(d.p_W_a.x(), 0.5, kTol);
  EXPECT_NEAR(d.p_W_b.x(), 2.5, kTol);
  EXPECT_FALSE(scene.in_contact(a, b));
  scene.set_pose(b, at(0.9, 0, 0));
  EXPECT_TRUE(scene.in_contact(a, b));
  EXPECT_EQ(scene.find("b"), b);
}

TEST(GeometryScene, MeshesShareOneBvh) {
  const auto cup = load_mesh(mesh_file("cup.obj"));
  const auto bvh = make_mesh_bvh(*cup);
  GeometryScene scene;
  const int a = scene.add_mesh("cup_a", bvh, at(0, 0, 0));
  const int b = scene.add_mesh("cup_b", bvh, at(0.2, 0, 0));
  EXPECT_EQ(bvh.use_count(), 3);  // the two objects hold the same model
  // Both cups have a vertex on +x / -x at radius 0.04 m: the gap is 0.2 - 0.08 m.
  EXPECT_NEAR(scene.distance(a, b).distance_m, 0.12, kTol);
  scene.set_pose(b, at(0.0, 0.0, 0.5));
  // Stacked with a gap: bottom of b at z = 0.5, rim of a at z = 0.1.
  EXPECT_NEAR(scene.distance(a, b).distance_m, 0.4, kTol);
}

TEST(GeometryScene, PairsWithinPrunesFarPairs) {
  GeometryScene scene;
  for (int i = 0; i < 10; ++i) {
    std::string name = "sphere";  // appended, not operator+: GCC 12 -Wrestrict false positive
    name += std::to_string(i);
    scene.add_sphere(name, 0.1, at(i * 1.0, 0, 0));
  }
  int queries = 0;
  const std::vector<ProximityPair> pairs = scene.pairs_within(0.85, &queries);
  ASSERT_EQ(pairs.size(), 9u);  // neighbours are 0.8 m apart, the next ones 1.8 m
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(pairs[static_cast<std::size_t>(i)].a, i);
    EXPECT_EQ(pairs[static_cast<std::size_t>(i)].b, i + 1);
    EXPECT_NEAR(pairs[static_cast<std::size_t>(i)].distance_m, 0.8, kTol);
  }
  // Of the 45 pairs only the 9 with nearby bounding boxes reach the exact query.
  EXPECT_EQ(queries, 9);
  EXPECT_TRUE(scene.pairs_within(0.5).empty());
}

TEST(GeometryScene, BadInput) {
  GeometryScene scene;
  scene.add_sphere("s", 0.1, at(0, 0, 0));
  try {
    scene.add_box("s", Eigen::Vector3d(1, 1, 1), at(0, 0, 0));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "geometry scene: name 's' is already used");
  }
  EXPECT_THROW(scene.add_sphere("t", -1.0, at(0, 0, 0)), InputError);
}

}  // namespace
}  // namespace tandem
