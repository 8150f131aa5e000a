#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "tandem/core/typed_index.hpp"
#include "tandem/engine/urdf_model.hpp"

namespace tandem {

/// One link of a RobotModel with the joint that connects it to its parent link P.
///
/// The link frame L is X_PL(q) = X_PJ * motion(axis_L, q) (URDF convention: the joint frame and
/// the child link frame coincide). Fixed joints have no dof.
struct RobotLink {
  std::string name;
  LinkIndex parent;                                    ///< parent link, invalid for the root
  std::string joint_name;                              ///< URDF joint to the parent ("" for root)
  JointType joint_type = JointType::kFixed;            ///< type of that joint
  Eigen::Matrix3d R_PJ = Eigen::Matrix3d::Identity();  ///< joint placement in P: rotation
  Eigen::Vector3d p_PJ = Eigen::Vector3d::Zero();      ///< joint placement in P: origin [m]
  bool R_PJ_is_identity = true;                        ///< R_PJ is exactly I (FK skips the product)
  Eigen::Vector3d axis_L = Eigen::Vector3d::UnitZ();   ///< unit joint axis in L
  int axis_index = -1;     ///< 0, 1, 2 if axis_L is +-x, +-y, +-z exactly, else -1
  double axis_sign = 1.0;  ///< +1 or -1: the sign of that axis
  DofIndex dof;            ///< index into q, invalid if fixed or root
  double mass_kg = 0.0;    ///< mass of this link alone
  Eigen::Vector3d p_LCom_L = Eigen::Vector3d::Zero();       ///< centre of mass in L [m]
  Eigen::Matrix3d inertia_Com_L = Eigen::Matrix3d::Zero();  ///< about the CoM, in L [kg m^2]
};

/// One degree of freedom: a revolute joint [rad] or a prismatic joint [m].
struct RobotDof {
  std::string joint_name;
  JointType type = JointType::kRevolute;
  LinkIndex link;               ///< the link this joint moves
  double lower = 0.0;           ///< lower position limit [rad] or [m] (-inf if none)
  double upper = 0.0;           ///< upper position limit [rad] or [m] (+inf if none)
  double velocity_limit = 0.0;  ///< [rad/s] or [m/s], 0 if not given
  double effort_limit = 0.0;    ///< [N m] or [N], 0 if not given
};

/// A named chain as written in a chains file, before it is resolved against a model.
struct ChainSpec {
  std::string name;
  std::string root;                 ///< link name where the chain starts
  std::string tip;                  ///< link name of the end effector (TCP) frame
  std::vector<std::string> locked;  ///< joints on the path that are not chain dofs
  std::string where;                ///< `file:line:col` of the declaration, for messages
};

/// A named kinematic chain resolved against a RobotModel.
///
/// Its dofs are the movable joints on the path from `root_link` to `tip_link`, minus the locked
/// ones, ordered from root to tip. Locked joints and joints off the chain keep the values they
/// have in the full configuration vector q. Chain Jacobians are taken in the model's root frame B
/// (the robot base: the URDF's root link; see kinematics.hpp for the world-frame versions), so a
/// chain whose root is not the model root still sees the motion of the joints above it only
/// through q.
struct KinematicChain {
  std::string name;
  LinkIndex root_link{0};
  LinkIndex tip_link{0};
  std::vector<DofIndex> dofs;         ///< chain dof k is model dof dofs[k]
  std::vector<DofIndex> locked_dofs;  ///< model dofs on the path that are locked
  /// Links whose pose determines the tip pose: every ancestor of the tip (model root excluded)
  /// and the tip itself, parents first. forward_kinematics over a chain updates only these.
  std::vector<LinkIndex> path_links;
  /// For each chain dof, the link it moves (the joint's child link), in the same order as dofs.
  std::vector<LinkIndex> dof_links;

