#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace tandem {

/// Joint kinds that tandem turns into btMultiBody links. Anything else in a URDF is an error.
enum class JointType { kRevolute, kPrismatic, kFixed };

/// Collision geometry kinds of a URDF `<collision>` element.
enum class GeometryType { kBox, kSphere, kCylinder, kMesh };

/// One collision geometry, in the frame of its `<collision><origin>`.
struct UrdfGeometry {
  GeometryType type = GeometryType::kBox;
  Eigen::Vector3d box_size_m = Eigen::Vector3d::Zero();  ///< full edge lengths (box)
  double radius_m = 0.0;                                 ///< sphere, cylinder
  double length_m = 0.0;                                 ///< cylinder, along its z axis
  std::filesystem::path mesh_path;                       ///< absolute path (mesh)
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();  ///< per-axis scale (mesh)
};

/// A collider of a link: geometry G placed at X_LG in the link frame L.
struct UrdfCollider {
  Eigen::Isometry3d X_LG = Eigen::Isometry3d::Identity();
  UrdfGeometry geometry;
};

/// A link: mass properties in the link frame L and its colliders.
struct UrdfLink {
  std::string name;
  double mass_kg = 0.0;
  /// Pose of the inertial frame I (origin at the centre of mass) in L.
  Eigen::Isometry3d X_LI = Eigen::Isometry3d::Identity();
  /// Rotational inertia about the centre of mass, expressed in I [kg m^2].
  Eigen::Matrix3d inertia_I_kg_m2 = Eigen::Matrix3d::Zero();
  std::vector<UrdfCollider> colliders;
  int parent_joint = -1;  ///< index into UrdfModel::joints; -1 for the root link
};

/// A joint between a parent link P and a child link C. The child frame is
/// X_PC(q) = X_PJ * motion(axis_J, q): a rotation by q [rad] or a translation by q [m].
struct UrdfJoint {
  std::string name;
  JointType type = JointType::kFixed;
  int parent_link = -1;
  int child_link = -1;
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitX();  ///< unit axis in the joint frame
  bool has_limits = false;                            ///< lower/upper given with lower < upper
  double lower = 0.0;                                 ///< [rad] or [m]
  double upper = 0.0;                                 ///< [rad] or [m]
  double effort = 0.0;                                ///< [N m] or [N], 0 if not given
  double velocity = 0.0;                              ///< [rad/s] or [m/s], 0 if not given
  double damping = 0.0;                               ///< viscous, [N m s/rad] or [N s/m]
  double friction = 0.0;                              ///< Coulomb, [N m] or [N]
};

/// A validated robot description read from a URDF file.
///
/// Links are ordered parents first: links[0] is the root, and every other link's parent joint
/// has a parent link of smaller index. Joints are ordered like their child links, so joints[i]
/// is the parent joint of links[i + 1]. Movable joints (revolute, prismatic) in joint order
/// define the degrees of freedom: dof k belongs to the k-th movable joint.
struct UrdfModel {
  std::string name;
  std::filesystem::path source;  ///< the file it was read from
  std::vector<UrdfLink> links;
  std::vector<UrdfJoint> joints;

  /// Index of the link called `name`, or -1.
  int link_index(std::string_view link_name) const;
  /// Index of the joint called `name`, or -1.
  int joint_index(std::string_view joint_name) const;
  /// Number of movable joints.
  int num_dofs() const;
  /// Dof index of a joint (-1 for a fixed joint or an unknown index).
  int dof_of_joint(int joint) const;
};

/// Reads and validates a URDF file. Mesh file names (`package://` is not supported; relative
/// paths are resolved against the URDF's folder) must exist. Throws InputError whose message
/// starts with `<file>:<line>:<col>:` and names the element for: unreadable or malformed XML, an
/// unknown parent or child link, a link with two parents, a cycle, no root or two roots, zero or
/// negative mass (or inertia that is not positive definite) on a link that is not the fixed root,
/// a missing mesh file, an unsupported joint type, a zero axis, lower > upper.
UrdfModel load_urdf(const std::filesystem::path& path);

/// Same as load_urdf() on XML text; `source` names the file in messages and is the folder base
/// for relative mesh paths.
UrdfModel parse_urdf(std::string_view xml, const std::filesystem::path& source);

}  // namespace tandem
