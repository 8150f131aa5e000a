#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tandem/core/spatial.hpp"
#include "tandem/core/status.hpp"
#include "tandem/engine/multibody.hpp"
#include "tandem/engine/urdf_model.hpp"

class btMultiBodyDynamicsWorld;
class btRigidBody;
class btSoftBody;

namespace tandem {

struct TriangleMesh;

/// Settings of a World. All defaults give a 1 kHz deterministic single-threaded world.
struct WorldParams {
  double step_s = 1e-3;                                          ///< fixed physics step [s]
  Eigen::Vector3d gravity_W = Eigen::Vector3d(0.0, 0.0, -9.81);  ///< [m/s^2] in W
  int solver_iterations = 10;
  /// Runaway limits of the divergence check, applied to every body and joint each step.
  double max_position_m = 1e3;                 ///< distance of a body from the origin of W
  double max_speed_m_per_s = 100.0;            ///< linear speed of a body or prismatic joint
  double max_angular_speed_rad_per_s = 500.0;  ///< angular speed of a body or revolute joint
  /// Throws InputError naming the field when a value is out of range.
  void validate() const;
};

/// Surface properties of a collider. Bullet multiplies the friction of two touching colliders;
/// contact stiffness acts per contact point and combines in series (see REFERENCE.md).
struct ContactMaterial {
  double friction = 0.5;
  double rolling_friction = 0.0;
  double restitution = 0.0;
  /// Per contact point [N/m]; 0 keeps Bullet's rigid contact (error reduction only).
  double contact_stiffness_n_per_m = 0.0;
  /// Per contact point [N s/m]; used only when the stiffness is > 0.
  double contact_damping_n_s_per_m = 0.0;
  void validate() const;
};

/// Handles are indices into one World; they are only meaningful for the World that made them.
struct BodyHandle {
  int index = -1;
};
struct GraspHandle {
  int index = -1;
};
struct SensorHandle {
  int index = -1;
};
struct SoftBodyHandle {
  int index = -1;
};

/// A wrench [F; tau]: force [N] then torque [N m] (the same type as Vector6d).
using Wrench = Vector6d;

/// The static reading of a wrist F/T sensor (World::sensor_wrench) that carries only a tool of
/// `mass_kg` with its centre of mass at p_SCom_S [m] (from S's origin, in S), with S oriented as
/// R_WS in W and gravity g_W [m/s^2]: force R_WS^T m g_W, torque p_SCom_S x force, both in S.
/// Subtract it from a reading to remove the tool's own weight.
Vector6d gravity_wrench_S(double mass_kg, const Eigen::Vector3d& p_SCom_S,
                          const Eigen::Matrix3d& R_WS, const Eigen::Vector3d& g_W);

/// A body of a World in a contact query: a rigid body, one link of a multibody (a model link
/// index, 0 the root), or a whole multibody (all its links).
struct BodyRef {
  enum class Kind { kRigid, kLink, kMultiBody };
  Kind kind = Kind::kRigid;
  int index = -1;  ///< BodyHandle::index (kRigid) or MultiBodyHandle::index
  int link = -1;   ///< model link index (kLink only)

