#include "tandem/engine/world.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftMultiBodyDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Eigenvalues>
#include <cassert>
#include <cmath>
#include <map>
#include <sstream>

#include "bullet_shapes.hpp"
#include "tandem/engine/link_weld_constraint.hpp"
#include "tandem/engine/triangle_mesh.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {

using detail::to_bt;
using detail::to_eigen;

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw InputError(what);
}

std::string num(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

void apply_material(btCollisionObject& object, const ContactMaterial& m) {
  object.setFriction(m.friction);
  object.setRollingFriction(m.rolling_friction);
  object.setRestitution(m.restitution);
  if (m.contact_stiffness_n_per_m > 0.0) {
    object.setContactStiffnessAndDamping(m.contact_stiffness_n_per_m, m.contact_damping_n_s_per_m);
  }
}

}  // namespace

void WorldParams::validate() const {
  require(std::isfinite(step_s) && step_s > 0.0 && step_s <= 0.1,
          "world.step_s must be in (0, 0.1], got " + num(step_s));
  require(gravity_W.allFinite(), "world.gravity_W must be finite");
  require(solver_iterations >= 1 && solver_iterations <= 1000,
          "world.solver_iterations must be in [1, 1000], got " + num(solver_iterations));
  require(max_position_m > 0.0, "world.max_position_m must be > 0, got " + num(max_position_m));
  require(max_speed_m_per_s > 0.0,
          "world.max_speed_m_per_s must be > 0, got " + num(max_speed_m_per_s));
  require(max_angular_speed_rad_per_s > 0.0,
          "world.max_angular_speed_rad_per_s must be > 0, got " + num(max_angular_speed_rad_per_s));
}

void ContactMaterial::validate() const {
  require(std::isfinite(friction) && friction >= 0.0,
          "material.friction must be >= 0, got " + num(friction));
  require(std::isfinite(rolling_friction) && rolling_friction >= 0.0,
          "material.rolling_friction must be >= 0, got " + num(rolling_friction));
  require(std::isfinite(restitution) && restitution >= 0.0 && restitution <= 1.0,
          "material.restitution must be in [0, 1], got " + num(restitution));
  require(std::isfinite(contact_stiffness_n_per_m) && contact_stiffness_n_per_m >= 0.0,
          "material.contact_stiffness_n_per_m must be >= 0, got " + num(contact_stiffness_n_per_m));
  require(std::isfinite(contact_damping_n_s_per_m) && contact_damping_n_s_per_m >= 0.0,
          "material.contact_damping_n_s_per_m must be >= 0, got " + num(contact_damping_n_s_per_m));
}

void SoftPatchParams::validate() const {
  require(corner00_W.allFinite() && corner10_W.allFinite() && corner01_W.allFinite(),
          "soft_patch corners must be finite");
  require((corner10_W - corner00_W).cross(corner01_W - corner00_W).norm() > 1e-9,
          "soft_patch corners must span a non-degenerate rectangle");
  require(
      nodes_x >= 2 && nodes_y >= 2 && nodes_x * nodes_y <= 100000,
      "soft_patch.nodes_x and nodes_y must be >= 2, got " + num(nodes_x) + " x " + num(nodes_y));
  require(std::isfinite(mass_kg) && mass_kg > 0.0,
          "soft_patch.mass_kg must be > 0, got " + num(mass_kg));
  require(linear_stiffness > 0.0 && linear_stiffness <= 1.0,
          "soft_patch.linear_stiffness must be in (0, 1], got " + num(linear_stiffness));
  require(bending_stiffness > 0.0 && bending_stiffness <= 1.0,
          "soft_patch.bending_stiffness must be in (0, 1], got " + num(bending_stiffness));
  require(friction >= 0.0, "soft_patch.friction must be >= 0, got " + num(friction));
  require(damping >= 0.0 && damping < 1.0,
          "soft_patch.damping must be in [0, 1), got " + num(damping));
  require(position_iterations >= 1,
          "soft_patch.position_iterations must be >= 1, got " + num(position_iterations));
}

struct World::Impl {
  std::unique_ptr<btSoftBodyRigidBodyCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btBroadphaseInterface> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btSoftMultiBodyDynamicsWorld> world;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<detail::BvhMesh>> bvh_meshes;
  std::map<std::string, std::shared_ptr<const TriangleMesh>> meshes;

