#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tandem/engine/world.hpp"
#include "tandem/robots/robot_model.hpp"

namespace tandem {

class AssetCache;
struct TriangleMesh;

/// A robot of a scene: a URDF placed with its root link frame B at X_WB.
struct RobotSpec {
  std::string name;            ///< unique among the robots and bodies of the scene
  std::filesystem::path urdf;  ///< relative to the data folder, or absolute
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  ///< root link frame in W [m]
  bool fixed_base = true;    ///< a floating base needs a root link with mass
  ContactMaterial material;  ///< of every link collider
};

/// Collision shape of a rigid body.
enum class BodyShape { kBox, kSphere, kMesh };

/// A rigid body of a scene, body frame B at X_WB.
struct BodySpec {
  std::string name;  ///< unique among the robots and bodies; "ground" is taken when has_ground
  BodyShape shape = BodyShape::kBox;
  Eigen::Vector3d size_m = Eigen::Vector3d(0.1, 0.1, 0.1);  ///< box edge lengths, B at its centre
  double radius_m = 0.05;                                   ///< sphere, B at its centre
  std::filesystem::path
      mesh;  ///< mesh file (relative to the data folder, or absolute), B its frame
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();  ///< per-axis scale of the mesh file
  /// A mesh made in memory (a generated surface), used as is instead of `mesh` when set.
  std::shared_ptr<const TriangleMesh> mesh_data;
  /// A dynamic body of several convex parts (shape kMesh, mass > 0; a chair), each colliding as
  /// its primitive or its mesh's convex hull, in B (B is the body's centre of mass): used
  /// instead of `mesh` when set (World::add_compound_body).
  std::vector<CompoundPart> mesh_parts;
  /// [kg]; 0 makes the body static. A dynamic mesh collides as its convex hull.
  double mass_kg = 1.0;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  ///< [m]
  ContactMaterial material;
};

/// A force/torque sensor with frame S at X_LS in the frame L of a robot's link.
struct SensorSpec {
  std::string name;   ///< unique among the sensors
  std::string robot;  ///< a RobotSpec::name
  std::string link;   ///< a URDF link name of that robot; the sensor measures it and its subtree
  Eigen::Isometry3d X_LS = Eigen::Isometry3d::Identity();  ///< [m]
};

/// A scene as plain data: what build_scene() turns into a World. Scenario files and tasks fill
/// it; nothing in it is loaded until build_scene().
struct SceneSpec {
  WorldParams world;
  bool has_ground = true;
  double ground_height_m = 0.0;  ///< top face of the floor, z in W
  ContactMaterial ground_material;
  std::vector<RobotSpec> robots;
  std::vector<BodySpec> bodies;
  std::vector<SensorSpec> sensors;
};

/// A built scene: it owns the World and maps the spec's names to handles of that World. Moving
/// a Scene keeps its handles valid (the World stays where it is).
class Scene {
 public:
  World& world() { return *world_; }
  const World& world() const { return *world_; }

  /// Handle of the robot called `name`; InputError listing the robots when there is none.
  MultiBodyHandle robot(std::string_view name) const;
  /// The kinematic model of the robot called `name` (shared with the AssetCache).
  const std::shared_ptr<const RobotModel>& robot_model(std::string_view name) const;
  /// Handle of the rigid body called `name`; InputError listing the bodies when there is none.
  BodyHandle body(std::string_view name) const;
  /// Handle of the sensor called `name`; InputError listing the sensors when there is none.
  SensorHandle sensor(std::string_view name) const;
  /// Where the sensor called `name` sits: its robot's name, its link (URDF link index, the tool's
  /// first link) and X_LS. InputError listing the sensors when there is none.
  struct SensorPlacement {
    std::string robot;
    int link = 0;
    Eigen::Isometry3d X_LS = Eigen::Isometry3d::Identity();
  };
  const SensorPlacement& sensor_placement(std::string_view name) const;
  /// The floor, index -1 when the spec has none.
  BodyHandle ground() const { return ground_; }

  /// Names in the order of the spec.
  std::vector<std::string> robot_names() const;
  std::vector<std::string> body_names() const;
  std::vector<std::string> sensor_names() const;

 private:
  friend Scene build_scene(const SceneSpec& spec, AssetCache& assets);
  Scene() = default;

  struct Robot {
    std::string name;
    MultiBodyHandle handle;
    std::shared_ptr<const RobotModel> model;
  };
  struct Body {
    std::string name;
    BodyHandle handle;
  };
  struct Sensor {
    std::string name;
    SensorHandle handle;
    SensorPlacement placement;
  };
  const Robot& find_robot(std::string_view name) const;
  const Sensor& find_sensor(std::string_view name) const;

  std::unique_ptr<World> world_;
  std::vector<Robot> robots_;
  std::vector<Body> bodies_;
  std::vector<Sensor> sensors_;
  BodyHandle ground_;
};

/// Validates `spec`, loads its assets through `assets` and builds the World: the ground first,
/// then the robots, the bodies and the sensors in spec order. Throws InputError, before any World
/// is made, naming the entry (`scene: robot 'left': ...`) for an empty or duplicate name, a
/// pose that is not finite or whose rotation is not orthonormal, a non-positive size, radius or
/// mesh scale, a negative mass, a missing URDF or mesh (AssetCache's message), a sensor on an
/// unknown robot or link (listing the known ones); and for bad WorldParams or materials.
Scene build_scene(const SceneSpec& spec, AssetCache& assets);

}  // namespace tandem
