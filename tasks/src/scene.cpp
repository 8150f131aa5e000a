#include "tandem/tasks/scene.hpp"

#include <cmath>
#include <set>
#include <utility>

#include "tandem/core/format.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/engine/triangle_mesh.hpp"
#include "tandem/tasks/assets.hpp"

namespace tandem {

namespace {

// A rotation typed or parsed with a few digits is still accepted; Bullet needs it orthonormal.
constexpr double kOrthonormalTolerance = 1e-6;

std::string vector_text(const Eigen::Vector3d& v) {
  return format_double(v.x()) + " " + format_double(v.y()) + " " + format_double(v.z());
}

template <class Items>
std::string list_names(const Items& items) {
  if (items.empty()) return "none";
  std::string out;
  for (const auto& item : items) {
    if (!out.empty()) out += ", ";
    out += item.name;
  }
  return out;
}

void check_pose(const std::string& context, const char* field, const Eigen::Isometry3d& pose) {
  if (!pose.matrix().allFinite()) {
    throw InputError(context + ": " + field + " is not finite");
  }
  const double error = (pose.linear().transpose() * pose.linear() - Eigen::Matrix3d::Identity())
                           .cwiseAbs()
                           .maxCoeff();
  if (error <= kOrthonormalTolerance && pose.linear().determinant() < 0.0) {
    throw InputError(context + ": " + field + " has a reflection, not a rotation (det R = " +
                     format_double(pose.linear().determinant()) + ")");
  }
  if (error > kOrthonormalTolerance) {
    throw InputError(
        context + ": " + field +
        " has a rotation that is not orthonormal (|R^T R - I| = " + format_double(error) + ")");
  }
}

void check_names(const SceneSpec& spec) {
  std::set<std::string, std::less<>> taken;  // robots and bodies share one namespace
  if (spec.has_ground) taken.insert("ground");
  for (const RobotSpec& robot : spec.robots) {
    if (robot.name.empty()) throw InputError("scene: a robot has an empty name");
    if (!taken.insert(robot.name).second) {
      throw InputError("scene: robot name '" + robot.name + "' is already used");
    }
  }
  for (const BodySpec& body : spec.bodies) {
    if (body.name.empty()) throw InputError("scene: a body has an empty name");
    if (!taken.insert(body.name).second) {
      throw InputError("scene: body name '" + body.name + "' is already used" +
                       (body.name == "ground" ? " (by the ground)" : ""));
    }
  }
  std::set<std::string, std::less<>> sensors;
  for (const SensorSpec& sensor : spec.sensors) {
    if (sensor.name.empty()) throw InputError("scene: a sensor has an empty name");
    if (!sensors.insert(sensor.name).second) {
      throw InputError("scene: sensor name '" + sensor.name + "' is already used");
    }
  }
}

void check_body(const BodySpec& body) {
  const std::string context = "scene: body '" + body.name + "'";
  check_pose(context, "X_WB", body.X_WB);
  if (!std::isfinite(body.mass_kg) || body.mass_kg < 0.0) {
    throw InputError(context + ": mass_kg must be >= 0, got " + format_double(body.mass_kg));
  }
  switch (body.shape) {
    case BodyShape::kBox:
      if (!body.size_m.allFinite() || body.size_m.minCoeff() <= 0.0) {
        throw InputError(context + ": size_m must be > 0 on each axis, got " +
                         vector_text(body.size_m));
      }
      break;
    case BodyShape::kSphere:
      if (!std::isfinite(body.radius_m) || body.radius_m <= 0.0) {
        throw InputError(context + ": radius_m must be > 0, got " + format_double(body.radius_m));
      }
      break;
    case BodyShape::kMesh:
      if (!body.mesh_parts.empty()) {
        if (body.mass_kg <= 0.0) throw InputError(context + ": mesh_parts need a mass > 0");
        for (const auto& part : body.mesh_parts) {
          if (part.mesh == nullptr) throw InputError(context + ": a mesh part is empty");
          with_context(context, [&] { validate_mesh(*part.mesh); });
        }
        break;
      }
      if (body.mesh.empty() && body.mesh_data == nullptr) {
        throw InputError(context + ": shape mesh needs a mesh file");
      }
      if (!body.mesh_scale.allFinite() || body.mesh_scale.minCoeff() <= 0.0) {
        throw InputError(context + ": mesh_scale must be > 0 on each axis, got " +
                         vector_text(body.mesh_scale));
      }
      break;
  }
  with_context(context, [&] { body.material.validate(); });
}

}  // namespace

const Scene::Robot& Scene::find_robot(std::string_view name) const {
  for (const Robot& robot : robots_) {
    if (robot.name == name) return robot;
  }
  throw InputError("scene has no robot '" + std::string(name) +
                   "'; robots: " + list_names(robots_));
}

MultiBodyHandle Scene::robot(std::string_view name) const { return find_robot(name).handle; }

const std::shared_ptr<const RobotModel>& Scene::robot_model(std::string_view name) const {
  return find_robot(name).model;
}

BodyHandle Scene::body(std::string_view name) const {
  for (const Body& body : bodies_) {
    if (body.name == name) return body.handle;
  }
  throw InputError("scene has no body '" + std::string(name) + "'; bodies: " + list_names(bodies_));
}

SensorHandle Scene::sensor(std::string_view name) const { return find_sensor(name).handle; }

const Scene::SensorPlacement& Scene::sensor_placement(std::string_view name) const {
  return find_sensor(name).placement;
}

const Scene::Sensor& Scene::find_sensor(std::string_view name) const {
  for (const Sensor& sensor : sensors_) {
    if (sensor.name == name) return sensor;
  }
  throw InputError("scene has no sensor '" + std::string(name) +
                   "'; sensors: " + list_names(sensors_));
}

std::vector<std::string> Scene::robot_names() const {
  std::vector<std::string> names;
  for (const Robot& robot : robots_) names.push_back(robot.name);
  return names;
}

std::vector<std::string> Scene::body_names() const {
  std::vector<std::string> names;
  for (const Body& body : bodies_) names.push_back(body.name);
  return names;
}

std::vector<std::string> Scene::sensor_names() const {
  std::vector<std::string> names;
  for (const Sensor& sensor : sensors_) names.push_back(sensor.name);
  return names;
}

Scene build_scene(const SceneSpec& spec, AssetCache& assets) {
  with_context("scene", [&] { spec.world.validate(); });
  if (spec.has_ground) {
    if (!std::isfinite(spec.ground_height_m)) {
      throw InputError("scene: ground_height_m must be finite, got " +
                       format_double(spec.ground_height_m));
    }
    with_context("scene: ground", [&] { spec.ground_material.validate(); });
  }
  check_names(spec);
  for (const RobotSpec& robot : spec.robots) {
    const std::string context = "scene: robot '" + robot.name + "'";
    check_pose(context, "X_WB", robot.X_WB);
    if (robot.urdf.empty()) throw InputError(context + ": no URDF file given");
    with_context(context, [&] { robot.material.validate(); });
  }
  for (const BodySpec& body : spec.bodies) check_body(body);

  // Assets, then the sensors' links, all before the World exists.
  std::vector<std::shared_ptr<const UrdfModel>> urdfs;
  std::vector<std::shared_ptr<const RobotModel>> models;
  for (const RobotSpec& robot : spec.robots) {
    const std::string context = "scene: robot '" + robot.name + "'";
    with_context(context, [&] {
      urdfs.push_back(assets.urdf(robot.urdf));
      models.push_back(assets.robot_model(robot.urdf));
    });
    const UrdfLink& root = urdfs.back()->links.front();
    if (!robot.fixed_base && root.mass_kg <= 0.0) {
      throw InputError(context + ": a floating base needs a root link with mass; '" + root.name +
                       "' of " + urdfs.back()->source.string() + " has none");
    }
  }
  std::vector<std::shared_ptr<const TriangleMesh>> meshes(spec.bodies.size());
  for (std::size_t i = 0; i < spec.bodies.size(); ++i) {
    const BodySpec& body = spec.bodies[i];
    if (body.shape != BodyShape::kMesh || !body.mesh_parts.empty()) continue;
    if (body.mesh_data != nullptr) {
      meshes[i] = body.mesh_data;
      continue;
    }
    with_context("scene: body '" + body.name + "'",
                 [&] { meshes[i] = assets.mesh(body.mesh, body.mesh_scale); });
  }
  std::vector<std::size_t> sensor_robot(spec.sensors.size());
  std::vector<int> sensor_link(spec.sensors.size());
  for (std::size_t i = 0; i < spec.sensors.size(); ++i) {
    const SensorSpec& sensor = spec.sensors[i];
    const std::string context = "scene: sensor '" + sensor.name + "'";
    check_pose(context, "X_LS", sensor.X_LS);
    std::size_t r = 0;
    while (r < spec.robots.size() && spec.robots[r].name != sensor.robot) ++r;
    if (r == spec.robots.size()) {
      throw InputError(context + ": no robot '" + sensor.robot +
                       "'; robots: " + list_names(spec.robots));
    }
    const UrdfModel& urdf = *urdfs[r];
    const int link = urdf.link_index(sensor.link);
    if (link < 0) {
      throw InputError(context + ": robot '" + sensor.robot + "' (" + urdf.source.string() +
                       ") has no link '" + sensor.link + "'; links: " + list_names(urdf.links));
    }
    sensor_robot[i] = r;
    sensor_link[i] = link;
  }

  Scene scene;
  scene.world_ = std::make_unique<World>(spec.world);
  World& world = *scene.world_;
  if (spec.has_ground) scene.ground_ = world.add_ground(spec.ground_height_m, spec.ground_material);
  for (std::size_t r = 0; r < spec.robots.size(); ++r) {
    const RobotSpec& robot = spec.robots[r];
    with_context("scene: robot '" + robot.name + "'", [&] {
      const MultiBodyHandle handle =
          world.add_multibody(*urdfs[r], robot.X_WB, robot.fixed_base, robot.name, robot.material);
      scene.robots_.push_back({robot.name, handle, models[r]});
    });
  }
  for (std::size_t i = 0; i < spec.bodies.size(); ++i) {
    const BodySpec& body = spec.bodies[i];
    BodyHandle handle;
    switch (body.shape) {
      case BodyShape::kBox:
        handle = world.add_box(body.name, body.size_m, body.mass_kg, body.X_WB, body.material);
        break;
      case BodyShape::kSphere:
        handle = world.add_sphere(body.name, body.radius_m, body.mass_kg, body.X_WB, body.material);
        break;
      case BodyShape::kMesh:
        if (!body.mesh_parts.empty()) {
          handle = world.add_compound_body(body.name, body.mesh_parts, body.mass_kg, body.X_WB,
                                           body.material);
          break;
        }
        handle = world.add_mesh_body(body.name, meshes[i], body.mass_kg, body.X_WB, body.material);
        break;
    }
    scene.bodies_.push_back({body.name, handle});
  }
  for (std::size_t i = 0; i < spec.sensors.size(); ++i) {
    const SensorSpec& sensor = spec.sensors[i];
    const SensorHandle handle =
        world.add_ft_sensor(scene.robots_[sensor_robot[i]].handle, sensor_link[i], sensor.X_LS);
    scene.sensors_.push_back({sensor.name, handle, {sensor.robot, sensor_link[i], sensor.X_LS}});
  }
  return scene;
}

}  // namespace tandem