  btCollisionShape* keep(std::unique_ptr<btCollisionShape> shape) {
    shapes.push_back(std::move(shape));
    return shapes.back().get();
  }

  std::shared_ptr<const TriangleMesh> mesh(const std::filesystem::path& path,
                                           const Eigen::Vector3d& scale) {
    std::ostringstream key;
    key << path.string() << '|' << scale.x() << ',' << scale.y() << ',' << scale.z();
    auto it = meshes.find(key.str());
    if (it != meshes.end()) return it->second;
    auto loaded = load_mesh(path, scale);
    meshes.emplace(key.str(), loaded);
    return loaded;
  }
};

struct World::Body {
  std::string name;
  std::unique_ptr<btRigidBody> rigid;
  std::shared_ptr<const TriangleMesh> mesh;
};

struct World::Grasp {
  MultiBodyHandle robot;
  int link = -1;
  BodyHandle body;
  std::unique_ptr<LinkWeldConstraint> constraint;
  Eigen::Vector3d p_CPivot = Eigen::Vector3d::Zero();      // pivot in the link's COM frame
  Eigen::Matrix3d R_CFrame = Eigen::Matrix3d::Identity();  // constraint frame in the COM frame
  bool active = false;
};

struct World::Sensor {
  MultiBodyHandle robot;
  int link = -1;
  Eigen::Isometry3d X_LS = Eigen::Isometry3d::Identity();
  std::vector<char> on_tool;  // per model link: the link or distal to it
  Wrench wrench_S = Wrench::Zero();
};

struct World::Soft {
  std::string name;
  btSoftBody* body = nullptr;  // owned, registered in the world
};

World::World(const WorldParams& params) : params_(params), impl_(std::make_unique<Impl>()) {
  params_.validate();
  Impl& s = *impl_;
  s.config = std::make_unique<btSoftBodyRigidBodyCollisionConfiguration>();
  s.dispatcher = std::make_unique<btCollisionDispatcher>(s.config.get());
  s.broadphase = std::make_unique<btDbvtBroadphase>();
  s.solver = std::make_unique<btMultiBodyConstraintSolver>();
  s.world = std::make_unique<btSoftMultiBodyDynamicsWorld>(s.dispatcher.get(), s.broadphase.get(),
                                                           s.solver.get(), s.config.get());
  btSoftMultiBodyDynamicsWorld& w = *s.world;
  w.setGravity(to_bt(params_.gravity_W));
  w.getWorldInfo().m_gravity = to_bt(params_.gravity_W);
  w.getWorldInfo().m_sparsesdf.Initialize();
  w.getWorldInfo().air_density = 0.0;
  btContactSolverInfo& info = w.getSolverInfo();
  info.m_numIterations = params_.solver_iterations;
  info.m_solverMode &= ~SOLVER_RANDMIZE_ORDER;
  info.m_timeStep = params_.step_s;
  w.getDispatchInfo().m_deterministicOverlappingPairs = true;
}

World::~World() {
  btSoftMultiBodyDynamicsWorld& w = *impl_->world;
  for (auto& g : grasps_) {
    if (g->active) w.removeMultiBodyConstraint(g->constraint.get());
  }
  for (auto& soft : softs_) {
    w.removeSoftBody(soft->body);
    delete soft->body;
  }
  for (auto& body : bodies_) w.removeRigidBody(body->rigid.get());
  for (auto& mb : multibodies_) {
    for (auto& limit : mb->limits_) w.removeMultiBodyConstraint(limit.get());
    for (auto& collider : mb->colliders_) w.removeCollisionObject(collider.get());
    w.removeMultiBody(mb->body_);
  }
}

btMultiBodyDynamicsWorld& World::bullet() { return *impl_->world; }

MultiBody& World::multibody(MultiBodyHandle handle) {
  assert(handle.index >= 0 && handle.index < static_cast<int>(multibodies_.size()));
  return *multibodies_[static_cast<std::size_t>(handle.index)];
}

const MultiBody& World::multibody(MultiBodyHandle handle) const {
  assert(handle.index >= 0 && handle.index < static_cast<int>(multibodies_.size()));
  return *multibodies_[static_cast<std::size_t>(handle.index)];
}

