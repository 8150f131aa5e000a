#include "tandem/engine/triangle_mesh.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string fmt(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// Parses a whole token as a double; false if it is not a number.
bool parse_double(const std::string& token, double& value) {
  if (token.empty()) return false;
  char* end = nullptr;
  value = std::strtod(token.c_str(), &end);
  return end == token.c_str() + token.size();
}

std::vector<std::string> split(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> tokens;
  std::string token;
  while (in >> token) tokens.push_back(token);
  return tokens;
}

double triangle_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

// Why a coordinate is rejected, or empty.
std::string coordinate_problem(double v, double scaled_limit) {
  if (std::isnan(v)) return "NaN coordinate";
  if (!std::isfinite(v)) return "infinite coordinate";
  if (std::abs(v) > scaled_limit)
    return "huge coordinate " + fmt(v) + " (limit " + fmt(scaled_limit) + ")";
  return {};
}

class Fail {
 public:
  explicit Fail(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void at_line(std::size_t line, const std::string& what) const {
    throw InputError(file_ + ":" + std::to_string(line) + ": " + what);
  }
  [[noreturn]] void at(const std::string& element, const std::string& what) const {
    throw InputError(file_ + ": " + element + ": " + what);
  }
  [[noreturn]] void file(const std::string& what) const { throw InputError(file_ + ": " + what); }

 private:
  std::string file_;
};

// The three coordinates after the keyword of an OBJ 'v' or an ASCII STL 'vertex' line.
Eigen::Vector3d parse_vertex(const std::vector<std::string>& tokens, std::size_t number,
                             double limit, const Fail& fail) {
  if (tokens.size() < 4) {
    fail.at_line(number, "vertex needs 3 coordinates, got " + std::to_string(tokens.size() - 1));
  }
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) {
    const std::string& token = tokens[static_cast<std::size_t>(k) + 1];
    if (!parse_double(token, v[k])) {
      fail.at_line(number, "vertex coordinate '" + token + "' is not a number");
    }
    const std::string problem = coordinate_problem(v[k], limit);
    if (!problem.empty()) fail.at_line(number, "vertex has a " + problem);
  }
  return v;
}

double coordinate_limit(const Eigen::Vector3d& scale, const MeshCheckParams& check) {
  const double s = scale.cwiseAbs().maxCoeff();
  return s > 0.0 ? check.max_abs_coordinate_m / s : check.max_abs_coordinate_m;
}

void precheck_obj(const std::string& text, const Fail& fail, const Eigen::Vector3d& scale,
                  const MeshCheckParams& check) {
  const double limit = coordinate_limit(scale, check);
  struct Face {
    std::size_t line;
    std::vector<long> indices;
  };
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Face> faces;
  std::istringstream in(text);
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const std::vector<std::string> tokens = split(line);
    if (tokens.empty()) continue;
    if (tokens[0] == "v") {
      vertices.push_back(parse_vertex(tokens, number, limit, fail));
    } else if (tokens[0] == "f") {
      if (tokens.size() < 4) {
        fail.at_line(number,
                     "face needs at least 3 vertices, got " + std::to_string(tokens.size() - 1));
      }
      Face face{number, {}};
      for (std::size_t k = 1; k < tokens.size(); ++k) {
        const std::string index_text = tokens[k].substr(0, tokens[k].find('/'));
        char* end = nullptr;
        const long index = std::strtol(index_text.c_str(), &end, 10);
        if (index_text.empty() || end != index_text.c_str() + index_text.size() || index == 0) {
          fail.at_line(number, "face vertex '" + tokens[k] + "' is not a valid index");
        }
        // Negative indices count back from the vertices read so far.
        face.indices.push_back(index > 0 ? index : static_cast<long>(vertices.size()) + index + 1);
        if (index < 0 && face.indices.back() < 1) {
          fail.at_line(number, "face index " + std::to_string(index) + " is out of range (" +
                                   std::to_string(vertices.size()) + " vertices so far)");
        }
      }
      faces.push_back(std::move(face));
    }
  }
  if (vertices.empty()) fail.file("no vertices ('v' lines)");
  if (faces.empty()) fail.file("no faces ('f' lines)");
  const long nv = static_cast<long>(vertices.size());
  for (const Face& face : faces) {
    for (long index : face.indices) {
      if (index < 1 || index > nv) {
        fail.at_line(face.line, "face index " + std::to_string(index) + " is out of range [1, " +
                                    std::to_string(nv) + "]");
      }
    }
    double area = 0.0;
    const Eigen::Vector3d& a = vertices[static_cast<std::size_t>(face.indices[0] - 1)];
    for (std::size_t k = 1; k + 1 < face.indices.size(); ++k) {
      area += triangle_area(
          a.cwiseProduct(scale),
          vertices[static_cast<std::size_t>(face.indices[k] - 1)].cwiseProduct(scale),
          vertices[static_cast<std::size_t>(face.indices[k + 1] - 1)].cwiseProduct(scale));
    }
    if (area < check.min_triangle_area_m2) {
      fail.at_line(face.line, "face has zero area (" + fmt(area) + " m^2)");
    }
  }
}

