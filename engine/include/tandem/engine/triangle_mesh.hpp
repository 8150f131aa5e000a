#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace tandem {

/// An indexed triangle mesh in metres, in the frame of its file. Vertices with identical
/// coordinates are merged on loading, so edges are shared between neighbouring triangles.
struct TriangleMesh {
  std::string source;  ///< file it came from (for messages)
  std::vector<Eigen::Vector3d> vertices_m;
  std::vector<std::array<int, 3>> triangles;  ///< counter-clockwise seen from outside
};

/// Limits of the input checks.
struct MeshCheckParams {
  double max_abs_coordinate_m = 1e3;    ///< larger coordinates are rejected as "huge"
  double min_triangle_area_m2 = 1e-14;  ///< smaller triangles are rejected as zero-area
};

/// Reads an OBJ or STL (ASCII or binary) file through assimp, after a pre-check of the raw file,
/// and applies a per-axis `scale`. Throws InputError whose message starts with the file name and
/// names the line (OBJ, ASCII STL) or the facet (binary STL) for: a missing or empty file, an
/// unknown extension, a truncated file, a malformed number, an index out of range, a NaN or huge
/// coordinate, a zero-area face, no triangles at all.
std::shared_ptr<const TriangleMesh> load_mesh(
    const std::filesystem::path& path, const Eigen::Vector3d& scale = Eigen::Vector3d::Ones(),
    const MeshCheckParams& check = {});

/// Checks an in-memory mesh (indices, finite and bounded coordinates, triangle areas); throws
/// InputError naming `mesh.source` and the triangle or vertex index.
void validate_mesh(const TriangleMesh& mesh, const MeshCheckParams& check = {});

/// Geometric summary of a mesh.
struct MeshStats {
  int vertices = 0;
  int triangles = 0;
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();  ///< axis-aligned bounds
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();
  double area_m2 = 0.0;
  /// Every edge is shared by exactly two triangles with opposite directions.
  bool closed = false;
  int boundary_edges = 0;      ///< edges used by one triangle
  int non_manifold_edges = 0;  ///< edges used by three or more, or twice in one direction
  /// Enclosed volume (divergence theorem); meaningful only when closed. Negative when the
  /// triangles face inwards.
  double volume_m3 = 0.0;
  /// Centre of the enclosed volume at uniform density (divergence theorem) [m]; meaningful only
  /// when closed and the volume is not 0 (zero otherwise).
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();
};

MeshStats mesh_stats(const TriangleMesh& mesh);

}  // namespace tandem
