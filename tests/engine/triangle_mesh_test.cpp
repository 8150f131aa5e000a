#include "tandem/engine/triangle_mesh.hpp"

#include <gtest/gtest.h>

#include <string>

#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

std::filesystem::path data(const std::string& name) {
  return std::filesystem::path(TANDEM_SOURCE_DIR) / "tests/engine/data" / name;
}

std::filesystem::path mesh_file(const std::string& name) {
  return std::filesystem::path(TANDEM_SOURCE_DIR) / "meshes" / name;
}

std::string error_of(const std::filesystem::path& path) {
  try {
    load_mesh(path);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << path << " loaded without error";
  return {};
}

void expect_contains(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "'" << text << "' lacks '" << part << "'";
}

TEST(TriangleMesh, TetrahedronStatsAreExact) {
  const auto mesh = load_mesh(data("tetra.obj"));
  const MeshStats stats = mesh_stats(*mesh);
  EXPECT_EQ(stats.triangles, 4);
  EXPECT_EQ(stats.vertices, 4);
  EXPECT_TRUE(stats.closed);
  // Volume 1/6 and area 3/2 + sqrt(3)/2; vertices are small integers, so only the float
  // storage of assimp rounds (exact here).
  EXPECT_NEAR(stats.volume_m3, 1.0 / 6.0, 1e-12);
  EXPECT_NEAR(stats.area_m2, 1.5 + std::sqrt(3.0) / 2.0, 1e-6);
  EXPECT_TRUE(stats.min_m.isApprox(Eigen::Vector3d::Zero()));
  EXPECT_TRUE(stats.max_m.isApprox(Eigen::Vector3d::Ones()));
  // A tetrahedron's centroid is the mean of its vertices.
  EXPECT_TRUE(stats.centroid_m.isApprox(Eigen::Vector3d::Constant(0.25), 1e-12));
}

TEST(TriangleMesh, AsciiAndBinaryStlAgreeWithObj) {
  const MeshStats ascii = mesh_stats(*load_mesh(data("tetra_ascii.stl")));
  EXPECT_TRUE(ascii.closed);
  EXPECT_NEAR(ascii.volume_m3, 1.0 / 6.0, 1e-12);
  // The sponge is a 0.10 x 0.07 x 0.03 m box in binary STL (float coordinates: 1e-9 m^3).
  const MeshStats sponge = mesh_stats(*load_mesh(mesh_file("sponge.stl")));
  EXPECT_EQ(sponge.triangles, 12);
  EXPECT_EQ(sponge.vertices, 8);
  EXPECT_TRUE(sponge.closed);
  EXPECT_NEAR(sponge.volume_m3, 0.1 * 0.07 * 0.03, 1e-9);
}

TEST(TriangleMesh, ScaleIsApplied) {
  const auto mesh = load_mesh(data("tetra.obj"), Eigen::Vector3d(2.0, 3.0, 0.5));
  EXPECT_NEAR(mesh_stats(*mesh).volume_m3, 3.0 / 6.0, 1e-12);
}

TEST(TriangleMesh, ProjectMeshesAreClosedAndInMetres) {
  for (const char* name :
       {"box.obj", "table.obj", "chair.obj", "carpet.obj", "sponge.stl", "pot_round.obj",
        "pot_square.obj", "cup.obj", "bowl.obj", "bottle.stl"}) {
    const MeshStats stats = mesh_stats(*load_mesh(mesh_file(name)));
    EXPECT_TRUE(stats.closed) << name;
    EXPECT_GT(stats.volume_m3, 0.0) << name << " faces inwards";
    // Household objects: between 5 cm and 2.5 m across, so a file in mm or cm would fail.
    const double size = (stats.max_m - stats.min_m).maxCoeff();
    EXPECT_GT(size, 0.05) << name;
    EXPECT_LT(size, 2.5) << name;
  }
  // The table (meshes/table.obj): a 1.2 x 0.8 x 0.04 m top at 0.72-0.76 m on four 0.05 x 0.05 x
  // 0.72 m legs; uniform density puts its centre of mass at
  // (0.0384 m^3 * 0.74 m + 0.0072 m^3 * 0.36 m) / 0.0456 m^3 = 0.68 m above the floor.
  const MeshStats table = mesh_stats(*load_mesh(mesh_file("table.obj")));
  // Float storage of the coordinates: 1e-7 m^3.
  EXPECT_NEAR(table.volume_m3, 0.0456, 1e-7);
  EXPECT_TRUE(table.centroid_m.isApprox(Eigen::Vector3d(0.0, 0.0, 0.031008 / 0.0456), 1e-6));
  // The square pot: outer 0.22^2 x 0.14 minus the 0.21^2 x 0.135 cavity.
  EXPECT_NEAR(mesh_stats(*load_mesh(mesh_file("pot_square.obj"))).volume_m3,
              0.22 * 0.22 * 0.14 - 0.21 * 0.21 * 0.135, 1e-9);
}

TEST(TriangleMesh, OpenMeshIsReportedAsOpen) {
  const MeshStats stats = mesh_stats(*load_mesh(data("open.obj")));
  EXPECT_FALSE(stats.closed);
  EXPECT_EQ(stats.boundary_edges, 4);
  EXPECT_EQ(stats.non_manifold_edges, 0);
}

TEST(TriangleMesh, TruncatedObjNamesTheLine) {
  const std::string message = error_of(data("truncated.obj"));
  expect_contains(message, "truncated.obj:8: face needs at least 3 vertices, got 2");
}

TEST(TriangleMesh, BadIndexNamesTheLine) {
  const std::string message = error_of(data("bad_index.obj"));
  expect_contains(message, "bad_index.obj:8: face index 5 is out of range [1, 4]");
}

TEST(TriangleMesh, NanAndHugeCoordinatesNameTheLine) {
  expect_contains(error_of(data("nan.obj")), "nan.obj:3: vertex has a NaN coordinate");
  expect_contains(error_of(data("huge.obj")), "huge.obj:4: vertex has a huge coordinate 1e+09");
}

TEST(TriangleMesh, ZeroAreaFaceNamesTheLine) {
  expect_contains(error_of(data("zero_area.obj")), "zero_area.obj:10: face has zero area");
}

TEST(TriangleMesh, TruncatedStlIsReported) {
  // 600 of the sponge's 684 bytes: the header promises 12 facets.
  expect_contains(error_of(data("truncated.stl")),
                  "truncated.stl: truncated binary STL: header says 12 facets (684 bytes), file "
                  "has 600 bytes");
  expect_contains(error_of(data("truncated_ascii.stl")),
                  "truncated_ascii.stl:16: truncated ASCII STL: facet from line 16 is not closed");
}

TEST(TriangleMesh, MissingEmptyAndUnknownFiles) {
  expect_contains(error_of(data("no_such.obj")), "no_such.obj: mesh file not found");
  expect_contains(error_of(data("empty.obj")), "empty.obj: empty file");
  expect_contains(error_of(data("arm2.urdf")), "arm2.urdf: unsupported mesh extension '.urdf'");
}

TEST(TriangleMesh, ValidateNamesTriangle) {
  TriangleMesh mesh;
  mesh.source = "inline";
  mesh.vertices_m = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  try {
    validate_mesh(mesh);
    FAIL();
  } catch (const InputError& e) {
    expect_contains(e.what(), "inline: triangle 1: index 3 is out of range [0, 3)");
  }
}

}  // namespace
}  // namespace tandem