void check_facet(const std::array<Eigen::Vector3d, 3>& v, const Eigen::Vector3d& scale,
                 const MeshCheckParams& check, double limit, const std::string& where,
                 const Fail& fail) {
  for (const Eigen::Vector3d& p : v) {
    for (int k = 0; k < 3; ++k) {
      const std::string problem = coordinate_problem(p[k], limit);
      if (!problem.empty()) fail.at(where, "vertex has a " + problem);
    }
  }
  const double area =
      triangle_area(v[0].cwiseProduct(scale), v[1].cwiseProduct(scale), v[2].cwiseProduct(scale));
  if (area < check.min_triangle_area_m2)
    fail.at(where, "facet has zero area (" + fmt(area) + " m^2)");
}

void precheck_binary_stl(const std::string& data, const Fail& fail, const Eigen::Vector3d& scale,
                         const MeshCheckParams& check) {
  if (data.size() < 84) {
    fail.file("truncated binary STL: " + std::to_string(data.size()) +
              " bytes, the header alone needs 84");
  }
  std::uint32_t count = 0;
  std::memcpy(&count, data.data() + 80, 4);
  const std::size_t expected = 84 + 50 * static_cast<std::size_t>(count);
  if (data.size() != expected) {
    fail.file("truncated binary STL: header says " + std::to_string(count) + " facets (" +
              std::to_string(expected) + " bytes), file has " + std::to_string(data.size()) +
              " bytes");
  }
  if (count == 0) fail.file("no facets");
  const double limit = coordinate_limit(scale, check);
  for (std::uint32_t f = 0; f < count; ++f) {
    const char* record = data.data() + 84 + 50 * static_cast<std::size_t>(f);
    std::array<Eigen::Vector3d, 3> v;
    for (int k = 0; k < 3; ++k) {
      float xyz[3];
      std::memcpy(xyz, record + 12 + 12 * k, 12);
      v[static_cast<std::size_t>(k)] = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
    }
    check_facet(v, scale, check, limit, "facet " + std::to_string(f), fail);
  }
}

