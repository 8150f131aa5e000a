#include "tandem/engine/scene_recording.hpp"

#include <charconv>
#include <cmath>

#include "tandem/core/format.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/engine/atomic_file.hpp"
#include "tandem/engine/triangle_mesh.hpp"

namespace tandem {

void RecordingOptions::validate() const {
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0) {
    throw InputError("record.rate_hz must be a finite number > 0, got " + format_double(rate_hz));
  }
}

namespace {

// Nine significant digits, shortest form, locale-independent; NaN and infinities as null.
void append_number(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  char buffer[32];
  const auto result =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::general, 9);
  out.append(buffer, result.ptr);
}

// The recorded numbers are rounded to what a replay can use, since poses and cloth nodes are
// nearly all of a recording and 9 digits would about double it: a soft-body node coordinate to
// 0.1 mm, a pose's position to 10 um and its quaternion's components to 1e-6 (2e-6 rad).
constexpr double kSoftNodeResolutionM = 1e-4;
constexpr double kPositionResolutionM = 1e-5;
constexpr double kQuaternionResolution = 1e-6;
void append_rounded(std::string& out, double value, double resolution) {
  append_number(out, std::round(value / resolution) * resolution);
}

void append_string(std::string& out, std::string_view text) {
  out += '"';
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char code[8];
          std::snprintf(code, sizeof(code), "\\u%04x", c);
          out += code;
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

void append_pose(std::string& out, const Eigen::Isometry3d& X) {
  Eigen::Quaterniond q(X.linear());
  q.normalize();
  const double values[7] = {
      X.translation().x(), X.translation().y(), X.translation().z(), q.x(), q.y(), q.z(), q.w()};
  out += '[';
  for (int i = 0; i < 7; ++i) {
    if (i > 0) out += ',';
    append_number(out, values[i]);
  }
  out += ']';
}

template <class Range, class Each>
void append_list(std::string& out, const Range& range, const Each& each) {
  out += '[';
  bool first = true;
  for (const auto& item : range) {
    if (!first) out += ',';
    first = false;
    each(item);
  }
  out += ']';
}

}  // namespace

SceneRecorder::SceneRecorder(const World& world, const RecordingOptions& options)
    : options_(options) {
  options_.validate();
  for (int b = 0; b < world.num_bodies(); ++b) {
    const BodyGeometry& g = world.body_geometry(BodyHandle{b});
    Object object;
    object.name = world.body_name(BodyHandle{b});
    object.kind = g.type == BodyGeometry::Type::kGround ? "ground" : "body";
    object.body = b;
    Shape shape;
    switch (g.type) {
      case BodyGeometry::Type::kBox:
        shape.type = "box";
        shape.size = g.size_m;
        break;
      case BodyGeometry::Type::kSphere:
        shape.type = "sphere";
        shape.radius = g.radius_m;
        break;
      case BodyGeometry::Type::kMesh:
        shape.type = "mesh";
        shape.vertices = g.mesh->vertices_m;
        shape.triangles = g.mesh->triangles;
        break;
      case BodyGeometry::Type::kGround:
        // The body frame is the centre of a slab 1 m thick: the top face is 0.5 m above it.
        shape.type = "plane";
        shape.pose.translation().z() = 0.5;
        break;
    }
    object.shapes.push_back(std::move(shape));
    objects_.push_back(std::move(object));
  }
  for (int m = 0; m < world.num_multibodies(); ++m) {
    const MultiBody& mb = world.multibody(MultiBodyHandle{m});
    for (int link = 0; link < mb.num_links(); ++link) {
      const UrdfLink& urdf_link = mb.model().links[static_cast<std::size_t>(link)];
      if (urdf_link.colliders.empty()) continue;
      Object object;
      object.name = mb.name() + "/" + urdf_link.name;
      object.kind = "link";
      object.multibody = m;
      object.link = link;
      for (const UrdfCollider& collider : urdf_link.colliders) {
        const UrdfGeometry& g = collider.geometry;
        Shape shape;
        shape.pose = collider.X_LG;
        switch (g.type) {
          case GeometryType::kBox:
            shape.type = "box";
            shape.size = g.box_size_m;
            break;
          case GeometryType::kSphere:
            shape.type = "sphere";
            shape.radius = g.radius_m;
            break;
          case GeometryType::kCylinder:
            shape.type = "cylinder";
            shape.radius = g.radius_m;
            shape.length = g.length_m;
            break;
          case GeometryType::kMesh: {
            const std::shared_ptr<const TriangleMesh> mesh = load_mesh(g.mesh_path, g.mesh_scale);
            shape.type = "mesh";
            shape.vertices.reserve(mesh->vertices_m.size());
            for (const Eigen::Vector3d& v : mesh->vertices_m) {
              shape.vertices.push_back(v);
            }
            shape.triangles = mesh->triangles;
            break;
          }
        }
        object.shapes.push_back(std::move(shape));
      }
      objects_.push_back(std::move(object));
    }
  }
  for (int s = 0; s < world.num_soft_bodies(); ++s) {
    const SoftBodyHandle handle{s};
    soft_.push_back(
        {world.soft_body_name(handle), world.soft_node_count(handle), world.soft_faces(handle)});
  }
}

