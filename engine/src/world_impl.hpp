#pragma once

// Private parts of World shared by its sources (internal to tandem_engine): world.cpp (the World
// itself: bodies, grasps, the step), multibody_builder.cpp (URDF to btMultiBody), ft_sensor.cpp,
// soft_body.cpp, divergence_check.cpp, contact_query.cpp.

#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletSoftBody/btSoftBody.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftMultiBodyDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bullet_shapes.hpp"
#include "tandem/core/format.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/engine/link_weld_constraint.hpp"
#include "tandem/engine/triangle_mesh.hpp"
#include "tandem/engine/world.hpp"

namespace tandem {

namespace detail {

inline void require(bool ok, const std::string& what) {
  if (!ok) throw InputError(what);
}

inline void apply_material(btCollisionObject& object, const ContactMaterial& m) {
  object.setFriction(m.friction);
  object.setRollingFriction(m.rolling_friction);
  object.setRestitution(m.restitution);
  if (m.contact_stiffness_n_per_m > 0.0) {
    object.setContactStiffnessAndDamping(m.contact_stiffness_n_per_m, m.contact_damping_n_s_per_m);
  }
}

}  // namespace detail

// Members are destroyed in reverse order: the dynamics world before the solver, broadphase,
// dispatcher and configuration it refers to; the shapes and meshes last (colliders refer to them,
// and World destroys every collider before its Impl).
struct World::Impl {
  std::unique_ptr<btSoftBodyRigidBodyCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btBroadphaseInterface> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<detail::BvhMesh>> bvh_meshes;
  std::map<std::string, std::shared_ptr<const TriangleMesh>> meshes;
  std::unique_ptr<btSoftMultiBodyDynamicsWorld> world;
  // Body-to-body welds (World::weld_bodies), removed from `world` before the bodies.
  std::vector<std::unique_ptr<btTypedConstraint>> welds;

  btCollisionShape* keep(std::unique_ptr<btCollisionShape> shape) {
    shapes.push_back(std::move(shape));
    return shapes.back().get();
  }

  std::shared_ptr<const TriangleMesh> mesh(const std::filesystem::path& path,
                                           const Eigen::Vector3d& scale) {
    const std::string key = path.string() + '|' + format_double(scale.x()) + ',' +
                            format_double(scale.y()) + ',' + format_double(scale.z());
    auto it = meshes.find(key);
    if (it != meshes.end()) return it->second;
    auto loaded = load_mesh(path, scale);
    meshes.emplace(key, loaded);
    return loaded;
  }
};

struct World::Body {
  std::string name;
  std::unique_ptr<btRigidBody> rigid;
  std::shared_ptr<const TriangleMesh> mesh;
  BodyGeometry geometry;
};

struct World::Grasp {
  MultiBodyHandle robot;
  int link = -1;
  BodyHandle body;
  std::unique_ptr<LinkWeldConstraint> constraint;
  std::string grasp_text;  // the events, made once
  std::string release_text;
  Eigen::Vector3d p_CPivot = Eigen::Vector3d::Zero();      // pivot in the link's COM frame
  Eigen::Matrix3d R_CFrame = Eigen::Matrix3d::Identity();  // constraint frame in the COM frame
  bool active = false;
};

struct World::Sensor {
  MultiBodyHandle robot;
  int link = -1;
  Eigen::Isometry3d X_LS = Eigen::Isometry3d::Identity();
  std::vector<char> on_tool;  // per model link: the link or distal to it
  // The tool's links (model indices, parents first: tool_links[0] == link), their Bullet mass
  // [kg] and principal inertia [kg m^2] (in the link's COM frame C).
  std::vector<int> tool_links;
  std::vector<double> mass_kg;
  std::vector<Eigen::Vector3d> inertia_C;
  std::vector<int> slot;  // per model link: index into tool_links, or -1
  // Velocities of the tool links: angular and of the COM, in C (this step, scratch of the
  // recursion), and in W (the previous step, for the rates of change of momentum).
  std::vector<Eigen::Vector3d> w_C;
  std::vector<Eigen::Vector3d> v_C;
  std::vector<Eigen::Vector3d> w_W_previous;
  std::vector<Eigen::Vector3d> v_W_previous;
  Wrench wrench_S = Wrench::Zero();
};

struct World::Soft {
  std::string name;
  std::unique_ptr<btSoftBody> body;  // registered in the world while the World lives
};

}  // namespace tandem