MultiBodyHandle World::add_multibody(const UrdfModel& model, const Eigen::Isometry3d& X_WBase,
                                     bool fixed_base, std::string name,
                                     const ContactMaterial& material) {
  material.validate();
  require(!model.links.empty(), model.source.string() + ": model has no links");
  require(fixed_base || model.links[0].mass_kg > 0.0,
          model.source.string() + ": root link '" + model.links[0].name +
              "' has no mass; it can only be a fixed base");
  auto mb = std::unique_ptr<MultiBody>(new MultiBody());
  mb->name_ = name.empty() ? model.name : std::move(name);
  mb->model_ = model;
  const std::size_t n = model.links.size();

  // Bullet wants each body frame at the centre of mass with principal axes: C.
  std::vector<Eigen::Isometry3d> X_LC(n);
  std::vector<Eigen::Vector3d> inertia_diag(n);
  for (std::size_t i = 0; i < n; ++i) {
    const UrdfLink& link = model.links[i];
    X_LC[i] = link.X_LI;
    inertia_diag[i] = Eigen::Vector3d::Zero();
    if (link.mass_kg > 0.0) {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(link.inertia_I_kg_m2);
      Eigen::Matrix3d V = eig.eigenvectors();
      if (V.determinant() < 0.0) V.col(2) = -V.col(2);
      X_LC[i].linear() = link.X_LI.linear() * V;
      inertia_diag[i] = eig.eigenvalues();
    }
    mb->X_CL_.push_back(X_LC[i].inverse());
  }

  const int num_links = static_cast<int>(n) - 1;
  auto* body =
      new btMultiBody(num_links, model.links[0].mass_kg, to_bt(inertia_diag[0]), fixed_base, false);
  mb->body_ = body;
  body->setBaseWorldTransform(to_bt(X_WBase * X_LC[0]));
  for (int b = 0; b < num_links; ++b) {
    const std::size_t i = static_cast<std::size_t>(b) + 1;
    const UrdfJoint& joint = model.joints[static_cast<std::size_t>(b)];
    assert(joint.child_link == static_cast<int>(i));
    const std::size_t p = static_cast<std::size_t>(joint.parent_link);
    const Eigen::Isometry3d X_CpJ = mb->X_CL_[p] * joint.X_PJ;
    const Eigen::Isometry3d& X_CiL = mb->X_CL_[i];
    const Eigen::Matrix3d R_CiCp = X_CiL.linear() * X_CpJ.linear().transpose();
    btQuaternion rot_parent_to_this;
    to_bt(R_CiCp).getRotation(rot_parent_to_this);
    const btVector3 parent_com_to_pivot = to_bt(Eigen::Vector3d(X_CpJ.translation()));
    const btVector3 pivot_to_com = to_bt(Eigen::Vector3d(-X_CiL.translation()));
    const btVector3 axis = to_bt(Eigen::Vector3d(X_CiL.linear() * joint.axis_J));
    const int parent = static_cast<int>(p) - 1;
    const double mass = model.links[i].mass_kg;
    switch (joint.type) {
      case JointType::kRevolute:
        body->setupRevolute(b, mass, to_bt(inertia_diag[i]), parent, rot_parent_to_this, axis,
                            parent_com_to_pivot, pivot_to_com, true);
        break;
      case JointType::kPrismatic:
        body->setupPrismatic(b, mass, to_bt(inertia_diag[i]), parent, rot_parent_to_this, axis,
                             parent_com_to_pivot, pivot_to_com, true);
        break;
      case JointType::kFixed:
        body->setupFixed(b, mass, to_bt(inertia_diag[i]), parent, rot_parent_to_this,
                         parent_com_to_pivot, pivot_to_com);
        break;
    }
    if (joint.type != JointType::kFixed) {
      mb->dof_links_.push_back(b);
      mb->dof_damping_.push_back(joint.damping);
      mb->dof_effort_.push_back(joint.effort);
    }
  }
  body->finalizeMultiDof();
  body->setHasSelfCollision(false);
  body->setLinearDamping(0.0);
  body->setAngularDamping(0.0);
  body->setUseGyroTerm(true);
  body->setMaxCoordinateVelocity(1e4);
  btSoftMultiBodyDynamicsWorld& w = *impl_->world;
  w.addMultiBody(body);

  // Colliders: one compound per link. A link without geometry gets a tiny sphere that collides
  // with nothing, so that every link has a collider (Bullet skips some logic otherwise).
  for (std::size_t i = 0; i < n; ++i) {
    const UrdfLink& link = model.links[i];
    const int b = static_cast<int>(i) - 1;
    const bool is_static = fixed_base && i == 0;
    auto compound = std::make_unique<btCompoundShape>();
    for (const UrdfCollider& c : link.colliders) {
      const UrdfGeometry& g = c.geometry;
      btCollisionShape* child = nullptr;
      switch (g.type) {
        case GeometryType::kBox:
          child =
              impl_->keep(std::make_unique<btBoxShape>(to_bt(Eigen::Vector3d(g.box_size_m / 2))));
          break;
        case GeometryType::kSphere:
          child = impl_->keep(std::make_unique<btSphereShape>(g.radius_m));
          break;
        case GeometryType::kCylinder:
          child = impl_->keep(std::make_unique<btCylinderShapeZ>(
              btVector3(g.radius_m, g.radius_m, g.length_m / 2)));
          break;
        case GeometryType::kMesh: {
          const auto mesh = impl_->mesh(g.mesh_path, g.mesh_scale);
          if (is_static) {
            impl_->bvh_meshes.push_back(detail::make_bvh_mesh(*mesh));
            child = impl_->bvh_meshes.back()->shape.get();
          } else {
            child = impl_->keep(detail::make_convex_hull(*mesh));
          }
          break;
        }
      }
      compound->addChildShape(to_bt(mb->X_CL_[i] * c.X_LG), child);
    }
    const bool has_geometry = !link.colliders.empty();
    if (!has_geometry) {
      compound->addChildShape(btTransform::getIdentity(),
                              impl_->keep(std::make_unique<btSphereShape>(1e-3)));
    }
    auto collider = std::make_unique<btMultiBodyLinkCollider>(body, b);
    collider->setCollisionShape(impl_->keep(std::move(compound)));
    btTransform X_WC;
    X_WC.setOrigin(body->localPosToWorld(b, btVector3(0, 0, 0)));
    X_WC.setBasis(body->localFrameToWorld(b, btMatrix3x3::getIdentity()));
    collider->setWorldTransform(X_WC);
    apply_material(*collider, material);
    int group = is_static ? btBroadphaseProxy::StaticFilter : btBroadphaseProxy::DefaultFilter;
    int mask = is_static ? btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter
                         : btBroadphaseProxy::AllFilter;
    if (!has_geometry) {
      group = 0;
      mask = 0;
    }
    w.addCollisionObject(collider.get(), group, mask);
    if (b < 0) {
      body->setBaseCollider(collider.get());
    } else {
      body->getLink(b).m_collider = collider.get();
    }
    mb->colliders_.push_back(std::move(collider));
  }

  for (int b = 0; b < num_links; ++b) {
    const UrdfJoint& joint = model.joints[static_cast<std::size_t>(b)];
    if (joint.has_limits) {
      auto limit =
          std::make_unique<btMultiBodyJointLimitConstraint>(body, b, joint.lower, joint.upper);
      w.addMultiBodyConstraint(limit.get());
      mb->limits_.push_back(std::move(limit));
    }
    // Coulomb friction <dynamics friction="F">: a velocity constraint towards 0 whose impulse per
    // step is bounded by F dt, so the joint sticks while the other torques stay below F and
    // slides against exactly F otherwise (implicit: no chatter at zero velocity).
    if (joint.type != JointType::kFixed && joint.friction > 0.0) {
      auto friction =
          std::make_unique<btMultiBodyJointMotor>(body, b, 0.0, joint.friction * params_.step_s);
      w.addMultiBodyConstraint(friction.get());
      mb->limits_.push_back(std::move(friction));
    }
  }
  mb->tau_commanded_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mb->dof_links_.size()));
  mb->tau_applied_ = mb->tau_commanded_;
  mb->refresh_kinematics();
  multibodies_.push_back(std::move(mb));
  return MultiBodyHandle{static_cast<int>(multibodies_.size()) - 1};
}

