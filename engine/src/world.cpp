#include "tandem/engine/world.hpp"

#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <cassert>
#include <cmath>

#include "world_impl.hpp"

namespace tandem {

using detail::apply_material;
using detail::require;
using detail::to_bt;
using detail::to_eigen;

void WorldParams::validate() const {
  require(std::isfinite(step_s) && step_s > 0.0 && step_s <= 0.1,
          "world.step_s must be in (0, 0.1], got " + format_double(step_s));
  require(gravity_W.allFinite(), "world.gravity_W must be finite");
  require(solver_iterations >= 1 && solver_iterations <= 1000,
          "world.solver_iterations must be in [1, 1000], got " + format_double(solver_iterations));
  require(max_position_m > 0.0,
          "world.max_position_m must be > 0, got " + format_double(max_position_m));
  require(max_speed_m_per_s > 0.0,
          "world.max_speed_m_per_s must be > 0, got " + format_double(max_speed_m_per_s));
  require(max_angular_speed_rad_per_s > 0.0, "world.max_angular_speed_rad_per_s must be > 0, got " +
                                                 format_double(max_angular_speed_rad_per_s));
}

void ContactMaterial::validate() const {
  require(std::isfinite(friction) && friction >= 0.0,
          "material.friction must be >= 0, got " + format_double(friction));
  require(std::isfinite(rolling_friction) && rolling_friction >= 0.0,
          "material.rolling_friction must be >= 0, got " + format_double(rolling_friction));
  require(std::isfinite(restitution) && restitution >= 0.0 && restitution <= 1.0,
          "material.restitution must be in [0, 1], got " + format_double(restitution));
  require(std::isfinite(contact_stiffness_n_per_m) && contact_stiffness_n_per_m >= 0.0,
          "material.contact_stiffness_n_per_m must be >= 0, got " +
              format_double(contact_stiffness_n_per_m));
  require(std::isfinite(contact_damping_n_s_per_m) && contact_damping_n_s_per_m >= 0.0,
          "material.contact_damping_n_s_per_m must be >= 0, got " +
              format_double(contact_damping_n_s_per_m));
}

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
  for (auto& weld : impl_->welds) w.removeConstraint(weld.get());
  for (auto& soft : softs_) {
    w.removeSoftBody(soft->body.get());
  }
  for (auto& body : bodies_) w.removeRigidBody(body->rigid.get());
  for (auto& mb : multibodies_) {
    for (auto& limit : mb->limits_) w.removeMultiBodyConstraint(limit.get());
    for (auto& collider : mb->colliders_) w.removeCollisionObject(collider.get());
    w.removeMultiBody(mb->body_.get());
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

BodyHandle World::add_body(std::string name, std::unique_ptr<Body> body, double mass_kg,
                           const Eigen::Isometry3d& X_WB, const ContactMaterial& material) {
  material.validate();
  require(!name.empty(), "body name must not be empty");
  require(find_body(name).index < 0, "body name '" + name + "' is already used");
  require(std::isfinite(mass_kg) && mass_kg >= 0.0,
          "body '" + name + "': mass_kg must be >= 0, got " + format_double(mass_kg));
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
  body->geometry.type = BodyGeometry::Type::kBox;
  body->geometry.size_m = size_m;
  return add_body(std::move(name), std::move(body), mass_kg, X_WB, material);
}

BodyHandle World::add_sphere(std::string name, double radius_m, double mass_kg,
                             const Eigen::Isometry3d& X_WB, const ContactMaterial& material) {
  require(std::isfinite(radius_m) && radius_m > 0.0,
          "sphere '" + name + "': radius_m must be > 0, got " + format_double(radius_m));
  auto body = std::make_unique<Body>();
  btCollisionShape* shape = impl_->keep(std::make_unique<btSphereShape>(radius_m));
  body->rigid = make_rigid(shape, mass_kg);
  body->geometry.type = BodyGeometry::Type::kSphere;
  body->geometry.radius_m = radius_m;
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
  body->geometry.type = BodyGeometry::Type::kMesh;
  body->geometry.mesh = mesh;
  body->mesh = std::move(mesh);
  return add_body(std::move(name), std::move(body), mass_kg, X_WB, material);
}

BodyHandle World::add_compound_body(std::string name, const std::vector<CompoundPart>& parts,
                                    double mass_kg, const Eigen::Isometry3d& X_WB,
                                    const ContactMaterial& material) {
  require(!parts.empty(), "compound body '" + name + "': no parts");
  require(mass_kg > 0.0, "compound body '" + name + "': mass_kg must be > 0");
  auto compound = std::make_unique<btCompoundShape>(false, static_cast<int>(parts.size()));
  auto merged = std::make_shared<TriangleMesh>();
  merged->source = name;
  for (const CompoundPart& part : parts) {
    require(part.mesh != nullptr && !part.mesh->triangles.empty(),
            "compound body '" + name + "': a part without a mesh");
    switch (part.shape) {
      case CompoundPart::Shape::kHull:
        compound->addChildShape(btTransform::getIdentity(),
                                impl_->keep(detail::make_convex_hull(*part.mesh)));
        break;
      case CompoundPart::Shape::kBox:
        require(part.size_m.allFinite() && part.size_m.minCoeff() > 0.0,
                "compound body '" + name + "': a box part needs size_m > 0");
        compound->addChildShape(
            to_bt(part.X_BP),
            impl_->keep(std::make_unique<btBoxShape>(to_bt(Eigen::Vector3d(part.size_m / 2)))));
        break;
      case CompoundPart::Shape::kSphere:
        require(std::isfinite(part.radius_m) && part.radius_m > 0.0,
                "compound body '" + name + "': a sphere part needs radius_m > 0");
        compound->addChildShape(to_bt(part.X_BP),
                                impl_->keep(std::make_unique<btSphereShape>(part.radius_m)));
        break;
    }
    const int offset = static_cast<int>(merged->vertices_m.size());
    merged->vertices_m.insert(merged->vertices_m.end(), part.mesh->vertices_m.begin(),
                              part.mesh->vertices_m.end());
    for (const auto& t : part.mesh->triangles) {
      merged->triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    }
  }
  auto body = std::make_unique<Body>();
  btCollisionShape* shape = impl_->keep(std::move(compound));
  body->rigid = make_rigid(shape, mass_kg);
  body->geometry.type = BodyGeometry::Type::kMesh;
  body->geometry.mesh = merged;
  body->mesh = std::move(merged);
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
  body->geometry.type = BodyGeometry::Type::kGround;
  body->geometry.ground_height_m = height_m;
  std::string name = "ground";
  while (find_body(name).index >= 0) name += "_";
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  X_WG.translation().z() = height_m - 0.5;
  return add_body(name, std::move(body), 0.0, X_WG, material);
}

const BodyGeometry& World::body_geometry(BodyHandle body) const {
  return bodies_.at(static_cast<std::size_t>(body.index))->geometry;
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

void World::apply_body_force(BodyHandle body, const Eigen::Vector3d& F_W,
                             const Eigen::Vector3d& p_W) {
  btRigidBody& rb = *bodies_.at(static_cast<std::size_t>(body.index))->rigid;
  assert(rb.getInvMass() > 0.0);
  rb.applyForce(to_bt(F_W), to_bt(p_W) - rb.getCenterOfMassPosition());
}

void World::weld_bodies(BodyHandle a, BodyHandle b) {
  btRigidBody& ra = *bodies_.at(static_cast<std::size_t>(a.index))->rigid;
  btRigidBody& rb = *bodies_.at(static_cast<std::size_t>(b.index))->rigid;
  require(ra.getInvMass() > 0.0 && rb.getInvMass() > 0.0 && &ra != &rb,
          "weld: '" + body_name(a) + "' and '" + body_name(b) + "' must be two dynamic bodies");
  // B's frame seen from A: the weld keeps it.
  const btTransform X_AB = ra.getWorldTransform().inverse() * rb.getWorldTransform();
  auto weld = std::make_unique<btFixedConstraint>(ra, rb, X_AB, btTransform::getIdentity());
  impl_->world->addConstraint(weld.get(), true);
  impl_->welds.push_back(std::move(weld));
}

void World::set_body_material(BodyHandle body, const ContactMaterial& material) {
  material.validate();
  apply_material(*bodies_.at(static_cast<std::size_t>(body.index))->rigid, material);
}

GraspHandle World::make_grasp(MultiBodyHandle robot, int link, BodyHandle body) {
  const GraspHandle grasp = prepare_grasp(robot, link, body);
  engage(grasp);
  return grasp;
}

namespace {

// From now on `rigid` and `other` do not collide: the rigid body's ignore list filters the pair
// (Bullet's link colliders do not consult their own list), and the points their manifold holds
// now are dropped.
void stop_colliding(btDispatcher& dispatcher, btRigidBody& rigid, btCollisionObject& other) {
  rigid.setIgnoreCollisionCheck(&other, true);
  for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
    btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
    if ((manifold->getBody0() == &other && manifold->getBody1() == &rigid) ||
        (manifold->getBody1() == &other && manifold->getBody0() == &rigid)) {
      dispatcher.clearManifold(manifold);
    }
  }
}

}  // namespace

GraspHandle World::prepare_grasp(MultiBodyHandle robot, int link, BodyHandle body) {
  MultiBody& mb = multibody(robot);
  require(link >= 0 && link < mb.num_links(),
          "grasp: link " + format_double(link) + " out of range for '" + mb.name() + "'");
  Body& target = *bodies_.at(static_cast<std::size_t>(body.index));
  require(target.rigid->getInvMass() > 0.0,
          "grasp: body '" + target.name + "' is static; only dynamic bodies can be grasped");
  auto grasp = std::make_unique<Grasp>();
  grasp->robot = robot;
  grasp->link = link;
  grasp->body = body;
  grasp->constraint = std::make_unique<LinkWeldConstraint>(
      &mb.bullet(), MultiBody::bullet_link(link), target.rigid.get(), btVector3(0, 0, 0),
      btVector3(0, 0, 0), btMatrix3x3::getIdentity(), btMatrix3x3::getIdentity());
  grasp->constraint->setMaxAppliedImpulse(1e6);
  const std::string what =
      mb.name() + "." + mb.model().links[static_cast<std::size_t>(link)].name + " " + target.name;
  grasp->grasp_text = "grasp " + what;
  grasp->release_text = "release " + what;
  // Adding and removing once leaves the world's constraint array with room for it; the events
  // get room for many engagements.
  impl_->world->addMultiBodyConstraint(grasp->constraint.get());
  impl_->world->removeMultiBodyConstraint(grasp->constraint.get());
  // The same for the body's list of objects it does not collide with.
  if (btCollisionObject* collider = mb.bullet().getLink(MultiBody::bullet_link(link)).m_collider) {
    target.rigid->setIgnoreCollisionCheck(collider, true);
    target.rigid->setIgnoreCollisionCheck(collider, false);
  }
  events_.reserve(events_.size() + 64);
  grasps_.push_back(std::move(grasp));
  return GraspHandle{static_cast<int>(grasps_.size()) - 1};
}

void World::engage(GraspHandle handle) {
  Grasp& grasp = *grasps_.at(static_cast<std::size_t>(handle.index));
  if (grasp.active) return;
  const Body& target = *bodies_[static_cast<std::size_t>(grasp.body.index)];
  const int b = MultiBody::bullet_link(grasp.link);
  const btMultiBody& bt = multibody(grasp.robot).bullet();
  // Link centre-of-mass frame C and body frame B in W.
  const Eigen::Matrix3d R_WC = to_eigen(bt.localFrameToWorld(b, btMatrix3x3::getIdentity()));
  const Eigen::Vector3d p_WC = to_eigen(bt.localPosToWorld(b, btVector3(0, 0, 0)));
  const Eigen::Isometry3d X_WB = to_eigen(target.rigid->getCenterOfMassTransform());
  // Pivot at the body's origin; constraint frame = the body's axes (frame in B is identity, so
  // Bullet's error term is R_frameA^T R_WC^T R_WB, zero while welded).
  grasp.p_CPivot = R_WC.transpose() * (X_WB.translation() - p_WC);
  grasp.R_CFrame = R_WC.transpose() * X_WB.linear();
  grasp.constraint->setPivotInA(to_bt(grasp.p_CPivot));
  grasp.constraint->setFrameInA(to_bt(grasp.R_CFrame));
  impl_->world->addMultiBodyConstraint(grasp.constraint.get());
  if (btCollisionObject* collider = bt.getLink(b).m_collider) {
    // Welded, they do not collide.
    stop_colliding(*impl_->dispatcher, *target.rigid, *collider);
  }
  grasp.active = true;
  events_.push_back({time_s(), grasp.grasp_text});
}

void World::release(GraspHandle grasp) {
  Grasp& g = *grasps_.at(static_cast<std::size_t>(grasp.index));
  if (!g.active) return;
  impl_->world->removeMultiBodyConstraint(g.constraint.get());
  const btMultiBody& bt = multibody(g.robot).bullet();
  if (btCollisionObject* collider = bt.getLink(MultiBody::bullet_link(g.link)).m_collider) {
    bodies_[static_cast<std::size_t>(g.body.index)]->rigid->setIgnoreCollisionCheck(collider,
                                                                                    false);
  }
  g.active = false;
  events_.push_back({time_s(), g.release_text});
}

bool World::is_held(GraspHandle grasp) const {
  return grasps_.at(static_cast<std::size_t>(grasp.index))->active;
}

void World::add_link_force(MultiBodyHandle robot, int link, const Eigen::Vector3d& F_W,
                           const Eigen::Vector3d& p_W) {
  // The messages are made only on failure: a valid call allocates nothing.
  if (robot.index < 0 || robot.index >= num_multibodies()) {
    throw InputError("add_link_force: no multibody " + format_double(robot.index));
  }
  MultiBody& mb = multibody(robot);
  if (link < 0 || link >= mb.num_links()) {
    throw InputError("add_link_force: link " + format_double(link) + " out of range for '" +
                     mb.name() + "'");
  }
  if (!F_W.allFinite() || !p_W.allFinite()) {
    throw InputError("add_link_force: force and point on '" + mb.name() + "' must be finite");
  }
  const Eigen::Vector3d p_WC = mb.com_pose(link).translation();
  mb.link_force_W_.col(link) += F_W;
  mb.link_torque_W_.col(link) += (p_W - p_WC).cross(F_W);
  mb.has_link_forces_ = true;
}

bool World::step() {
  if (diverged()) return false;
  for (auto& mb : multibodies_) {
    mb->apply_joint_torques();
    mb->apply_link_forces();
  }
  impl_->world->stepSimulation(params_.step_s, 0, params_.step_s);
  for (auto& mb : multibodies_) mb->body_->clearForcesAndTorques();
  ++steps_;
  update_sensors();
  for (auto& mb : multibodies_) mb->clear_link_forces();
  check_divergence();
  return !diverged();
}

}  // namespace tandem
