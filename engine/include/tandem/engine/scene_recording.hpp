#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "tandem/engine/world.hpp"

namespace tandem {

/// What a scene recording keeps: frames at `rate_hz`, and contact points with their forces when
/// `contacts` is set.
struct RecordingOptions {
  double rate_hz = 50.0;
  bool contacts = false;
  /// Throws InputError unless rate_hz is finite and > 0.
  void validate() const;
};

/// A recording of a World for replay (`tandem report`): the shapes once, then frames of every
/// body's and link's pose, the soft bodies' nodes and (optionally) the contacts, and the World's
/// events. Written as JSON (`recording.json`), documented in engine/README.md:
///
///   { "format": "tandem-recording", "version": 1, "rate_hz": R,
///     "objects": [ { "name": "left/lwr_link_3", "kind": "link" | "body" | "ground",
///                    "shapes": [ {"type": "box", "size": [x, y, z], "pose": P}, ... ] }, ... ],
///     "soft_bodies": [ { "name": N, "nodes": n, "triangles": [i0, i1, i2, ...] } ],
///     "frames": { "time_s": [...], "poses": [[7 numbers per object], ...],
///                 "soft": [[[x, y, z per node, flat] per soft body], ...],
///                 "contacts": [[[px, py, pz, fx, fy, fz], ...], ...] },
///     "events": [ { "time_s": t, "text": "grasp left.lwr_pad box" } ] }
///
/// A pose P is [px, py, pz, qx, qy, qz, qw] (position [m], unit quaternion), of the object in W
/// for frames and of the shape in its object's frame for shapes. Shape types: box (edge lengths),
/// sphere (radius), cylinder (radius, length along the shape's z), mesh (vertices already scaled,
/// triangles as vertex indices), plane (the ground: z = 0 of its pose, normal +z). Link objects
/// are the links of every multibody that have colliders, named `<multibody>/<link>`. Numbers are
/// printed with 9 significant digits (below 1 nm at 1 m).
class SceneRecorder {
 public:
  /// Captures the shapes of `world` now (its bodies, multibodies and soft bodies must all be
  /// added). Link meshes are read from their URDF paths once here.
  SceneRecorder(const World& world, const RecordingOptions& options);

  const RecordingOptions& options() const { return options_; }
  /// Makes room for `frames` frames, so that capturing them allocates nothing (but contacts).
  void reserve(std::size_t frames);
  /// Appends a frame at `time_s` when it is at or past the next frame time (1 / rate_hz after
  /// the last, the first frame at the first call); returns whether it did.
  bool maybe_capture(const World& world, double time_s);
  /// Appends a frame at `time_s` now.
  void capture(const World& world, double time_s);
  std::size_t frames() const { return times_.size(); }
  std::size_t objects() const { return objects_.size(); }

  /// Keeps the events of `world` (a world the recording leaves for another with the same
  /// layout, as a task that rebuilds its world every epoch does) with their times moved by
  /// `time_offset_s` onto the recording's clock.
  void keep_events(const World& world, double time_offset_s);
  /// The recording as JSON text: the events kept so far, then the events of `world` up to now
  /// with their times moved by `time_offset_s`.
  std::string to_json(const World& world, double time_offset_s = 0.0) const;
  /// Writes to_json() to `path` atomically.
  void write(const World& world, const std::filesystem::path& path) const;

 private:
  struct Shape {
    std::string type;
    Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box
    double radius = 0.0;
    double length = 0.0;
    std::vector<Eigen::Vector3d> vertices;  // mesh, scaled
    std::vector<std::array<int, 3>> triangles;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  };
  struct Object {
    std::string name;
    std::string kind;
    std::vector<Shape> shapes;
    int body = -1;       // rigid body index, or
    int multibody = -1;  // multibody index and link
    int link = -1;
  };
  struct KeptEvent {
    double time_s;
    std::string text;
  };
  std::vector<KeptEvent> kept_events_;
  struct SoftBody {
    std::string name;
    int nodes = 0;
    std::vector<std::array<int, 3>> triangles;
  };

  RecordingOptions options_;
  std::vector<Object> objects_;
  std::vector<SoftBody> soft_;
  std::vector<double> times_;
  std::vector<double> poses_;                        // 7 per object per frame
  std::vector<double> soft_nodes_;                   // 3 per node of every soft body per frame
  std::vector<std::vector<ContactPoint>> contacts_;  // per frame
  std::vector<ContactPoint> scratch_;
  double next_time_s_ = 0.0;
  bool started_ = false;
};

}  // namespace tandem
