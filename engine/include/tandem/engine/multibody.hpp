#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tandem/engine/urdf_model.hpp"

class btMultiBody;
class btMultiBodyLinkCollider;
class btMultiBodyConstraint;

namespace tandem {

namespace detail {
struct KinematicsScratch;
}  // namespace detail

/// Index of a multibody in its World.
struct MultiBodyHandle {
  int index = -1;
};

/// A robot in a World: a btMultiBody built from a UrdfModel. Link indices are the model's
/// (0 is the root link); dof indices follow UrdfModel (k-th movable joint). Joint positions are
/// in rad (revolute) or m (prismatic), measured from the URDF zero configuration, positive along
/// the joint axis. Link poses are of the URDF link frames, not of the centres of mass.
///
/// Made by World::add_multibody; owned by the World.
class MultiBody {
 public:
  ~MultiBody();
  MultiBody(const MultiBody&) = delete;
  MultiBody& operator=(const MultiBody&) = delete;

  const std::string& name() const { return name_; }
  const UrdfModel& model() const { return model_; }
  int num_links() const { return static_cast<int>(model_.links.size()); }
  int num_dofs() const { return static_cast<int>(dof_links_.size()); }
  /// Link index by URDF name, or -1.
  int link_index(std::string_view link_name) const { return model_.link_index(link_name); }
  /// Dof index of a movable joint by URDF name, or -1.
  int dof_index(std::string_view joint_name) const;
  /// Name of the joint of dof `dof`.
  const std::string& dof_name(int dof) const;

  /// Joint positions q [rad | m], size num_dofs().
  Eigen::VectorXd joint_positions() const;
  void joint_positions(Eigen::Ref<Eigen::VectorXd> q) const;
  /// Joint velocities [rad/s | m/s], size num_dofs().
  Eigen::VectorXd joint_velocities() const;
  void joint_velocities(Eigen::Ref<Eigen::VectorXd> qd) const;
  /// Sets q (and refreshes link poses); throws InputError on a size mismatch.
  void set_joint_positions(const Eigen::Ref<const Eigen::VectorXd>& q);
  void set_joint_velocities(const Eigen::Ref<const Eigen::VectorXd>& qd);
  /// Adds generalized forces [N m | N] for the next step only (they are cleared after it). The
  /// sum commanded for a step is saturated at the joint's URDF effort limit (where one is given)
  /// when the step runs; joint damping and friction act in addition to it.
  void add_joint_torques(const Eigen::Ref<const Eigen::VectorXd>& tau);
  /// The commanded torques of the last step after saturation, size num_dofs().
  const Eigen::VectorXd& applied_joint_torques() const { return tau_applied_; }

  /// X_WL: pose of link `link`'s URDF frame in W.
  Eigen::Isometry3d link_pose(int link) const;
  /// X_WC: pose of link `link`'s Bullet centre-of-mass frame (principal axes) in W.
  Eigen::Isometry3d com_pose(int link) const;
  /// Velocity of link `link`'s frame origin [m/s] and its angular velocity [rad/s], both in W.
  /// Walks the chain from the base on the stack: allocates nothing.
  void link_velocity(int link, Eigen::Vector3d& v_W, Eigen::Vector3d& w_W) const;
  /// X_WBase of the root link frame.
  Eigen::Isometry3d base_pose() const { return link_pose(0); }
  /// Moves the root link to X_WBase and refreshes link poses.
  void set_base_pose(const Eigen::Isometry3d& X_WBase);

  /// The Bullet object, for benchmarks and diagnostics.
  btMultiBody& bullet() { return *body_; }
  const btMultiBody& bullet() const { return *body_; }
  /// Bullet link index (-1 for the base) of a model link.
  static int bullet_link(int link) { return link - 1; }
  /// X_CL: the URDF frame of `link` in its Bullet centre-of-mass frame.
  const Eigen::Isometry3d& com_to_link(int link) const {
    return X_CL_[static_cast<std::size_t>(link)];
  }
  /// Whether `link` (a model link index) is `ancestor` or lies distal to it.
  bool is_in_subtree(int link, int ancestor) const;

 private:
  friend class World;
  MultiBody() = default;
  void refresh_kinematics();   // link frames and collider transforms from q; allocates nothing
  void apply_joint_torques();  // saturated commands and damping, before each step
  void apply_link_forces();    // World::add_link_force() of the coming step, before each step
  void clear_link_forces();    // after the step and its sensor readings

  std::string name_;
  UrdfModel model_;
  // Destroyed in reverse order: constraints and colliders (which refer to the body) before it.
  // The World removes all three from the Bullet world before any of them is destroyed.
  std::unique_ptr<btMultiBody> body_;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders_;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> limits_;  // joint limits and friction
  std::vector<Eigen::Isometry3d> X_CL_;
  std::vector<int> dof_links_;  // Bullet link index of each dof
  std::vector<double> dof_damping_;
  std::vector<double> dof_effort_;  // 0: no limit
  Eigen::VectorXd tau_commanded_;   // summed add_joint_torques() of the coming step
  Eigen::VectorXd tau_applied_;
  // External forces of the coming step per model link (World::add_link_force): the force at the
  // link's centre of mass and the torque about it, both in W.
  Eigen::Matrix3Xd link_force_W_;
  Eigen::Matrix3Xd link_torque_W_;
  bool has_link_forces_ = false;
  std::unique_ptr<detail::KinematicsScratch> scratch_;  // refresh_kinematics() arrays
};

}  // namespace tandem