BodyHandle World::add_body(std::string name, std::unique_ptr<Body> body, double mass_kg,
                           const Eigen::Isometry3d& X_WB, const ContactMaterial& material) {
  material.validate();
  require(!name.empty(), "body name must not be empty");
  require(find_body(name).index < 0, "body name '" + name + "' is already used");
  require(std::isfinite(mass_kg) && mass_kg >= 0.0,
          "body '" + name + "': mass_kg must be >= 0, got " + num(mass_kg));
  body->name = std::move(name);
  btRigidBody& rb = *body->rigid;
  rb.setWorldTransform(to_bt(X_WB));
  apply_material(rb, material);
  rb.setDamping(0.0, 0.0);
  if (mass_kg > 0.0) rb.setActivationState(DISABLE_DEACTIVATION);
  const int group =
      mass_kg > 0.0 ? btBroadphaseProxy::DefaultFilter : btBroadphaseProxy::StaticFilter;
  const int mask = mass_kg > 0.0 ? btBroadphaseProxy::AllFilter
                                 : btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter;
  impl_->world->addRigidBody(&rb, group, mask);
  bodies_.push_back(std::move(body));
  return BodyHandle{static_cast<int>(bodies_.size()) - 1};
}

namespace {
std::unique_ptr<btRigidBody> make_rigid(btCollisionShape* shape, double mass_kg) {
  btVector3 inertia(0, 0, 0);
  if (mass_kg > 0.0) shape->calculateLocalInertia(mass_kg, inertia);
  btRigidBody::btRigidBodyConstructionInfo info(mass_kg, nullptr, shape, inertia);
  return std::make_unique<btRigidBody>(info);
}
}  // namespace

