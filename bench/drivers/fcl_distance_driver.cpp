// Fixed work: FCL distance between the round pot and the bowl (BVHs built once), 200 queries
// with the bowl moved along a line, as bench_engine's fcl/distance_mesh_pair times one.
#include <filesystem>

#include "driver_support.hpp"
#include "tandem/engine/geometry_scene.hpp"
#include "tandem/engine/triangle_mesh.hpp"

int main() {
  using namespace tandem;
  const std::filesystem::path meshes = std::filesystem::path(TANDEM_SOURCE_DIR) / "meshes";
  GeometryScene scene;
  Eigen::Isometry3d X_WBowl = Eigen::Isometry3d::Identity();
  X_WBowl.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const int pot = scene.add_mesh("pot", make_mesh_bvh(*load_mesh(meshes / "pot_round.obj")),
                                 Eigen::Isometry3d::Identity());
  const int bowl = scene.add_mesh("bowl", make_mesh_bvh(*load_mesh(meshes / "bowl.obj")), X_WBowl);
  const long queries = drivers::with_extra_work(200);
  double checksum = 0.0;
  for (long k = 0; k < queries; ++k) {
    X_WBowl.translation() = Eigen::Vector3d(0.25 + 0.0005 * (k % 200), 0.05, 0.02);
    scene.set_pose(bowl, X_WBowl);
    checksum += scene.distance(pot, bowl).distance_m;
  }
  drivers::print_checksum("fcl_distance", checksum);
  return 0;
}