  BodyRef(BodyHandle body) : kind(Kind::kRigid), index(body.index) {}  // NOLINT: implicit
  BodyRef(MultiBodyHandle robot) : kind(Kind::kMultiBody), index(robot.index) {}  // NOLINT
  BodyRef(MultiBodyHandle robot, int link_index)
      : kind(Kind::kLink), index(robot.index), link(link_index) {}
};

/// The contacts between two bodies a and b in the last step, from Bullet's contact manifolds:
/// forces are the solver's impulses / dt, as the F/T sensor reads them. Fixed size: filling
/// one allocates nothing.
struct ContactSummary {
  static constexpr int kMaxPoints = 32;
  double normal_force_n = 0.0;  ///< sum of the normal forces [N] (>= 0: contacts only push)
  Eigen::Vector3d friction_force_W = Eigen::Vector3d::Zero();  ///< friction on a [N], in W
  Eigen::Vector3d force_on_a_W = Eigen::Vector3d::Zero();      ///< normal + friction on a [N], in W
  /// Contact points that penetrate or carried an impulse (speculative points within Bullet's
  /// contact margin that did neither are left out).
  int num_points = 0;
  /// The first min(num_points, kMaxPoints) of them, on a's surface [m], in W.
  std::array<Eigen::Vector3d, kMaxPoints> points_W;
};

/// The shape of a rigid body of a World, as it was added (for recordings and viewers).
struct BodyGeometry {
  enum class Type { kBox, kSphere, kMesh, kGround };
  Type type = Type::kBox;
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  ///< box edge lengths
  double radius_m = 0.0;                             ///< sphere
  std::shared_ptr<const TriangleMesh> mesh;          ///< mesh, in the body frame
  double ground_height_m = 0.0;                      ///< ground: z of its top face in W
};

/// One part of a compound body (World::add_compound_body), in the body frame B.
struct CompoundPart {
  enum class Shape { kHull, kBox, kSphere };
  Shape shape = Shape::kHull;
  /// What the part looks like in B (for recordings); kHull: also what it collides as (its
  /// convex hull).
  std::shared_ptr<const TriangleMesh> mesh;
  /// kBox and kSphere: the primitive's frame in B (a box's centre and axes, a sphere's centre).
  Eigen::Isometry3d X_BP = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  ///< kBox edge lengths
  double radius_m = 0.0;                             ///< kSphere
};

/// One contact point of the last step: where, and the force on body 0 of its pair.
struct ContactPoint {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();      ///< on body 1's surface [m]
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();  ///< normal + friction on body 0 [N]
};

/// Something that happened in a World, for recordings: a grasp made or released.
struct WorldEvent {
  double time_s = 0.0;
  std::string_view text;  ///< owned by the World
};

/// Parameters of a rectangular cloth patch (a carpet runner) in the plane of its corners.
struct SoftPatchParams {
  Eigen::Vector3d corner00_W = Eigen::Vector3d(0.0, 0.0, 0.0);  ///< [m]
  Eigen::Vector3d corner10_W = Eigen::Vector3d(1.0, 0.0, 0.0);  ///< along the first axis
  Eigen::Vector3d corner01_W = Eigen::Vector3d(0.0, 0.5, 0.0);  ///< along the second axis
  int nodes_x = 11;                ///< nodes along corner00 -> corner10, >= 2
  int nodes_y = 6;                 ///< nodes along corner00 -> corner01, >= 2
  double mass_kg = 1.0;            ///< total mass, spread evenly over the nodes
  double linear_stiffness = 0.9;   ///< Bullet's material kLST in (0, 1]
  double bending_stiffness = 0.5;  ///< kLST of the bending links in (0, 1]
  double friction = 0.5;
  double damping = 0.0;  ///< Bullet's kDP velocity damping per step in [0, 1)
  int position_iterations = 4;
  void validate() const;
};

/// A Bullet multibody world stepped at a fixed rate (`stepSimulation(dt, 0, dt)`), single
/// threaded, with no randomized solver order and deterministic overlapping pairs: building the
/// same scene twice and stepping it gives bit-identical states.
///
/// Frames: W is the world frame, z up. Each step applies the joint torques accumulated since the
/// last step, URDF joint damping, gravity, contacts, joint limits and grasps, then checks every
/// body and joint for NaN or runaway state; the first offender stops the world with
/// status() == Status::diverged("<name>") (a body name, or `<multibody>.<joint>`), and later
/// step() calls do nothing.
class World {
 public:
  explicit World(const WorldParams& params = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const WorldParams& params() const { return params_; }

  /// Adds a robot built from `model` with its root link at X_WBase. With `fixed_base` false the
  /// root link must have mass (InputError otherwise). Links of one multibody do not collide
  /// with each other. `name` prefixes joint names in divergence reports (default: model name).
  MultiBodyHandle add_multibody(const UrdfModel& model, const Eigen::Isometry3d& X_WBase,
                                bool fixed_base, std::string name = {},
                                const ContactMaterial& material = {});
  MultiBody& multibody(MultiBodyHandle handle);
  const MultiBody& multibody(MultiBodyHandle handle) const;
  int num_multibodies() const { return static_cast<int>(multibodies_.size()); }

  /// A box with edge lengths `size_m`, body frame B at its centre. `mass_kg` 0 makes it static.
  BodyHandle add_box(std::string name, const Eigen::Vector3d& size_m, double mass_kg,
                     const Eigen::Isometry3d& X_WB, const ContactMaterial& material = {});
  /// A sphere, body frame at its centre. `mass_kg` 0 makes it static.
  BodyHandle add_sphere(std::string name, double radius_m, double mass_kg,
                        const Eigen::Isometry3d& X_WB, const ContactMaterial& material = {});
  /// A mesh body in the mesh's own frame: a convex hull when `mass_kg` > 0 (inertia of its
  /// bounding box), a BVH triangle mesh when static (`mass_kg` 0). The mesh is kept alive by
  /// the world.
  BodyHandle add_mesh_body(std::string name, std::shared_ptr<const TriangleMesh> mesh,
                           double mass_kg, const Eigen::Isometry3d& X_WB,
                           const ContactMaterial& material = {});
  /// A dynamic body made of convex parts (a chair: its star, column, seat, back and casters), all
  /// in the body frame B, which Bullet takes as the body's centre of mass: place the parts
  /// around it. Each part collides as its primitive (CompoundPart) or as its mesh's convex hull;
  /// its mesh is what recordings show. Inertia of the parts' bounding box; `mass_kg` > 0.
  BodyHandle add_compound_body(std::string name, const std::vector<CompoundPart>& parts,
                               double mass_kg, const Eigen::Isometry3d& X_WB,
                               const ContactMaterial& material = {});
  /// The static floor: a 100 m x 100 m slab with its top face at z = height_m.
  BodyHandle add_ground(double height_m = 0.0, const ContactMaterial& material = {});

  int num_bodies() const { return static_cast<int>(bodies_.size()); }
  const std::string& body_name(BodyHandle body) const;
  /// Handle of the body called `name`, or index -1.
  BodyHandle find_body(std::string_view name) const;
  Eigen::Isometry3d body_pose(BodyHandle body) const;            ///< X_WB
  Eigen::Vector3d body_linear_velocity(BodyHandle body) const;   ///< of B's origin, in W [m/s]
  Eigen::Vector3d body_angular_velocity(BodyHandle body) const;  ///< in W [rad/s]
  void set_body_pose(BodyHandle body, const Eigen::Isometry3d& X_WB);
  void set_body_velocity(BodyHandle body, const Eigen::Vector3d& v_W, const Eigen::Vector3d& w_W);
  void set_body_material(BodyHandle body, const ContactMaterial& material);
  /// Adds `F_W` [N] at the point p_W [m] of `body` (dynamic) for the next step only: step()
  /// clears what was applied.
  void apply_body_force(BodyHandle body, const Eigen::Vector3d& F_W, const Eigen::Vector3d& p_W);
  /// Welds two dynamic bodies together at their current relative pose for good (a fixed
  /// constraint; they no longer collide with each other).
  void weld_bodies(BodyHandle a, BodyHandle b);

  /// Welds `body` to `link` of `robot` at their current relative pose (a fixed constraint):
  /// prepare_grasp() then engage().
  GraspHandle make_grasp(MultiBodyHandle robot, int link, BodyHandle body);
  /// A grasp of `body` by `link` of `robot`, made ready but not holding: everything it needs is
  /// allocated now, so that engage() and release() during a run allocate nothing.
  GraspHandle prepare_grasp(MultiBodyHandle robot, int link, BodyHandle body);
  /// Welds the grasp's body to its link at their current relative pose. Engaging a held grasp is
  /// harmless; a released grasp may be engaged again. While welded the link and the body do not
  /// collide: the weld fixes their relative pose, and their contact rows would only cost (each
  /// row of a humanoid costs O(dofs) to set up); release() restores their contacts.
  void engage(GraspHandle grasp);
  /// Removes the weld; the body falls free from the next step on. Releasing twice is harmless.
  void release(GraspHandle grasp);
  bool is_held(GraspHandle grasp) const;

  /// An external force F_W [N] in W on `link` (a model link index) of `robot`, acting at the
  /// point p_W [m] in W (its moment about the link's centre of mass is added as a torque), for the
  /// next step only: forces added between two steps sum, and step() clears them. A push by a
  /// person or a scripted disturbance; an F/T sensor reads it when `link` is on its tool (the
  /// sensor's link or distal to it), and only through the arm's motion otherwise. Allocates
  /// nothing. Throws InputError for a link out of range or a non-finite force or point.
  void add_link_force(MultiBodyHandle robot, int link, const Eigen::Vector3d& F_W,
                      const Eigen::Vector3d& p_W);

  /// A force/torque sensor on `link` of `robot` with frame S at X_LS in the link frame. The
  /// tool is `link` with every link distal to it and the bodies welded to those by grasps; the
  /// sensor reads what a real one between the tool and the rest of the arm reads: the wrench
  /// the tool exerts on the sensor. Reading: sensor_wrench().
  SensorHandle add_ft_sensor(MultiBodyHandle robot, int link, const Eigen::Isometry3d& X_LS);
  /// The noiseless reading of the last step, force [N] and torque about S's origin [N m], both
  /// in S, signed as the wrench applied to the tool (a tool hanging at rest reads its weight,
  /// m g, pointing down; a table pushing the tool up reads an upward force):
  ///
  ///   F = sum of contact forces on tool links (impulse / dt)
  ///     + sum of the external forces on tool links of the step (add_link_force)
  ///     + sum of grasp weld forces on tool links (constraint impulse / dt; they carry the
  ///       grasped bodies' weight, contacts and inertia)
  ///     + sum over tool links of m_i (g - a_i)
  ///   tau = the moments of those forces about S's origin (an external force's about the link's
  ///     centre of mass at the step's end, plus its torque about it)
  ///     - sum of (I_i w_i' + w_i x I_i w_i)
  ///
  /// with a_i the acceleration of link i's centre of mass and w_i its angular velocity, the
  /// rates taken between the velocities of this step and the last (Bullet's semi-implicit Euler
  /// updates velocities by one acceleration per step), I_i its inertia about its centre of mass
  /// in W. So a tool at rest reads its weight (gravity_wrench_S), an accelerated free tool
  /// reads -m a, and a tool pressed on a table reads the contact force plus its weight. A
  /// set_joint_velocities() call between steps shows up as a one-step acceleration.
  const Wrench& sensor_wrench(SensorHandle sensor) const;

  /// The contacts of the last step between `a` and `b` (see ContactSummary); zero when they do
  /// not touch. Contacts inside one multibody never exist (no self-collision).
  ContactSummary contact_between(BodyRef a, BodyRef b) const;
  /// Every contact point of the last step that penetrates or carried an impulse, appended to
  /// `out` (cleared first; it allocates only to grow).
  void contact_points(std::vector<ContactPoint>& out) const;

  /// The shape `body` was added with.
  const BodyGeometry& body_geometry(BodyHandle body) const;
  /// Grasps made and released so far, in order.
  const std::vector<WorldEvent>& events() const { return events_; }

  /// A cloth patch; its nodes stay free unless anchored.
  SoftBodyHandle add_soft_patch(std::string name, const SoftPatchParams& params);
  /// Pins the patch node nearest to p_W to `body` (which must be dynamic), two-way coupled.
  void anchor_soft_node(SoftBodyHandle patch, const Eigen::Vector3d& p_W, BodyHandle body);
  /// Builds now the cells of Bullet's sparse signed-distance field that the soft-rigid contacts
  /// of `patch` read, so that the patch moving over and around colliders during a run allocates
  /// nothing. Bullet makes that field lazily, one cell (0.75 m, sampled every 0.25 m in the
  /// collider's frame) at a time, the first time a node comes within a collider's bounding box;
  /// this covers the bounding box of every collider the patch may touch, widened by `margin_m`:
  /// a static collider as it stands, a moving one (a dynamic body, a robot link) at any
  /// orientation about its own frame. Colliders the patch is anchored to (they do not collide with
  /// it) and colliders needing more than 4096 cells (the 100 m ground) are left out. Call it after
  /// the scene and the anchors are complete; it takes about 64 distance queries per cell.
  void prepare_soft_contacts(SoftBodyHandle patch, double margin_m = 0.05);
  int soft_node_count(SoftBodyHandle patch) const;
  int num_soft_bodies() const { return static_cast<int>(softs_.size()); }
  const std::string& soft_body_name(SoftBodyHandle patch) const;
  /// The patch's triangles as node indices.
  std::vector<std::array<int, 3>> soft_faces(SoftBodyHandle patch) const;
  Eigen::Vector3d soft_node_position(SoftBodyHandle patch, int node) const;  ///< in W [m]

  /// Advances one fixed step. Returns false (and does nothing) once the world diverged.
  bool step();
  /// Status::ok(), or Status::diverged("<name>") from the step that diverged on.
  const Status& status() const { return status_; }
  bool diverged() const { return status_.is_diverged(); }
  double time_s() const { return static_cast<double>(steps_) * params_.step_s; }
  long steps() const { return steps_; }

  /// Escape hatch for benchmarks and diagnostics.
  btMultiBodyDynamicsWorld& bullet();

 private:
  struct Impl;
  struct Body;
  struct Grasp;
  struct Sensor;
  struct Soft;

  BodyHandle add_body(std::string name, std::unique_ptr<Body> body, double mass_kg,
                      const Eigen::Isometry3d& X_WB, const ContactMaterial& material);
  void update_sensors();
  void check_divergence();

  WorldParams params_;
  std::unique_ptr<Impl> impl_;
  std::vector<std::unique_ptr<MultiBody>> multibodies_;
  std::vector<std::unique_ptr<Body>> bodies_;
  std::vector<std::unique_ptr<Grasp>> grasps_;
  std::vector<std::unique_ptr<Sensor>> sensors_;
  std::vector<std::unique_ptr<Soft>> softs_;
  Status status_;
  long steps_ = 0;
  std::vector<WorldEvent> events_;
};

}  // namespace tandem