BodyHandle World::add_box(std::string name, const Eigen::Vector3d& size_m, double mass_kg,
                          const Eigen::Isometry3d& X_WB, const ContactMaterial& material) {
  require(size_m.allFinite() && size_m.minCoeff() > 0.0,
          "box '" + name + "': size_m must be positive");
  auto body = std::make_unique<Body>();
  btCollisionShape* shape =
      impl_->keep(std::make_unique<btBoxShape>(to_bt(Eigen::Vector3d(size_m / 2))));
  body->rigid = make_rigid(shape, mass_kg);
  return add_body(std::move(name), std::move(body), mass_kg, X_WB, material);
}

BodyHandle World::add_sphere(std::string name, double radius_m, double mass_kg,
                             const Eigen::Isometry3d& X_WB, const ContactMaterial& material) {
  require(std::isfinite(radius_m) && radius_m > 0.0,
          "sphere '" + name + "': radius_m must be > 0, got " + num(radius_m));
  auto body = std::make_unique<Body>();
  btCollisionShape* shape = impl_->keep(std::make_unique<btSphereShape>(radius_m));
  body->rigid = make_rigid(shape, mass_kg);
  return add_body(std::move(name), std::move(body), mass_kg, X_WB, material);
}

BodyHandle World::add_mesh_body(std::string name, std::shared_ptr<const TriangleMesh> mesh,
                                double mass_kg, const Eigen::Isometry3d& X_WB,
                                const ContactMaterial& material) {
  require(mesh != nullptr && !mesh->triangles.empty(), "mesh body '" + name + "': empty mesh");
  auto body = std::make_unique<Body>();
  btCollisionShape* shape = nullptr;
  if (mass_kg > 0.0) {
    shape = impl_->keep(detail::make_convex_hull(*mesh));
  } else {
    impl_->bvh_meshes.push_back(detail::make_bvh_mesh(*mesh));
    shape = impl_->bvh_meshes.back()->shape.get();
  }
  body->rigid = make_rigid(shape, mass_kg);
  body->mesh = std::move(mesh);
  return add_body(std::move(name), std::move(body), mass_kg, X_WB, material);
}

BodyHandle World::add_ground(double height_m, const ContactMaterial& material) {
  require(std::isfinite(height_m), "ground height_m must be finite");
  auto body = std::make_unique<Body>();
  // A large box rather than btStaticPlaneShape: soft bodies collide through signed distance
  // fields, which Bullet builds only for convex shapes.
  constexpr double kHalfSize = 50.0;
  btCollisionShape* shape =
      impl_->keep(std::make_unique<btBoxShape>(btVector3(kHalfSize, kHalfSize, 0.5)));
  body->rigid = make_rigid(shape, 0.0);
  std::string name = "ground";
  while (find_body(name).index >= 0) name += "_";
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  X_WG.translation().z() = height_m - 0.5;
  return add_body(name, std::move(body), 0.0, X_WG, material);
}

const std::string& World::body_name(BodyHandle body) const {
  return bodies_.at(static_cast<std::size_t>(body.index))->name;
}

BodyHandle World::find_body(std::string_view name) const {
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    if (bodies_[i]->name == name) return BodyHandle{static_cast<int>(i)};
  }
  return BodyHandle{};
}

Eigen::Isometry3d World::body_pose(BodyHandle body) const {
  return to_eigen(bodies_.at(static_cast<std::size_t>(body.index))->rigid->getWorldTransform());
}