void SceneRecorder::reserve(std::size_t frames) {
  times_.reserve(frames);
  poses_.reserve(frames * 7 * objects_.size());
  std::size_t nodes = 0;
  for (const SoftBody& soft : soft_) nodes += static_cast<std::size_t>(soft.nodes);
  soft_nodes_.reserve(frames * 3 * nodes);
  if (options_.contacts) contacts_.reserve(frames);
}

bool SceneRecorder::maybe_capture(const World& world, double time_s) {
  // Half a step of slack: frame times land on physics steps.
  if (started_ && time_s < next_time_s_ - 0.5 * world.params().step_s) return false;
  capture(world, time_s);
  return true;
}

void SceneRecorder::capture(const World& world, double time_s) {
  const double period_s = 1.0 / options_.rate_hz;
  next_time_s_ = started_ ? next_time_s_ + period_s : time_s + period_s;
  if (next_time_s_ <= time_s) next_time_s_ = time_s + period_s;
  started_ = true;
  times_.push_back(time_s);
  for (const Object& object : objects_) {
    const Eigen::Isometry3d X =
        object.body >= 0
            ? world.body_pose(BodyHandle{object.body})
            : world.multibody(MultiBodyHandle{object.multibody}).link_pose(object.link);
    Eigen::Quaterniond q(X.linear());
    q.normalize();
    const Eigen::Vector3d& p = X.translation();
    const double values[7] = {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()};
    poses_.insert(poses_.end(), values, values + 7);
  }
  for (int s = 0; s < static_cast<int>(soft_.size()); ++s) {
    for (int n = 0; n < soft_[static_cast<std::size_t>(s)].nodes; ++n) {
      const Eigen::Vector3d p = world.soft_node_position(SoftBodyHandle{s}, n);
      soft_nodes_.insert(soft_nodes_.end(), {p.x(), p.y(), p.z()});
    }
  }
  if (options_.contacts) {
    world.contact_points(scratch_);
    contacts_.push_back(scratch_);
  }
}

