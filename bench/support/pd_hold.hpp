#pragma once
// A joint-space PD hold with preallocated vectors, shared by the world benchmarks and the
// fixed-work world driver.

#include <Eigen/Core>

#include "tandem/engine/world.hpp"

namespace tandem::bench {

// A robot held at q0 by tau_k = I_k (w^2 (q0_k - q_k) - 2 w qd_k): a critically damped joint
// at w = 60 rad/s, with I_k the inertia of everything distal to joint k about its axis at q0
// (the mass matrix diagonal with the other joints locked). Scaling by I_k keeps the explicit
// damping term I_k 2 w dt / I_k = 0.12 stable on light wrist joints.
struct PdHold {
  MultiBody* robot = nullptr;
  Eigen::VectorXd q0, q, qd, tau, kp, kd;

  PdHold(MultiBody& mb, const Eigen::VectorXd& target) : robot(&mb), q0(target) {
    const Eigen::Index n = target.size();
    q.resize(n);
    qd.resize(n);
    tau.resize(n);
    kp.resize(n);
    kd.resize(n);
    const UrdfModel& model = mb.model();
    constexpr double kOmega = 60.0;
    for (int k = 0; k < mb.num_dofs(); ++k) {
      const int joint = model.joint_index(mb.dof_name(k));
      const UrdfJoint& j = model.joints[static_cast<std::size_t>(joint)];
      const Eigen::Isometry3d X_WJ = mb.link_pose(j.child_link);
      const Eigen::Vector3d axis_W = X_WJ.linear() * j.axis_J;
      double inertia = 0.0;
      for (int link = 0; link < mb.num_links(); ++link) {
        if (!mb.is_in_subtree(link, j.child_link)) continue;
        const UrdfLink& l = model.links[static_cast<std::size_t>(link)];
        const Eigen::Isometry3d X_WI = mb.link_pose(link) * l.X_LI;
        if (j.type == JointType::kPrismatic) {
          inertia += l.mass_kg;
        } else {
          const Eigen::Vector3d r = X_WI.translation() - X_WJ.translation();
          const Eigen::Vector3d axis_I = X_WI.linear().transpose() * axis_W;
          inertia +=
              l.mass_kg * axis_W.cross(r).squaredNorm() + axis_I.dot(l.inertia_I_kg_m2 * axis_I);
        }
      }
      kp[k] = inertia * kOmega * kOmega;
      kd[k] = inertia * 2.0 * kOmega;
    }
  }
  void apply() {
    robot->joint_positions(q);
    robot->joint_velocities(qd);
    tau = kp.cwiseProduct(q0 - q) - kd.cwiseProduct(qd);
    robot->add_joint_torques(tau);
  }
};

}  // namespace tandem::bench