Eigen::Vector3d World::body_linear_velocity(BodyHandle body) const {
  return to_eigen(bodies_.at(static_cast<std::size_t>(body.index))->rigid->getLinearVelocity());
}

Eigen::Vector3d World::body_angular_velocity(BodyHandle body) const {
  return to_eigen(bodies_.at(static_cast<std::size_t>(body.index))->rigid->getAngularVelocity());
}

void World::set_body_pose(BodyHandle body, const Eigen::Isometry3d& X_WB) {
  btRigidBody& rb = *bodies_.at(static_cast<std::size_t>(body.index))->rigid;
  rb.setWorldTransform(to_bt(X_WB));
  rb.setInterpolationWorldTransform(to_bt(X_WB));
}

void World::set_body_velocity(BodyHandle body, const Eigen::Vector3d& v_W,
                              const Eigen::Vector3d& w_W) {
  btRigidBody& rb = *bodies_.at(static_cast<std::size_t>(body.index))->rigid;
  rb.setLinearVelocity(to_bt(v_W));
  rb.setAngularVelocity(to_bt(w_W));
}

void World::set_body_material(BodyHandle body, const ContactMaterial& material) {
  material.validate();
  apply_material(*bodies_.at(static_cast<std::size_t>(body.index))->rigid, material);
}

GraspHandle World::make_grasp(MultiBodyHandle robot, int link, BodyHandle body) {
  MultiBody& mb = multibody(robot);
  require(link >= 0 && link < mb.num_links(),
          "grasp: link " + num(link) + " out of range for '" + mb.name() + "'");
  Body& target = *bodies_.at(static_cast<std::size_t>(body.index));
  require(target.rigid->getInvMass() > 0.0,
          "grasp: body '" + target.name + "' is static; only dynamic bodies can be grasped");
  const int b = MultiBody::bullet_link(link);
  btMultiBody& bt = mb.bullet();
  // Link centre-of-mass frame C and body frame B in W.
  const Eigen::Matrix3d R_WC = to_eigen(bt.localFrameToWorld(b, btMatrix3x3::getIdentity()));
  const Eigen::Vector3d p_WC = to_eigen(bt.localPosToWorld(b, btVector3(0, 0, 0)));
  const Eigen::Isometry3d X_WB = to_eigen(target.rigid->getCenterOfMassTransform());
  auto grasp = std::make_unique<Grasp>();
  grasp->robot = robot;
  grasp->link = link;
  grasp->body = body;
  // Pivot at the body's origin; constraint frame = the body's axes (frame in B is identity, so
  // Bullet's error term is R_frameA^T R_WC^T R_WB, zero while welded).
  grasp->p_CPivot = R_WC.transpose() * (X_WB.translation() - p_WC);
  grasp->R_CFrame = R_WC.transpose() * X_WB.linear();
  grasp->constraint = std::make_unique<LinkWeldConstraint>(
      &bt, b, target.rigid.get(), to_bt(grasp->p_CPivot), btVector3(0, 0, 0),
      to_bt(grasp->R_CFrame), btMatrix3x3::getIdentity());
  grasp->constraint->setMaxAppliedImpulse(1e6);
  impl_->world->addMultiBodyConstraint(grasp->constraint.get());
  grasp->active = true;
  grasps_.push_back(std::move(grasp));
  return GraspHandle{static_cast<int>(grasps_.size()) - 1};
}

void World::release(GraspHandle grasp) {
  Grasp& g = *grasps_.at(static_cast<std::size_t>(grasp.index));
  if (!g.active) return;
  impl_->world->removeMultiBodyConstraint(g.constraint.get());
  g.active = false;
}

bool World::is_held(GraspHandle grasp) const {
  return grasps_.at(static_cast<std::size_t>(grasp.index))->active;
}

SensorHandle World::add_ft_sensor(MultiBodyHandle robot, int link, const Eigen::Isometry3d& X_LS) {
  const MultiBody& mb = multibody(robot);
  require(link >= 0 && link < mb.num_links(),
          "ft sensor: link " + num(link) + " out of range for '" + mb.name() + "'");
  auto sensor = std::make_unique<Sensor>();
  sensor->robot = robot;
  sensor->link = link;
  sensor->X_LS = X_LS;
  sensor->on_tool.resize(static_cast<std::size_t>(mb.num_links()));
  for (int l = 0; l < mb.num_links(); ++l) {
    sensor->on_tool[static_cast<std::size_t>(l)] = mb.is_in_subtree(l, link) ? 1 : 0;
  }
  sensors_.push_back(std::move(sensor));
  return SensorHandle{static_cast<int>(sensors_.size()) - 1};
}

