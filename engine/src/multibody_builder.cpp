// World::add_multibody: a btMultiBody from a UrdfModel, with colliders, joint limits and joint
// friction.
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <Eigen/Eigenvalues>
#include <cassert>
#include <utility>
#include <vector>

#include "joint_velocity_limit.hpp"
#include "multibody_detail.hpp"
#include "world_impl.hpp"

namespace tandem {

using detail::apply_material;
using detail::require;
using detail::to_bt;
using detail::to_eigen;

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
  mb->body_ = std::make_unique<btMultiBody>(num_links, model.links[0].mass_kg,
                                            to_bt(inertia_diag[0]), fixed_base, false);
  btMultiBody* body = mb->body_.get();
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

  // Colliders: one compound per link. A link without geometry gets a tiny sphere that collides
  // with nothing, so that every link has a collider (Bullet skips some logic otherwise).
  // Everything that can throw (mesh loading) happens before the Bullet world sees the body.
  std::vector<std::pair<int, int>> collider_filters;  // group, mask per collider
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
    collider_filters.emplace_back(group, mask);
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
      mb->limits_.push_back(std::move(limit));
    }
    // Coulomb friction <dynamics friction="F">: a velocity constraint towards 0 whose impulse per
    // step is bounded by F dt, so the joint sticks while the other torques stay below F and
    // slides against exactly F otherwise (implicit: no chatter at zero velocity).
    if (joint.type != JointType::kFixed && joint.friction > 0.0) {
      auto friction =
          std::make_unique<btMultiBodyJointMotor>(body, b, 0.0, joint.friction * params_.step_s);
      mb->limits_.push_back(std::move(friction));
    }
    // URDF <limit velocity="V">: |qdot| <= V, a hard unilateral velocity constraint (0: none).
    if (joint.type != JointType::kFixed && joint.velocity > 0.0) {
      mb->limits_.push_back(std::make_unique<detail::JointVelocityLimit>(body, b, joint.velocity));
    }
  }
  btSoftMultiBodyDynamicsWorld& w = *impl_->world;
  w.addMultiBody(body);
  for (std::size_t i = 0; i < n; ++i) {
    w.addCollisionObject(mb->colliders_[i].get(), collider_filters[i].first,
                         collider_filters[i].second);
  }
  for (const auto& constraint : mb->limits_) w.addMultiBodyConstraint(constraint.get());
  mb->tau_commanded_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mb->dof_links_.size()));
  mb->tau_applied_ = mb->tau_commanded_;
  mb->link_force_W_ = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(n));
  mb->link_torque_W_ = mb->link_force_W_;
  mb->scratch_ = std::make_unique<detail::KinematicsScratch>(num_links);
  mb->refresh_kinematics();
  multibodies_.push_back(std::move(mb));
  return MultiBodyHandle{static_cast<int>(multibodies_.size()) - 1};
}

}  // namespace tandem