std::string SceneRecorder::to_json(const World& world, double time_offset_s) const {
  std::string out;
  out.reserve(64 + poses_.size() * 12 + soft_nodes_.size() * 12);
  out += "{\"format\":\"tandem-recording\",\"version\":1,\"rate_hz\":";
  append_number(out, options_.rate_hz);
  out += ",\n\"objects\":";
  append_list(out, objects_, [&](const Object& object) {
    out += "\n{\"name\":";
    append_string(out, object.name);
    out += ",\"kind\":";
    append_string(out, object.kind);
    out += ",\"shapes\":";
    append_list(out, object.shapes, [&](const Shape& shape) {
      out += "{\"type\":";
      append_string(out, shape.type);
      if (shape.type == "box") {
        out += ",\"size\":";
        append_list(out, std::vector<double>{shape.size.x(), shape.size.y(), shape.size.z()},
                    [&](double v) { append_number(out, v); });
      } else if (shape.type == "sphere" || shape.type == "cylinder") {
        out += ",\"radius\":";
        append_number(out, shape.radius);
        if (shape.type == "cylinder") {
          out += ",\"length\":";
          append_number(out, shape.length);
        }
      } else if (shape.type == "mesh") {
        out += ",\"vertices\":";
        append_list(out, shape.vertices, [&](const Eigen::Vector3d& v) {
          append_number(out, v.x());
          out += ',';
          append_number(out, v.y());
          out += ',';
          append_number(out, v.z());
        });
        out += ",\"triangles\":";
        append_list(out, shape.triangles, [&](const std::array<int, 3>& t) {
          out += std::to_string(t[0]) + ',' + std::to_string(t[1]) + ',' + std::to_string(t[2]);
        });
      }
      out += ",\"pose\":";
      append_pose(out, shape.pose);
      out += '}';
    });
    out += '}';
  });
  out += ",\n\"soft_bodies\":";
  append_list(out, soft_, [&](const SoftBody& soft) {
    out += "{\"name\":";
    append_string(out, soft.name);
    out += ",\"nodes\":" + std::to_string(soft.nodes) + ",\"triangles\":";
    append_list(out, soft.triangles, [&](const std::array<int, 3>& t) {
      out += std::to_string(t[0]) + ',' + std::to_string(t[1]) + ',' + std::to_string(t[2]);
    });
    out += '}';
  });
  out += ",\n\"frames\":{\"time_s\":";
  append_list(out, times_, [&](double t) { append_number(out, t); });
  const std::size_t per_frame = 7 * objects_.size();
  out += ",\n\"poses\":[";
  for (std::size_t f = 0; f < times_.size(); ++f) {
    out += f > 0 ? ",\n[" : "\n[";
    for (std::size_t i = 0; i < per_frame; ++i) {
      if (i > 0) out += ',';
      append_rounded(out, poses_[f * per_frame + i],
                     i % 7 < 3 ? kPositionResolutionM : kQuaternionResolution);
    }
    out += ']';
  }
  out += "],\n\"soft\":[";
  std::size_t nodes = 0;
  for (const SoftBody& soft : soft_) nodes += static_cast<std::size_t>(soft.nodes);
  for (std::size_t f = 0; f < times_.size(); ++f) {
    out += f > 0 ? ",[" : "[";
    std::size_t offset = f * 3 * nodes;
    for (std::size_t s = 0; s < soft_.size(); ++s) {
      if (s > 0) out += ',';
      out += '[';
      for (int k = 0; k < 3 * soft_[s].nodes; ++k) {
        if (k > 0) out += ',';
        append_rounded(out, soft_nodes_[offset++], kSoftNodeResolutionM);
      }
      out += ']';
    }
    out += ']';
  }
  out += ']';
  if (options_.contacts) {
    out += ",\n\"contacts\":";
    append_list(out, contacts_, [&](const std::vector<ContactPoint>& frame) {
      append_list(out, frame, [&](const ContactPoint& c) {
        out += '[';
        const double values[6] = {c.p_W.x(),     c.p_W.y(),     c.p_W.z(),
                                  c.force_W.x(), c.force_W.y(), c.force_W.z()};
        for (int i = 0; i < 6; ++i) {
          if (i > 0) out += ',';
          append_number(out, values[i]);
        }
        out += ']';
      });
    });
  }
  out += "},\n\"events\":";
  std::vector<KeptEvent> events = kept_events_;
  for (const WorldEvent& event : world.events()) {
    events.push_back({event.time_s + time_offset_s, std::string(event.text)});
  }
  append_list(out, events, [&](const KeptEvent& event) {
    out += "{\"time_s\":";
    append_number(out, event.time_s);
    out += ",\"text\":";
    append_string(out, event.text);
    out += '}';
  });
  out += "}\n";
  return out;
}

void SceneRecorder::keep_events(const World& world, double time_offset_s) {
  for (const WorldEvent& event : world.events()) {
    kept_events_.push_back({event.time_s + time_offset_s, std::string(event.text)});
  }
}

void SceneRecorder::write(const World& world, const std::filesystem::path& path) const {
  write_file_atomically(path, to_json(world));
}

}  // namespace tandem