  int num_dofs() const { return static_cast<int>(dofs.size()); }
};

/// Immutable kinematic and inertial description of a robot, built once from a URDF (Pinocchio's
/// Model). Scratch values live in RobotData; algorithms are free functions over both.
///
/// Links are ordered parents first (link 0 is the root, frame B: the robot base, which a scene
/// places in the world W at X_WB); dof k is the k-th movable joint in that order. Positions are in
/// m, angles in rad, masses in kg.
class RobotModel {
 public:
  /// Builds the model from a validated URDF description and resolves the chain specs. Throws
  /// InputError naming the spec's place for an unknown link or joint, a root that is not an
  /// ancestor of the tip, a locked joint that is not a movable joint on the path, or a name used
  /// twice.
  explicit RobotModel(const UrdfModel& urdf, const std::vector<ChainSpec>& chains = {});

  const std::string& name() const { return name_; }
  const std::filesystem::path& source() const { return source_; }
  int num_links() const { return static_cast<int>(links_.size()); }
  int num_dofs() const { return static_cast<int>(dofs_.size()); }
  const std::vector<RobotLink>& links() const { return links_; }
  const std::vector<RobotDof>& dofs() const { return dofs_; }
  const std::vector<KinematicChain>& chains() const { return chains_; }
  /// The link `index`; TANDEM_CHECK-ed to be a link of this model.
  const RobotLink& link(LinkIndex index) const;
  /// The dof `index`; TANDEM_CHECK-ed to be a dof of this model.
  const RobotDof& dof(DofIndex index) const;

  /// Index of the link called `link_name`, invalid (-1) if there is none.
  LinkIndex link_index(std::string_view link_name) const;
  /// Dof index of the movable joint called `joint_name`, invalid (-1) if there is none.
  DofIndex dof_index(std::string_view joint_name) const;
  /// The chain called `chain_name`, or nullptr.
  const KinematicChain* find_chain(std::string_view chain_name) const;
  /// The chain called `chain_name`; throws InputError listing the known chains if there is none.
  const KinematicChain& chain(std::string_view chain_name) const;
  /// Resolves a chain that is not declared in the chains file (same rules and errors).
  KinematicChain make_chain(const ChainSpec& spec) const;

  /// Lower and upper position limits of all dofs (+-inf where the URDF gives none).
  const Eigen::VectorXd& lower_limits() const { return lower_; }
  const Eigen::VectorXd& upper_limits() const { return upper_; }
  /// Sum of all link masses [kg].
  double total_mass_kg() const { return total_mass_kg_; }
  /// q = 0 moved into the limits: the configuration the URDF draws.
  Eigen::VectorXd neutral_configuration() const;
  /// Hash of the kinematic and inertial numbers (FNV-1a over names and values): two models with
  /// the same fingerprint compute the same kinematics. Reachability maps store it.
  std::uint64_t fingerprint() const { return fingerprint_; }

 private:
  std::string name_;
  std::filesystem::path source_;
  std::vector<RobotLink> links_;
  std::vector<RobotDof> dofs_;
  std::vector<KinematicChain> chains_;
  Eigen::VectorXd lower_;
  Eigen::VectorXd upper_;
  double total_mass_kg_ = 0.0;
  std::uint64_t fingerprint_ = 0;
};

/// The chains file that belongs to a URDF: `<name>.chains.toml` beside `<name>.urdf`.
std::filesystem::path chains_path_for(const std::filesystem::path& urdf_path);

/// Reads a chains file (TOML, an array of tables `[[chain]]` with `name`, `root`, `tip` and an
/// optional string array `locked`). Throws InputError `file:line:col: ...` for a TOML syntax
/// error, a missing or mistyped key, or an unknown key.
std::vector<ChainSpec> load_chain_specs(const std::filesystem::path& toml_path);

/// Loads a URDF with load_urdf() and the chains file beside it if there is one.
RobotModel load_robot_model(const std::filesystem::path& urdf_path);

}  // namespace tandem