const Wrench& World::sensor_wrench(SensorHandle sensor) const {
  return sensors_.at(static_cast<std::size_t>(sensor.index))->wrench_S;
}

SoftBodyHandle World::add_soft_patch(std::string name, const SoftPatchParams& p) {
  p.validate();
  btSoftMultiBodyDynamicsWorld& w = *impl_->world;
  const Eigen::Vector3d c11 = p.corner10_W + p.corner01_W - p.corner00_W;
  btSoftBody* sb = btSoftBodyHelpers::CreatePatch(w.getWorldInfo(), to_bt(p.corner00_W),
                                                  to_bt(p.corner10_W), to_bt(p.corner01_W),
                                                  to_bt(c11), p.nodes_x, p.nodes_y, 0, true);
  btSoftBody::Material* material = sb->m_materials[0];
  material->m_kLST = p.linear_stiffness;
  btSoftBody::Material* bending = sb->appendMaterial();
  bending->m_kLST = p.bending_stiffness;
  sb->generateBendingConstraints(2, bending);
  sb->m_cfg.piterations = p.position_iterations;
  sb->m_cfg.kDF = p.friction;
  sb->m_cfg.kDP = p.damping;
  sb->m_cfg.collisions = btSoftBody::fCollision::SDF_RS;
  sb->setTotalMass(p.mass_kg, false);
  sb->getCollisionShape()->setMargin(0.005);
  w.addSoftBody(sb);
  auto soft = std::make_unique<Soft>();
  soft->name = std::move(name);
  soft->body = sb;
  softs_.push_back(std::move(soft));
  return SoftBodyHandle{static_cast<int>(softs_.size()) - 1};
}