void precheck_ascii_stl(const std::string& text, const Fail& fail, const Eigen::Vector3d& scale,
                        const MeshCheckParams& check) {
  const double limit = coordinate_limit(scale, check);
  std::istringstream in(text);
  std::string line;
  std::size_t number = 0;
  std::size_t facet_line = 0;
  std::size_t facets = 0;
  std::vector<Eigen::Vector3d> loop;
  bool in_facet = false;
  bool ended = false;
  while (std::getline(in, line)) {
    ++number;
    const std::vector<std::string> tokens = split(line);
    if (tokens.empty()) continue;
    const std::string& key = tokens[0];
    if (key == "facet") {
      if (in_facet) fail.at_line(number, "'facet' inside a facet (missing 'endfacet')");
      in_facet = true;
      facet_line = number;
      loop.clear();
    } else if (key == "vertex") {
      if (!in_facet) fail.at_line(number, "'vertex' outside a facet");
      loop.push_back(parse_vertex(tokens, number, limit, fail));
    } else if (key == "endfacet") {
      if (!in_facet) fail.at_line(number, "'endfacet' without 'facet'");
      if (loop.size() != 3) {
        fail.at_line(facet_line, "facet needs 3 vertices, got " + std::to_string(loop.size()));
      }
      const double area = triangle_area(loop[0].cwiseProduct(scale), loop[1].cwiseProduct(scale),
                                        loop[2].cwiseProduct(scale));
      if (area < check.min_triangle_area_m2) {
        fail.at_line(facet_line, "facet has zero area (" + fmt(area) + " m^2)");
      }
      in_facet = false;
      ++facets;
    } else if (key == "endsolid") {
      ended = true;
    }
  }
  if (in_facet)
    fail.at_line(number, "truncated ASCII STL: facet from line " + std::to_string(facet_line) +
                             " is not closed");
  if (!ended) fail.at_line(number, "truncated ASCII STL: no 'endsolid'");
  if (facets == 0) fail.file("no facets");
}

}  // namespace

void validate_mesh(const TriangleMesh& mesh, const MeshCheckParams& check) {
  const Fail fail(mesh.source);
  if (mesh.triangles.empty()) fail.file("mesh has no triangles");
  const int nv = static_cast<int>(mesh.vertices_m.size());
  for (std::size_t v = 0; v < mesh.vertices_m.size(); ++v) {
    for (int k = 0; k < 3; ++k) {
      const std::string problem =
          coordinate_problem(mesh.vertices_m[v][k], check.max_abs_coordinate_m);
      if (!problem.empty()) fail.at("vertex " + std::to_string(v), problem);
    }
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    for (int index : tri) {
      if (index < 0 || index >= nv) {
        fail.at(
            "triangle " + std::to_string(t),
            "index " + std::to_string(index) + " is out of range [0, " + std::to_string(nv) + ")");
      }
    }
    const double area = triangle_area(mesh.vertices_m[static_cast<std::size_t>(tri[0])],
                                      mesh.vertices_m[static_cast<std::size_t>(tri[1])],
                                      mesh.vertices_m[static_cast<std::size_t>(tri[2])]);
    if (area < check.min_triangle_area_m2) {
      fail.at("triangle " + std::to_string(t), "zero area (" + fmt(area) + " m^2)");
    }
  }
}

std::shared_ptr<const TriangleMesh> load_mesh(const std::filesystem::path& path,
                                              const Eigen::Vector3d& scale,
                                              const MeshCheckParams& check) {
  const Fail fail(path.string());
  if (!scale.allFinite() || scale.cwiseAbs().minCoeff() <= 0.0) {
    fail.file("mesh scale must be finite and non-zero");
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail.file("mesh file not found");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail.file("cannot open mesh file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string data = buffer.str();
  if (data.empty()) fail.file("empty file");
  const std::string ext = lower(path.extension().string());
  if (ext == ".obj") {
    precheck_obj(data, fail, scale, check);
  } else if (ext == ".stl") {
    std::uint32_t count = 0;
    if (data.size() >= 84) std::memcpy(&count, data.data() + 80, 4);
    const bool binary_size = data.size() >= 84 && data.size() == 84 + 50 * std::size_t{count};
    if (!binary_size && data.rfind("solid", 0) == 0) {
      precheck_ascii_stl(data, fail, scale, check);
    } else {
      precheck_binary_stl(data, fail, scale, check);
    }
  } else {
    fail.file("unsupported mesh extension '" + ext + "' (expected .obj or .stl)");
  }

  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFileFromMemory(
      data.data(), data.size(), aiProcess_Triangulate | aiProcess_SortByPType, ext.c_str() + 1);
  if (scene == nullptr)
    fail.file(std::string("assimp could not read it: ") + importer.GetErrorString());

  auto mesh = std::make_shared<TriangleMesh>();
  mesh->source = path.string();
  std::map<std::array<double, 3>, int> index_of;
  // Meshes of OBJ and STL files hang under the root node with identity transforms; nodes are
  // walked anyway so that a transform in the file is honoured.
  std::vector<std::pair<const aiNode*, aiMatrix4x4>> stack{{scene->mRootNode, aiMatrix4x4()}};
  while (!stack.empty()) {
    auto [node, parent] = stack.back();
    stack.pop_back();
    if (node == nullptr) continue;
    const aiMatrix4x4 transform = parent * node->mTransformation;
    for (unsigned m = 0; m < node->mNumMeshes; ++m) {
      const aiMesh* src = scene->mMeshes[node->mMeshes[m]];
      for (unsigned f = 0; f < src->mNumFaces; ++f) {
        const aiFace& face = src->mFaces[f];
        if (face.mNumIndices != 3) continue;  // points and lines
        std::array<int, 3> tri{};
        for (int k = 0; k < 3; ++k) {
          const unsigned vi = face.mIndices[k];
          if (vi >= src->mNumVertices) fail.at("face " + std::to_string(f), "index out of range");
          const aiVector3D p = transform * src->mVertices[vi];
          const std::array<double, 3> key{p.x * scale.x(), p.y * scale.y(), p.z * scale.z()};
          auto [it, inserted] = index_of.emplace(key, static_cast<int>(mesh->vertices_m.size()));
          if (inserted) mesh->vertices_m.emplace_back(key[0], key[1], key[2]);
          tri[static_cast<std::size_t>(k)] = it->second;
        }
        mesh->triangles.push_back(tri);
      }
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c)
      stack.emplace_back(node->mChildren[c], transform);
  }
  validate_mesh(*mesh, check);
  return mesh;
}

MeshStats mesh_stats(const TriangleMesh& mesh) {
  MeshStats stats;
  stats.vertices = static_cast<int>(mesh.vertices_m.size());
  stats.triangles = static_cast<int>(mesh.triangles.size());
  if (!mesh.vertices_m.empty()) {
    stats.min_m = stats.max_m = mesh.vertices_m.front();
    for (const Eigen::Vector3d& v : mesh.vertices_m) {
      stats.min_m = stats.min_m.cwiseMin(v);
      stats.max_m = stats.max_m.cwiseMax(v);
    }
  }
  std::map<std::pair<int, int>, int> directed;
  double volume6 = 0.0;
  // Sum of the tetrahedra (origin, a, b, c): volume times centroid (a + b + c) / 4.
  Eigen::Vector3d moment24 = Eigen::Vector3d::Zero();
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices_m[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = mesh.vertices_m[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = mesh.vertices_m[static_cast<std::size_t>(t[2])];
    stats.area_m2 += triangle_area(a, b, c);
    const double tetra6 = a.dot(b.cross(c));
    volume6 += tetra6;
    moment24 += tetra6 * (a + b + c);
    for (int k = 0; k < 3; ++k) {
      ++directed[{t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]}];
    }
  }
  stats.volume_m3 = volume6 / 6.0;
  if (volume6 != 0.0) stats.centroid_m = moment24 / (4.0 * volume6);
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    const int back = reverse == directed.end() ? 0 : reverse->second;
    if (edge.first > edge.second && back > 0) continue;  // counted from the other direction
    if (count > 1 || back > 1) {
      ++stats.non_manifold_edges;
    } else if (back == 0) {
      ++stats.boundary_edges;
    }
  }
  stats.closed = stats.triangles > 0 && stats.boundary_edges == 0 && stats.non_manifold_edges == 0;
  return stats;
}

}  // namespace tandem