void World::anchor_soft_node(SoftBodyHandle patch, const Eigen::Vector3d& p_W, BodyHandle body) {
  btSoftBody& sb = *softs_.at(static_cast<std::size_t>(patch.index))->body;
  Body& target = *bodies_.at(static_cast<std::size_t>(body.index));
  require(target.rigid->getInvMass() > 0.0,
          "soft anchor: body '" + target.name + "' must be dynamic");
  int best = 0;
  double best_d2 = INFINITY;
  for (int i = 0; i < sb.m_nodes.size(); ++i) {
    const double d2 = (to_eigen(sb.m_nodes[i].m_x) - p_W).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  sb.appendAnchor(best, target.rigid.get(), true, 1.0);
}

int World::soft_node_count(SoftBodyHandle patch) const {
  return softs_.at(static_cast<std::size_t>(patch.index))->body->m_nodes.size();
}

Eigen::Vector3d World::soft_node_position(SoftBodyHandle patch, int node) const {
  const btSoftBody& sb = *softs_.at(static_cast<std::size_t>(patch.index))->body;
  assert(node >= 0 && node < sb.m_nodes.size());
  return to_eigen(sb.m_nodes[node].m_x);
}

bool World::step() {
  if (diverged()) return false;
  for (auto& mb : multibodies_) mb->apply_joint_torques();
  impl_->world->stepSimulation(params_.step_s, 0, params_.step_s);
  for (auto& mb : multibodies_) mb->body_->clearForcesAndTorques();
  ++steps_;
  update_sensors();
  check_divergence();
  return !diverged();
}

void World::update_sensors() {
  if (sensors_.empty()) return;
  const double inv_dt = 1.0 / params_.step_s;
  btDispatcher& dispatcher = *impl_->dispatcher;
  const int manifolds = dispatcher.getNumManifolds();
  for (auto& sensor_ptr : sensors_) {
    Sensor& s = *sensor_ptr;
    const MultiBody& mb = multibody(s.robot);
    const btMultiBody* target = mb.body_;
    const Eigen::Isometry3d X_WS = mb.link_pose(s.link) * s.X_LS;
    const Eigen::Vector3d p_WS = X_WS.translation();
    Eigen::Vector3d f_W = Eigen::Vector3d::Zero();
    Eigen::Vector3d tau_W = Eigen::Vector3d::Zero();
    auto on_tool = [&](const btCollisionObject* object) {
      const btMultiBodyLinkCollider* collider = btMultiBodyLinkCollider::upcast(object);
      return collider != nullptr && collider->m_multiBody == target &&
             s.on_tool[static_cast<std::size_t>(collider->m_link + 1)] != 0;
    };
    for (int m = 0; m < manifolds; ++m) {
      const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
      const bool tool0 = on_tool(manifold->getBody0());
      const bool tool1 = on_tool(manifold->getBody1());
      if (tool0 == tool1) continue;  // not touching the tool, or internal to it
      const double sign = tool0 ? 1.0 : -1.0;
      for (int k = 0; k < manifold->getNumContacts(); ++k) {
        const btManifoldPoint& pt = manifold->getContactPoint(k);
        const btVector3 impulse = pt.m_normalWorldOnB * pt.m_appliedImpulse +
                                  pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                                  pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2;
        const Eigen::Vector3d f = sign * inv_dt * to_eigen(impulse);
        const Eigen::Vector3d p =
            to_eigen(tool0 ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
        f_W += f;
        tau_W += (p - p_WS).cross(f);
      }
    }
    for (const auto& g_ptr : grasps_) {
      const Grasp& g = *g_ptr;
      if (!g.active || g.robot.index != s.robot.index ||
          s.on_tool[static_cast<std::size_t>(g.link)] == 0) {
        continue;
      }
      const Eigen::Isometry3d X_WC = mb.com_pose(g.link);
      const Eigen::Vector3d p_WPivot = X_WC * g.p_CPivot;
      const Eigen::Matrix3d R_WFrame = X_WC.linear() * g.R_CFrame;
      Eigen::Vector3d f = Eigen::Vector3d::Zero();
      Eigen::Vector3d tau = Eigen::Vector3d::Zero();
      for (int row = 0; row < 3; ++row) {
        f[row] = g.constraint->getAppliedImpulse(row) * inv_dt;
        tau += R_WFrame.col(row) * (g.constraint->getAppliedImpulse(row + 3) * inv_dt);
      }
      f_W += f;
      tau_W += tau + (p_WPivot - p_WS).cross(f);
    }
    const Eigen::Matrix3d R_SW = X_WS.linear().transpose();
    s.wrench_S.head<3>() = R_SW * f_W;
    s.wrench_S.tail<3>() = R_SW * tau_W;
  }
}

void World::check_divergence() {
  const double max_p = params_.max_position_m;
  const double max_v = params_.max_speed_m_per_s;
  const double max_w = params_.max_angular_speed_rad_per_s;
  auto bad_vector = [](const btVector3& v, double limit) {
    return !(std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z())) ||
           v.length() > limit;
  };
  for (const auto& mb : multibodies_) {
    const btMultiBody& b = *mb->body_;
    if (bad_vector(b.getBasePos(), max_p) || bad_vector(b.getBaseVel(), max_v) ||
        bad_vector(b.getBaseOmega(), max_w)) {
      status_ = Status::diverged(mb->name_ + "." + mb->model_.links[0].name);
      return;
    }
    for (std::size_t k = 0; k < mb->dof_links_.size(); ++k) {
      const int link = mb->dof_links_[k];
      const double q = b.getJointPos(link);
      const double qd = b.getJointVel(link);
      const bool revolute =
          mb->model_.joints[static_cast<std::size_t>(link)].type == JointType::kRevolute;
      const double limit = revolute ? max_w : max_v;
      if (!std::isfinite(q) || !std::isfinite(qd) || std::abs(qd) > limit ||
          (!revolute && std::abs(q) > max_p)) {
        status_ = Status::diverged(mb->name_ + "." + mb->dof_name(static_cast<int>(k)));
        return;
      }
    }
  }
  for (const auto& body : bodies_) {
    const btRigidBody& rb = *body->rigid;
    if (rb.getInvMass() == 0.0) continue;
    if (bad_vector(rb.getCenterOfMassPosition(), max_p) ||
        bad_vector(rb.getLinearVelocity(), max_v) || bad_vector(rb.getAngularVelocity(), max_w)) {
      status_ = Status::diverged(body->name);
      return;
    }
  }
  for (const auto& soft : softs_) {
    const btSoftBody& sb = *soft->body;
    for (int i = 0; i < sb.m_nodes.size(); ++i) {
      if (bad_vector(sb.m_nodes[i].m_x, max_p) || bad_vector(sb.m_nodes[i].m_v, max_v)) {
        status_ = Status::diverged(soft->name);
        return;
      }
    }
  }
}

}  // namespace tandem
