// `chair-push`: ARMAR-III pushes an office chair under a table (report 2.2, Fig 2.3-2.7).
//
// The scene: a table (top and four legs), optional obstacles (boxes), an office chair of about
// 12 kg (one rigid body of Bullet primitives: star, column, seat and back as boxes, five caster
// spheres whose low friction `chair.caster_friction` lets it slide as casters roll) and
// ARMAR-III on its holonomic platform. The task is the report's statechart, one small class per
// state, each with its entry, its exit and its failure conditions:
//
//   LocalizeChair           chair, table and obstacle poses from the scene with a vision error
//                           (`vision.noise_m`, `vision.noise_deg`, one draw of the kVision stream);
//   ComputeTargetRobotPose  the reachability maps of the arms (right_torso_arm, left_torso_arm)
//                           rank collision-free base poses behind the chair for a left-, right-
//                           or two-hand grasp of the chair's back, each hand on its own side of
//                           the robot; each candidate is checked by IK for the hands' full poses
//                           (position and orientation); two hands win whenever feasible, else the
//                           one-hand grasp of the better manipulability;
//   ApproachChair           the platform follows a discrete DMP of a collision-free route to that
//                           pose, arms held still;
//   GraspChair              the grasping hands move over the back's top and down onto it
//                           (Cartesian impedance) and close (a weld at the contact pose) once
//                           within `grasp.tolerance_m` or on touch;
//   PushChair               the chair's path to its place under the table (a DMP of x, y, yaw);
//                           one hand: the 12-dof chain platform (3) + hip pitch/yaw (2) + arm (7)
//                           by the weighted damped pseudo-inverse W = diag(100 I3, 10 I2, I7),
//                           closed on the hand (gain `chair.k_k`) and, with `chair-control`, on
//                           the chair's measured pose (gains `chair.k_c`, `chair.k_c_yaw`,
//                           report Fig 2.6, null-space velocity 0); two hands: the platform only,
//                           the arms holding their hands still relative to the torso;
//   Release, Done, Failed.
//
// LocalizeChair and ComputeTargetRobotPose run before the loop, at t = 0 (the robot stands still
// while it plans; the loop allocates nothing). Each arm has its own controller; the arm that
// grasps (the right one for two hands) drives the platform and hip through the robot's joint
// servo. The plan the statechart keeps (which state, which hands, where) is what both read. The
// chair's pose as vision measures it during the push (`vision.rate_hz`, white noise of
// `vision.track_noise_m`, `vision.track_noise_deg`) is the one chair sensor; the wrist sensors
// are in the trace.
//
// Metrics: `lateral_rms_m` (chair against the desired path, across it, over the push),
// `final_position_error_m`, `final_yaw_error_deg` (against the true target), `time_<state>_s`,
// `min_obstacle_clearance_m` (FCL distances of the chair's parts and the platform to obstacles,
// table legs and, for the platform, the table top), `platform_motion`, `torso_motion`,
// `arm_motion` (sum of |dq| over the push of the measured joints, in q's units, m and rad as W
// weighs them), `platform_share`, the chosen base pose in the chair's frame; label `grasp`
// (`left`, `right`, `both`, `none`); `states`.
#include <toml++/toml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <queue>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/geometry_scene.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/engine/triangle_mesh.hpp"
#include "tandem/primitives/discrete_dmp.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/robots/ik.hpp"
#include "tandem/robots/kinematics.hpp"
#include "tandem/robots/reachability_map.hpp"
#include "tandem/tasks/armar3_start.hpp"
#include "tandem/tasks/assets.hpp"
#include "tandem/tasks/bullet_arms.hpp"
#include "tandem/tasks/param_binding.hpp"
#include "tandem/tasks/schema_pieces.hpp"
#include "tandem/tasks/task.hpp"

namespace tandem {

namespace {

enum class ChairController { kChairControl, kOpenLoop };
const ChoiceTable<ChairController> kControllers{{"chair-control", ChairController::kChairControl},
                                                {"open-loop", ChairController::kOpenLoop}};

enum class ObstacleLayout { kNone, kLeft, kRight, kFront, kBlocked, kFile };
const ChoiceTable<ObstacleLayout> kLayouts{
    {"none", ObstacleLayout::kNone},       {"left", ObstacleLayout::kLeft},
    {"right", ObstacleLayout::kRight},     {"front", ObstacleLayout::kFront},
    {"blocked", ObstacleLayout::kBlocked}, {"file", ObstacleLayout::kFile}};

enum class HandChoice { kAuto, kLeft, kRight, kBoth };
const ChoiceTable<HandChoice> kHands{{"auto", HandChoice::kAuto},
                                     {"left", HandChoice::kLeft},
                                     {"right", HandChoice::kRight},
                                     {"both", HandChoice::kBoth}};

enum class PathKind { kPlanned, kStraight };
const ChoiceTable<PathKind> kPaths{{"planned", PathKind::kPlanned},
                                   {"straight", PathKind::kStraight}};

constexpr double kDegToRad = std::numbers::pi / 180.0;
// The robot's base floats this far above the floor (the platform's joints carry it).
constexpr double kBaseZM = 0.01;
constexpr double kPlatformRadiusM = 0.35;  // robots/armar3/armar3.urdf
// The robot with its arms held in front and its elbows out, seen from above: what must clear
// the obstacles (1 m tall, as high as the arms) [m].
constexpr double kRobotEnvelopeM = 0.6;
// The chair's footprint: its casters on a circle of this radius [m] (a disc of it plus the
// caster radius is what the planner keeps clear).
constexpr double kCasterCircleM = 0.30;
constexpr double kCasterRadiusM = 0.03;
constexpr double kChairFootprintM = kCasterCircleM + kCasterRadiusM;
// Every part of the chair lies within this horizontal distance of its centre of mass [m] (the
// back's and the seat's corners; the centre of mass is 2 cm behind the column).
constexpr double kChairReachM = 0.40;
// The chair's back: its rear face is this far behind the column, its top this high [m].
constexpr double kBackRearM = 0.27;
constexpr double kBackTopM = 0.95;
constexpr double kBackHalfWidthM = 0.22;
// The seat's front edge, ahead of the column [m].
constexpr double kSeatFrontM = 0.23;
// The table: depth along its x, width along y, top height and thickness [m].
constexpr double kTableDepthM = 0.8;
constexpr double kTableWidthM = 1.4;
constexpr double kTableTopM = 0.74;
constexpr double kTableThicknessM = 0.04;
constexpr double kLegSizeM = 0.05;
constexpr double kObstacleSizeM = 0.5;
constexpr double kObstacleHeightM = 1.0;

struct ChairPushConfig {
  WorldConfig world;
  double chair_mass_kg = 0.0;
  double caster_friction = 0.0;
  double chair_x_m = 0.0;
  double chair_y_m = 0.0;
  double chair_yaw_deg = 0.0;
  double robot_x_m = 0.0;
  double robot_y_m = 0.0;
  double robot_yaw_deg = 0.0;
  double table_x_m = 0.0;
  double table_y_m = 0.0;
  double table_yaw_deg = 0.0;
  double target_depth_m = 0.0;
  PathKind path = PathKind::kPlanned;
  double straight_length_m = 0.0;
  double pre_target_m = 0.0;
  ObstacleLayout layout = ObstacleLayout::kNone;
  std::filesystem::path obstacle_file;
  HandChoice hands = HandChoice::kAuto;
  double vision_noise_m = 0.0;
  double vision_noise_deg = 0.0;
  double vision_rate_hz = 0.0;
  double track_noise_m = 0.0;
  double track_noise_deg = 0.0;
  double k_c = 0.0;
  double k_c_yaw = 0.0;
  double k_k = 0.0;
  double ik_damping = 0.0;
  double chair_speed_m_s = 0.0;
  double base_speed_m_s = 0.0;
  double reach_s = 0.0;
  double settle_s = 0.0;
  double release_s = 0.0;
  double grasp_tolerance_m = 0.0;
  double grasp_above_m = 0.0;
  double grasp_slip_m = 0.0;
  double grasp_side_share = 0.0;
  double grasp_turn_deg = 0.0;
  double clearance_margin_m = 0.0;
  double max_turn_deg = 0.0;
  int kernels = 0;
  int reach_samples = 0;
  double reach_orientation_deg = 0.0;
  ImpedanceConfig impedance;
  double platform_stiffness = 0.0;
  double platform_damping = 0.0;
  double yaw_stiffness = 0.0;
  double yaw_damping = 0.0;
  double hip_stiffness = 0.0;
  double hip_damping = 0.0;
  double empty_hand_damping = 0.0;
  double hold_stiffness = 0.0;
  double hold_damping = 0.0;
  double goal_position_m = 0.0;
  double goal_yaw_deg = 0.0;
};

ParamBinding<ChairPushConfig> make_binding() {
  using C = ChairPushConfig;
  const auto positive = ParamRange::positive();
  const ParamRange room{-4.0, 4.0, false, false};
  const ParamRange angle{-180.0, 180.0, false, false};
  ParamBinding<C> b;
  b.include(&C::world, world_binding(WorldConfig{1e-3, 10, 500.0}, true));
  b.real("chair.mass_kg", &C::chair_mass_kg, 12.0, ParamRange::closed(2.0, 40.0), "kg",
         "office chair mass");
  b.real("chair.caster_friction", &C::caster_friction, 0.08, ParamRange::closed(0.0, 1.0), "",
         "friction coefficient of the casters on the floor (sliding spheres stand for rolling "
         "casters)");
  b.real("chair.x_m", &C::chair_x_m, 0.3, room, "m", "chair start: column axis x in W");
  b.real("chair.y_m", &C::chair_y_m, 0.4, room, "m", "chair start: column axis y in W");
  b.real("chair.yaw_deg", &C::chair_yaw_deg, 20.0, angle, "deg",
         "chair start heading (seat front along x of the chair)");
  b.real("robot.x_m", &C::robot_x_m, -1.4, room, "m", "robot platform start x in W");
  b.real("robot.y_m", &C::robot_y_m, -1.2, room, "m", "robot platform start y in W");
  b.real("robot.yaw_deg", &C::robot_yaw_deg, 0.0, angle, "deg", "robot platform start heading");
  b.real("table.x_m", &C::table_x_m, 1.9, room, "m", "table centre x in W");
  b.real("table.y_m", &C::table_y_m, 0.0, room, "m", "table centre y in W");
  b.real("table.yaw_deg", &C::table_yaw_deg, 0.0, angle, "deg",
         "table heading: the chair goes in along the table's x, through its -x edge");
  b.real("target.depth_m", &C::target_depth_m, 0.12, ParamRange::closed(0.0, 0.18), "m",
         "the chair's column ends this far inside the table's edge (the seat's front 0.23 m "
         "further; the back stays out up to 0.18 m)");
  b.choice("path.kind", &C::path, kPaths, PathKind::kPlanned,
           "planned: from where the chair is to a pre-target before the table, then straight in; "
           "straight: the chair starts in line with its target (chair.x_m, y_m, yaw_deg are then "
           "ignored) and goes straight in (report Fig 2.7)");
  b.real("path.straight_length_m", &C::straight_length_m, 1.2, ParamRange::closed(0.4, 3.0), "m",
         "straight path: distance from the chair's start to its target");
  b.real("path.pre_target_m", &C::pre_target_m, 0.6, ParamRange::closed(0.3, 2.0), "m",
         "planned path: the chair lines up this far before the table's edge");
  b.choice("obstacle.layout", &C::layout, kLayouts, ObstacleLayout::kNone,
           "obstacles around the chair's start: none; left or right (a box behind the chair's "
           "left or right side); front (a box beside the push path); blocked (left, right and "
           "behind: no grasp); file (the boxes of obstacle.file)");
  b.optional_file("obstacle.file", &C::obstacle_file,
                  "obstacle.layout=file: a TOML file of [[obstacle]] tables, each with x_m and "
                  "y_m, the centre in W of an axis-aligned box, and optionally size_x_m and "
                  "size_y_m, its footprint (0.5 m unless given)");
  b.choice("grasp.hands", &C::hands, kHands, HandChoice::kAuto,
           "auto: both hands when feasible, else the one-hand grasp with the better "
           "manipulability; left, right, both: only that grasp is considered");
  b.real("vision.noise_m", &C::vision_noise_m, 0.02, ParamRange::closed(0.0, 0.2), "m",
         "vision error (standard deviation per axis) of chair, table and obstacle positions");
  b.real("vision.noise_deg", &C::vision_noise_deg, 2.0, ParamRange::closed(0.0, 20.0), "deg",
         "vision error (standard deviation) of their headings");
  b.real("vision.rate_hz", &C::vision_rate_hz, 30.0, ParamRange::closed(1.0, 1000.0), "Hz",
         "rate of the chair's measured pose during the push");
  b.real("vision.track_noise_m", &C::track_noise_m, 0.005, ParamRange::closed(0.0, 0.2), "m",
         "error (standard deviation per axis, white) of each measurement of the chair's position "
         "while it is pushed (close-up tracking of its markers)");
  b.real("vision.track_noise_deg", &C::track_noise_deg, 1.0, ParamRange::closed(0.0, 20.0), "deg",
         "and of its heading");
  b.real("chair.k_c", &C::k_c, 3.0, ParamRange::closed(0.0, 50.0), "1/s",
         "chair position controller gain K_c (report Fig 2.6): chair-control only");
  b.real("chair.k_c_yaw", &C::k_c_yaw, 1.0, ParamRange::closed(0.0, 50.0), "1/s",
         "the same gain on the chair's heading");
  b.real("chair.k_k", &C::k_k, 20.0, ParamRange::closed(0.0, 500.0), "1/s",
         "kinematic controller gain K_k (report Fig 2.6)");
  b.real("ik.damping", &C::ik_damping, 0.02, ParamRange::closed(0.0, 1.0), "",
         "lambda of the weighted damped pseudo-inverse");
  b.real("chair.speed_m_s", &C::chair_speed_m_s, 0.2, ParamRange::closed(0.02, 0.6), "m/s",
         "mean speed of the chair along its path");
  b.real("robot.speed_m_s", &C::base_speed_m_s, 0.3, ParamRange::closed(0.05, 0.8), "m/s",
         "mean platform speed of the approach");
  b.real("phase.reach_s", &C::reach_s, 2.0, ParamRange::closed(0.5, 10.0), "s",
         "the hands move from where they are to the chair's back");
  b.real("phase.settle_s", &C::settle_s, 1.0, ParamRange::closed(0.0, 10.0), "s",
         "after the path's time the push goes on this long (the chair comes to rest)");
  b.real("phase.release_s", &C::release_s, 0.5, ParamRange::closed(0.0, 10.0), "s",
         "the hands open and the robot stands still");
  b.real("grasp.tolerance_m", &C::grasp_tolerance_m, 0.01, positive, "m",
         "a hand closes once its TCP is this close to its grasp point");
  b.real("grasp.above_m", &C::grasp_above_m, 0.04, ParamRange::closed(0.0, 0.2), "m",
         "the TCP grasps this far above the back's top (the palm on its edge)");
  b.real("grasp.slip_m", &C::grasp_slip_m, 0.03, positive, "m",
         "the grasp is lost (failed:lost-grasp) once the chair moved this far in a closed hand");
  b.real("grasp.side_share", &C::grasp_side_share, 0.7, ParamRange::closed(0.0, 1.0), "",
         "each hand grasps the back's top this far out from its middle, as a share of its half "
         "width (the right hand on the right, the left on the left)");
  b.real("grasp.turn_deg", &C::grasp_turn_deg, 0.0, ParamRange::closed(0.0, 60.0), "deg",
         "each hand's heading at the grasp turned this much inwards from the chair's (its "
         "fingers over the corner from outside)");
  b.real("plan.clearance_m", &C::clearance_margin_m, 0.05, ParamRange::closed(0.0, 0.5), "m",
         "the planner keeps the platform and the chair this far from obstacles and the table");
  b.real("plan.max_turn_deg", &C::max_turn_deg, 20.0, ParamRange::closed(0.0, 90.0), "deg",
         "the pushing robot faces within this of the chair's heading");
  b.integer("dmp.kernels", &C::kernels, 60, ParamRange::closed(2, 600),
            "Gaussian kernels per DMP DOF (base approach, chair path)");
  b.integer("reach.samples", &C::reach_samples, 200000, ParamRange::closed(1000, 10000000),
            "configurations sampled for each arm's reachability map (an asset, seed fixed)");
  b.real("reach.orientation_deg", &C::reach_orientation_deg, 30.0, ParamRange::closed(0.0, 180.0),
         "deg",
         "a base pose counts only if each hand's reachability map reached its grasp orientation "
         "within this angle (the 6D map's orientation bins); 0: position only");
  b.include(&C::impedance, impedance_binding("impedance", {1000.0, 1000.0, 40.0, 80.0, 12.0}));
  b.real("impedance.empty_hand_damping_nms_per_rad", &C::empty_hand_damping, 2.0, positive,
         "N m s/rad",
         "the TCP rotational damping while the hand holds nothing (reaching, after the release): "
         "the damping is explicit at the 1 ms step, and ARMAR's light wrist chatters above about "
         "2 (its wrist then reads 20 to 50 N in free air); welded to the 12 kg chair it takes "
         "impedance.damping_nms_per_rad");
  b.real("platform.stiffness_n_per_m", &C::platform_stiffness, 40000.0, positive, "N/m",
         "platform x and y servo stiffness");
  b.real("platform.damping_ns_per_m", &C::platform_damping, 4000.0, positive, "N s/m",
         "platform x and y servo damping");
  b.real("platform.yaw_stiffness_nm_per_rad", &C::yaw_stiffness, 8000.0, positive, "N m/rad",
         "platform yaw servo stiffness");
  b.real("platform.yaw_damping_nms_per_rad", &C::yaw_damping, 800.0, positive, "N m s/rad",
         "platform yaw servo damping");
  b.real("hip.stiffness_nm_per_rad", &C::hip_stiffness, 3000.0, positive, "N m/rad",
         "hip pitch and yaw servo stiffness");
  b.real("hip.damping_nms_per_rad", &C::hip_damping, 150.0, positive, "N m s/rad",
         "hip pitch and yaw servo damping");
  b.real("hold.stiffness_nm_per_rad", &C::hold_stiffness, 60.0, positive, "N m/rad",
         "joint stiffness of an arm held still (gravity compensated)");
  b.real("hold.damping_nms_per_rad", &C::hold_damping, 1.0, positive, "N m s/rad",
         "joint damping of an arm held still (low: ARMAR-III's light wrist)");
  b.real("goal.position_m", &C::goal_position_m, 0.05, positive, "m",
         "goal: the chair's column ends at most this far from its target");
  b.real("goal.yaw_deg", &C::goal_yaw_deg, 5.0, positive, "deg",
         "goal: the chair's heading ends at most this far from the target's");
  return b;
}

double minimum_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

// A pose in the horizontal plane.
struct Planar {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
  Eigen::Vector2d p() const { return {x, y}; }
  Eigen::Vector2d apply(const Eigen::Vector2d& v) const {
    const double c = std::cos(yaw);
    const double s = std::sin(yaw);
    return {x + c * v.x() - s * v.y(), y + s * v.x() + c * v.y()};
  }
  Eigen::Vector2d inverse_apply(const Eigen::Vector2d& v) const {
    const double c = std::cos(yaw);
    const double s = std::sin(yaw);
    const Eigen::Vector2d d = v - p();
    return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
  }
  Planar compose(const Planar& b) const {
    const Eigen::Vector2d q = apply(b.p());
    return {q.x(), q.y(), yaw + b.yaw};
  }
  Planar inverse() const {
    const Eigen::Vector2d q = Planar{0.0, 0.0, -yaw}.apply(-p());
    return {q.x(), q.y(), -yaw};
  }
  Eigen::Isometry3d iso(double z = 0.0) const {
    return Eigen::Translation3d(x, y, z) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  }
  static Planar of(const Eigen::Isometry3d& X) {
    const Eigen::Vector3d ax = X.linear().col(0);
    return {X.translation().x(), X.translation().y(), std::atan2(ax.y(), ax.x())};
  }
};

double wrap(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

// The chair as convex parts in its frame C (origin on the floor under the column, x towards the
// seat's front), with their masses [kg] for the centre of mass.
struct ChairPart {
  Eigen::Vector3d centre_C;
  Eigen::Vector3d size_m;  // box edges; a caster when size_m.x() is 0 (a sphere of kCasterRadiusM)
  double mass_kg;
};

std::vector<ChairPart> chair_parts(double mass_kg) {
  // Shares of the mass: casters 1/12, star 3/12, column 2/12, seat 3.5/12, back 2.5/12.
  const double m = mass_kg / 12.0;
  std::vector<ChairPart> parts;
  for (int k = 0; k < 5; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 5.0 + std::numbers::pi / 5.0;
    parts.push_back({Eigen::Vector3d(kCasterCircleM * std::cos(a), kCasterCircleM * std::sin(a),
                                     kCasterRadiusM),
                     Eigen::Vector3d::Zero(), 0.2 * m});
  }
  // The star's five arms as one flat box each, from the column out to the casters.
  for (int k = 0; k < 5; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 5.0 + std::numbers::pi / 5.0;
    parts.push_back({Eigen::Vector3d(0.5 * kCasterCircleM * std::cos(a),
                                     0.5 * kCasterCircleM * std::sin(a), 0.085),
                     Eigen::Vector3d(kCasterCircleM, 0.05, 0.03), 0.6 * m});
  }
  parts.push_back({Eigen::Vector3d(0.0, 0.0, 0.25), Eigen::Vector3d(0.06, 0.06, 0.3), 2.0 * m});
  parts.push_back({Eigen::Vector3d(0.0, 0.0, 0.44), Eigen::Vector3d(0.46, 0.46, 0.07), 3.5 * m});
  parts.push_back({Eigen::Vector3d(-kBackRearM + 0.03, 0.0, 0.5 * (0.48 + kBackTopM)),
                   Eigen::Vector3d(0.06, 2.0 * kBackHalfWidthM, kBackTopM - 0.48), 2.5 * m});
  return parts;
}

// Rotation of a star arm's box about z (the arms point outwards).
double part_yaw(const ChairPart& part) {
  return part.size_m.x() == kCasterCircleM ? std::atan2(part.centre_C.y(), part.centre_C.x()) : 0.0;
}

std::shared_ptr<TriangleMesh> box_mesh(const Eigen::Isometry3d& X, const Eigen::Vector3d& size) {
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->source = "chair part";
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner(i & 1 ? 0.5 : -0.5, i & 2 ? 0.5 : -0.5, i & 4 ? 0.5 : -0.5);
    mesh->vertices_m.push_back(X * corner.cwiseProduct(size));
  }
  mesh->triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                     {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return mesh;
}

// An octahedron refined once and pushed onto the sphere (32 triangles).
std::shared_ptr<TriangleMesh> sphere_mesh(const Eigen::Vector3d& centre, double radius) {
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->source = "chair caster";
  const Eigen::Vector3d axes[6] = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                   Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
  const int faces[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                           {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  auto vertex = [&](const Eigen::Vector3d& d) {
    mesh->vertices_m.push_back(centre + radius * d.normalized());
    return static_cast<int>(mesh->vertices_m.size()) - 1;
  };
  for (const auto& f : faces) {
    const Eigen::Vector3d a = axes[f[0]], b = axes[f[1]], c = axes[f[2]];
    const int ia = vertex(a), ib = vertex(b), ic = vertex(c);
    const int ab = vertex(a + b), bc = vertex(b + c), ca = vertex(c + a);
    mesh->triangles.push_back({ia, ab, ca});
    mesh->triangles.push_back({ab, ib, bc});
    mesh->triangles.push_back({ca, bc, ic});
    mesh->triangles.push_back({ab, bc, ca});
  }
  return mesh;
}

// The chair's parts in its body frame B (its centre of mass): boxes and caster spheres, each
// with its mesh for recordings and FCL; and where B sits in C.
struct ChairGeometry {
  std::vector<CompoundPart> parts_B;
  Eigen::Vector3d com_C = Eigen::Vector3d::Zero();
};

ChairGeometry chair_geometry(double mass_kg) {
  const std::vector<ChairPart> parts = chair_parts(mass_kg);
  ChairGeometry g;
  double total = 0.0;
  for (const ChairPart& p : parts) {
    g.com_C += p.mass_kg * p.centre_C;
    total += p.mass_kg;
  }
  g.com_C /= total;
  for (const ChairPart& p : parts) {
    CompoundPart part;
    part.X_BP = Eigen::Translation3d(p.centre_C - g.com_C) *
                Eigen::AngleAxisd(part_yaw(p), Eigen::Vector3d::UnitZ());
    if (p.size_m.x() == 0.0) {
      part.shape = CompoundPart::Shape::kSphere;
      part.radius_m = kCasterRadiusM;
      part.mesh = sphere_mesh(p.centre_C - g.com_C, kCasterRadiusM);
    } else {
      part.shape = CompoundPart::Shape::kBox;
      part.size_m = p.size_m;
      part.mesh = box_mesh(part.X_BP, p.size_m);
    }
    g.parts_B.push_back(std::move(part));
  }
  return g;
}

// An axis-aligned obstacle box on the floor [m, in W]: its centre and its footprint's size
// along x and y (the layouts' boxes are 0.5 m squares).
struct Obstacle {
  Eigen::Vector2d centre;
  Eigen::Vector2d size = Eigen::Vector2d::Constant(kObstacleSizeM);
  Eigen::Vector2d half() const { return 0.5 * size; }
};

// The obstacles of a TOML file: [[obstacle]] tables with x_m and y_m [m, in W], and optionally
// size_x_m and size_y_m (the footprint, 0.5 m unless given). InputError naming the file, the
// place and what was expected.
std::vector<Obstacle> read_obstacle_file(const std::filesystem::path& path) {
  if (path.empty()) {
    throw InputError("obstacle.layout file needs obstacle.file (a TOML file of [[obstacle]])");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("obstacle.file: " + path.string() + ": cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  toml::table table;
  try {
    table = toml::parse(text.str(), path.string());
  } catch (const toml::parse_error& error) {
    throw InputError(path.string() + ":" + std::to_string(error.source().begin.line) + ":" +
                     std::to_string(error.source().begin.column) +
                     ": TOML syntax error: " + std::string(error.description()));
  }
  const toml::array* list = table["obstacle"].as_array();
  if (list == nullptr || list->empty()) {
    throw InputError(path.string() +
                     ": expected [[obstacle]] tables, each with x_m and y_m (numbers, m)");
  }
  std::vector<Obstacle> out;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const toml::table* entry = (*list)[i].as_table();
    const auto line = entry != nullptr ? entry->source().begin.line : 0;
    const auto where = [&] {
      return path.string() + ":" + std::to_string(line) + ": obstacle " + std::to_string(i + 1) +
             ": ";
    };
    if (entry != nullptr) {
      for (const auto& [key, value] : *entry) {
        const std::string_view k = key.str();
        if (k != "x_m" && k != "y_m" && k != "size_x_m" && k != "size_y_m") {
          throw InputError(where() + "unknown key '" + std::string(k) +
                           "' (expected x_m, y_m, size_x_m, size_y_m)");
        }
      }
    }
    const auto coordinate = [&](const char* key) {
      const std::optional<double> v =
          entry != nullptr ? (*entry)[key].value<double>() : std::nullopt;
      if (!v || !std::isfinite(*v) || std::abs(*v) > 4.0) {
        throw InputError(where() + key + " must be a number in [-4, 4] m (the room)");
      }
      return *v;
    };
    const auto size = [&](const char* key) {
      if (entry == nullptr || !entry->contains(key)) return kObstacleSizeM;
      const std::optional<double> v = (*entry)[key].value<double>();
      if (!v || !std::isfinite(*v) || *v < 0.05 || *v > 4.0) {
        throw InputError(where() + key + " must be a number in [0.05, 4] m");
      }
      return *v;
    };
    const double x_m = coordinate("x_m");
    const double y_m = coordinate("y_m");
    out.push_back({Eigen::Vector2d(x_m, y_m), Eigen::Vector2d(size("size_x_m"), size("size_y_m"))});
  }
  return out;
}

std::vector<Obstacle> obstacles_for(const ChairPushConfig& c, const Planar& chair,
                                    const Planar& target) {
  std::vector<Obstacle> out;
  const auto beside = [&](double back, double side) {
    return Obstacle{chair.apply(Eigen::Vector2d(back, side))};
  };
  switch (c.layout) {
    case ObstacleLayout::kNone:
      break;
    case ObstacleLayout::kLeft:
      // Behind the chair's left half: the robot can stand only behind its right, from where its
      // left hand reaches the left of the back (report Fig 2.4 b: only the left hand).
      out.push_back(beside(-1.0, 0.35));
      break;
    case ObstacleLayout::kRight:
      out.push_back(beside(-1.0, -0.35));
      break;
    case ObstacleLayout::kFront: {
      // Beside the path's middle, off to the chair's left.
      const Eigen::Vector2d mid = 0.5 * (chair.p() + target.p());
      const Eigen::Vector2d along = (target.p() - chair.p()).normalized();
      out.push_back({mid + 0.8 * Eigen::Vector2d(-along.y(), along.x())});
      break;
    }
    case ObstacleLayout::kBlocked:
      for (const double side : {-0.85, -0.35, 0.35, 0.85}) out.push_back(beside(-1.0, side));
      break;
    case ObstacleLayout::kFile:
      out = read_obstacle_file(c.obstacle_file);
      break;
  }
  return out;
}

// What the robot believes of the scene (LocalizeChair's output).
struct SceneEstimate {
  Planar chair;
  Planar table;
  std::vector<Obstacle> obstacles;
};

// The table's pieces in W: the top and four legs, as boxes (centre, size) for Bullet and FCL.
struct BoxPiece {
  Eigen::Isometry3d X_W;
  Eigen::Vector3d size;
  bool is_top = false;
};

std::vector<BoxPiece> table_pieces(const Planar& table) {
  std::vector<BoxPiece> pieces;
  pieces.push_back({table.iso(kTableTopM - 0.5 * kTableThicknessM),
                    Eigen::Vector3d(kTableDepthM, kTableWidthM, kTableThicknessM), true});
  const double leg_h = kTableTopM - kTableThicknessM;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d local((i & 1 ? 0.5 : -0.5) * (kTableDepthM - kLegSizeM - 0.04),
                                (i & 2 ? 0.5 : -0.5) * (kTableWidthM - kLegSizeM - 0.04));
    const Eigen::Vector2d p = table.apply(local);
    pieces.push_back({Planar{p.x(), p.y(), table.yaw}.iso(0.5 * leg_h),
                      Eigen::Vector3d(kLegSizeM, kLegSizeM, leg_h), false});
  }
  return pieces;
}

// The chair's target: in the table's frame, `target.depth_m` inside its -x edge, facing in.
Planar chair_target(const ChairPushConfig& c, const Planar& table) {
  return table.compose({-0.5 * kTableDepthM + c.target_depth_m, 0.0, 0.0});
}

// Distance from p to an axis-aligned obstacle's footprint.
double obstacle_distance(const Eigen::Vector2d& p, const Obstacle& o) {
  return ((p - o.centre).cwiseAbs() - o.half()).cwiseMax(0.0).norm();
}

// Distance from p to the table's footprint (its top seen from above).
double table_distance(const Eigen::Vector2d& p, const Planar& table) {
  const Eigen::Vector2d local = table.inverse_apply(p);
  const Eigen::Vector2d half(0.5 * kTableDepthM, 0.5 * kTableWidthM);
  return (local.cwiseAbs() - half).cwiseMax(0.0).norm();
}

// Whether an obstacle's footprint overlaps the table's top: one holds a corner or an edge's
// middle of the other, or the obstacle's centre lies under the table.
bool overlaps_table(const Obstacle& o, const Planar& table) {
  const Eigen::Vector2d table_half(0.5 * kTableDepthM, 0.5 * kTableWidthM);
  for (const double u : {-1.0, 0.0, 1.0}) {
    for (const double v : {-1.0, 0.0, 1.0}) {
      const Eigen::Vector2d on_obstacle = o.centre + o.half().cwiseProduct(Eigen::Vector2d(u, v));
      if (table_distance(on_obstacle, table) <= 0.0) return true;
      const Eigen::Vector2d on_table = table.apply(table_half.cwiseProduct(Eigen::Vector2d(u, v)));
      if (obstacle_distance(on_table, o) <= 0.0) return true;
    }
  }
  return false;
}

// The grasp points on the chair's back in C: the left (+y) and right top corners, the TCP
// `grasp.above_m` above the back's top and over its middle.
Eigen::Vector3d grasp_point_C(const ChairPushConfig& c, int arm) {
  const double side = arm == 1 ? 1.0 : -1.0;  // arm 0: right hand, arm 1: left
  return {-kBackRearM + 0.03, side * c.grasp_side_share * kBackHalfWidthM,
          kBackTopM + c.grasp_above_m};
}

const char* const kArmNames[2] = {"right", "left"};

// ---------------------------------------------------------------------------------------------
// The statechart's shared plan: what the states decided and what the controllers read.

enum class StateId { kLocalize, kCompute, kApproach, kGrasp, kPush, kRelease, kDone, kFailed };
const char* state_name(StateId s) {
  switch (s) {
    case StateId::kLocalize:
      return "LocalizeChair";
    case StateId::kCompute:
      return "ComputeTargetRobotPose";
    case StateId::kApproach:
      return "ApproachChair";
    case StateId::kGrasp:
      return "GraspChair";
    case StateId::kPush:
      return "PushChair";
    case StateId::kRelease:
      return "Release";
    case StateId::kDone:
      return "Done";
    case StateId::kFailed:
      return "Failed";
  }
  return "?";
}

struct ChairPlan {
  StateId state = StateId::kLocalize;
  double state_enter_s = 0.0;
  std::array<bool, 2> grasping = {false, false};  // which arms grasp (right, left)
  int lead = 0;                                   // the arm that drives platform and hip
  bool two_hands() const { return grasping[0] && grasping[1]; }
  SceneEstimate estimate;
  Planar target;     // the chair's target (from the table estimate)
  Planar base_goal;  // the approach's end: platform pose in W
  double approach_s = 0.0;
  double path_s = 0.0;
  std::array<Eigen::Isometry3d, 2> grasp_W;  // each hand's grasp pose (estimate) in W
  double hip_pitch = 0.0;                    // the hip of the IK solution that reaches the grasp
  double hip_yaw = 0.0;
  // The chair's pose as vision measures it during the push, and the time of that frame.
  Planar chair_seen;
  double seen_s = -1.0;
  std::array<bool, 2> welded = {false, false};
  // The chair's pose in each hand's link frame when that hand closed: a weld that gives way
  // under load lets it drift (PushChair's lost-grasp).
  std::array<Eigen::Isometry3d, 2> X_HandChair = {Eigen::Isometry3d::Identity(),
                                                  Eigen::Isometry3d::Identity()};
  double max_slip_m = 0.0;  // the largest such drift over the push
};

// ---------------------------------------------------------------------------------------------
// One arm's controller.

class ChairArmController final : public ArmController {
 public:
  ChairArmController(const ChairPushConfig& c, const ChairPlan& plan, ChairController kind, int arm,
                     std::shared_ptr<const RobotModel> model, double dt_s)
      : c_(c),
        plan_(plan),
        kind_(kind),
        arm_(arm),
        dt_s_(dt_s),
        model_(std::move(model)),
        data_(*model_),
        chain_(&model_->chain(arm == 0 ? "right_arm_chair" : "left_arm_chair")),
        arm_chain_(&model_->chain(arm == 0 ? "right_arm" : "left_arm")),
        q_scratch_(Eigen::VectorXd::Zero(model_->num_dofs())),
        J_(6, chain_->num_dofs()),
        weights_(report_ik_weights(*model_, *chain_)),
        step_weights_(weights_),
        dq_(chain_->num_dofs()),
        v_(6),
        servo_q_(5),
        servo_qdot_(5) {
    const char* const servo[5] = {"platform_x", "platform_y", "platform_yaw", "hip_pitch",
                                  "hip_yaw"};
    for (int k = 0; k < 5; ++k) servo_dof_[k] = model_->dof_index(servo[k]).value;
    X_WB_ = Eigen::Translation3d(0.0, 0.0, kBaseZM) * Eigen::Isometry3d::Identity();
  }

  // The approach DMP (platform x, y, yaw) and the chair path DMP (x, y, yaw), made before the
  // loop by ComputeTargetRobotPose.
  void set_plans(DiscreteDmp approach, DiscreteDmp path) {
    approach_ = std::move(approach);
    path_ = std::move(path);
    approach_state_ = approach_->initial_state();
    path_state_ = path_->initial_state();
    approach_ws_ = approach_->make_workspace();
    path_ws_ = path_->make_workspace();
    zero3_ = Eigen::VectorXd::Zero(3);
  }
  // The robot's full start configuration (what the servo holds at the start).
  void set_start(const Eigen::VectorXd& q0) { q_d_ = q0; }

  void step(const ArmObservation& o, const PeerMessage* /*peer*/, ArmCommand& command) override {
    if (o.tick == 0) q_arm_hold_ = o.q;
    tcp_W_ = o.X_WTcp;
    F_W_ = o.F_env_W.head<3>();
    const bool lead = plan_.lead == arm_;
    const bool grasps = plan_.grasping[arm_];
    servo_qdot_.setZero();
    const double t = o.time_s - plan_.state_enter_s;
    if (plan_.state != last_state_) enter(plan_.state, o);
    switch (plan_.state) {
      case StateId::kApproach:
        if (lead) {
          approach_->step(*approach_state_, dt_s_, *approach_ws_, zero3_, zero3_);
          for (int k = 0; k < 3; ++k) {
            q_d_[servo_dof_[k]] = approach_state_->y[k];
            servo_qdot_[k] = approach_state_->z[k] / approach_->tau_s();
          }
        }
        hold_joints(o, command);
        break;
      case StateId::kGrasp:
        if (lead) {
          // The hip turns to where the IK put it, with the hand's reach.
          const double s = minimum_jerk(t / (0.7 * c_.reach_s));
          q_d_[servo_dof_[3]] = hip_start_[0] + s * (plan_.hip_pitch - hip_start_[0]);
          q_d_[servo_dof_[4]] = hip_start_[1] + s * (plan_.hip_yaw - hip_start_[1]);
        }
        if (grasps) {
          // Over the back, then down onto its top, minimum jerk (a hand that closed keeps
          // following it to its end while the other closes).
          const Eigen::Isometry3d& goal = plan_.grasp_W[static_cast<std::size_t>(arm_)];
          const double s = std::min(1.0, t / c_.reach_s);
          const Eigen::Vector3d above = goal.translation() + Eigen::Vector3d(0.0, 0.0, 0.06);
          Eigen::Vector3d p;
          if (s < 0.7) {
            p = reach_start_.translation() +
                minimum_jerk(s / 0.7) * (above - reach_start_.translation());
          } else {
            p = above + minimum_jerk((s - 0.7) / 0.3) * (goal.translation() - above);
          }
          command.mode = CommandMode::kImpedance;
          command.X_WT.translation() = p;
          command.X_WT.linear() =
              Eigen::Quaterniond(reach_start_.linear())
                  .slerp(minimum_jerk(s / 0.7), Eigen::Quaterniond(goal.linear()))
                  .toRotationMatrix();
          command.V_WT_W.setZero();
          apply_impedance(command);
        } else {
          hold_joints(o, command);
        }
        break;
      case StateId::kPush:
        push(o, command, lead, grasps);
        break;
      default:
        if (grasps && plan_.state == StateId::kRelease) {
          hold_pose(command);
        } else {
          hold_joints(o, command);
        }
        break;
    }
    last_state_ = plan_.state;
    // The arm that drives the platform and hip sends their servo targets every tick (sized once,
    // so nothing allocates); the other sends none.
    if (lead) {
      for (int k = 0; k < 5; ++k) servo_q_[k] = q_d_[servo_dof_[k]];
      command.servo_q = servo_q_;
      command.servo_qdot = servo_qdot_;
    } else if (command.servo_q.size() != 0) {
      command.servo_q.resize(0);
      command.servo_qdot.resize(0);
    }
  }

  // The commanded chair pose (for the trace) and the desired one.
  const Planar& chair_command() const { return chair_cmd_; }
  Planar chair_desired() const {
    return path_state_ ? Planar{path_state_->y[0], path_state_->y[1], path_state_->y[2]} : Planar{};
  }
  Eigen::Vector2d chair_desired_velocity() const {
    if (!path_state_) return Eigen::Vector2d::Zero();
    return Eigen::Vector2d(path_state_->z[0], path_state_->z[1]) / path_->tau_s();
  }
  const Eigen::Isometry3d& tcp_W() const { return tcp_W_; }
  const Eigen::Vector3d& F_W() const { return F_W_; }
  const Eigen::VectorXd& q_desired() const { return q_d_; }

 private:
  void enter(StateId state, const ArmObservation& o) {
    if (state == StateId::kGrasp) {
      reach_start_ = o.X_WTcp;
      hip_start_ = {q_d_[servo_dof_[3]], q_d_[servo_dof_[4]]};
    }
    if (state == StateId::kApproach) {
      approach_state_->y = approach_->start();
      approach_state_->z.setZero();
      approach_state_->x = 1.0;
    }
    if (state == StateId::kPush) {
      path_state_->y = path_->start();
      path_state_->z.setZero();
      path_state_->x = 1.0;
      chair_cmd_ = {path_->start()[0], path_->start()[1], path_->start()[2]};
      const Eigen::Isometry3d X_WC0 = chair_cmd_.iso();
      // The hand and the platform in the chair's frame as the plan believes it (the estimate).
      X_CH_ = X_WC0.inverse() * o.X_WTcp;
      const Planar platform{q_d_[servo_dof_[0]], q_d_[servo_dof_[1]], q_d_[servo_dof_[2]]};
      X_CP_ = chair_cmd_.inverse().compose(platform);
      // The kinematic controller's configuration: the servo's targets and the arm's sensed joints.
      for (int k = 0; k < chain_->num_dofs(); ++k) {
        const int dof = chain_->dofs[static_cast<std::size_t>(k)].value;
        if (k >= 5) q_d_[dof] = o.q[k - 5];
      }
    }
    if (state == StateId::kRelease || state == StateId::kPush) {
      hold_pose_W_ = o.X_WTcp;
      X_RH_hold_ = arm_relative(o.q);
    }
    q_arm_hold_ = o.q;
  }

  void hold_joints(const ArmObservation& o, ArmCommand& command) const {
    command.mode = CommandMode::kJointTorque;
    command.tau = c_.hold_stiffness * (q_arm_hold_ - o.q) - c_.hold_damping * o.qdot;
  }
  // The arm's TCP pose relative to its chain's root (the torso) for the arm joints q.
  Eigen::Isometry3d arm_relative(const Eigen::VectorXd& q) {
    for (int k = 0; k < arm_chain_->num_dofs(); ++k) {
      q_scratch_[arm_chain_->dofs[static_cast<std::size_t>(k)].value] = q[k];
    }
    forward_kinematics(*model_, data_, q_scratch_, *arm_chain_);
    const Eigen::Isometry3d X_BR = link_pose(data_, arm_chain_->root_link);
    const Eigen::Isometry3d X_BT = link_pose(data_, arm_chain_->tip_link);
    return X_BR.inverse() * X_BT;
  }
  // Holds the hand still relative to the torso, under the arm's Cartesian impedance: the target
  // is where the TCP would be at the held joints with the torso where it is now (from the arm's
  // own joints and TCP pose alone).
  void hold_relative(const ArmObservation& o, ArmCommand& command) {
    command.mode = CommandMode::kImpedance;
    command.X_WT = o.X_WTcp * arm_relative(o.q).inverse() * X_RH_hold_;
    command.V_WT_W.setZero();
    apply_impedance(command);
  }
  // The arm's Cartesian impedance gains, the rotational damping lowered while the hand holds
  // nothing (`impedance.empty_hand_damping_nms_per_rad`).
  void apply_impedance(ArmCommand& command) const {
    c_.impedance.apply(command);
    if (!plan_.welded[static_cast<std::size_t>(arm_)]) {
      command.damping_nms_per_rad.setConstant(
          std::min(c_.impedance.damping_nms_per_rad, c_.empty_hand_damping));
    }
  }
  void hold_pose(ArmCommand& command) const {
    command.mode = CommandMode::kImpedance;
    command.X_WT = hold_pose_W_;
    command.V_WT_W.setZero();
    apply_impedance(command);
  }

  // The chair controller (report Fig 2.6): the commanded chair pose moves with the path's
  // velocity plus K_c times the error to the measured pose (chair-control); open-loop follows
  // the path as planned.
  void update_chair_command() {
    path_->step(*path_state_, dt_s_, *path_ws_, zero3_, zero3_);
    const Eigen::Vector3d d(path_state_->y[0], path_state_->y[1], path_state_->y[2]);
    const Eigen::Vector3d v =
        Eigen::Vector3d(path_state_->z[0], path_state_->z[1], path_state_->z[2]) / path_->tau_s();
    Eigen::Vector3d rate = v;
    if (kind_ == ChairController::kChairControl && plan_.seen_s >= 0.0) {
      const Planar& m = plan_.chair_seen;
      rate += Eigen::Vector3d(c_.k_c * (d.x() - m.x), c_.k_c * (d.y() - m.y),
                              c_.k_c_yaw * wrap(d.z() - m.yaw));
    }
    if (kind_ == ChairController::kOpenLoop) {
      chair_cmd_ = {d.x(), d.y(), d.z()};
      chair_rate_ = v;
    } else {
      chair_cmd_.x += dt_s_ * rate.x();
      chair_cmd_.y += dt_s_ * rate.y();
      chair_cmd_.yaw += dt_s_ * rate.z();
      chair_rate_ = rate;
    }
  }

  void push(const ArmObservation& o, ArmCommand& command, bool lead, bool grasps) {
    if (!lead) {
      // Two hands: the other arm holds its hand still relative to the torso; one hand: the free
      // arm is held at its joints.
      if (grasps) {
        hold_relative(o, command);
      } else {
        hold_joints(o, command);
      }
      return;
    }
    update_chair_command();
    if (plan_.two_hands()) {
      // The platform carries the chair: its pose follows the commanded chair pose, arms still.
      const Planar p = chair_cmd_.compose(X_CP_);
      const Eigen::Vector2d r = p.p() - chair_cmd_.p();
      const Eigen::Vector3d v(chair_rate_.x() - chair_rate_.z() * r.y(),
                              chair_rate_.y() + chair_rate_.z() * r.x(), chair_rate_.z());
      q_d_[servo_dof_[0]] = p.x;
      q_d_[servo_dof_[1]] = p.y;
      q_d_[servo_dof_[2]] = p.yaw;
      servo_qdot_.head<3>() = v;
      hold_relative(o, command);
      return;
    }
    // One hand: the desired hand pose from the commanded chair pose; the 12-dof chain follows it
    // by the weighted damped pseudo-inverse, closed on the hand through K_k.
    const Eigen::Isometry3d X_WHd = chair_cmd_.iso() * X_CH_;
    const Eigen::Vector3d r =
        X_WHd.translation() - Eigen::Vector3d(chair_cmd_.x, chair_cmd_.y, X_WHd.translation().z());
    Vector6d V_d = Vector6d::Zero();
    V_d.head<3>() = Eigen::Vector3d(chair_rate_.x() - chair_rate_.z() * r.y(),
                                    chair_rate_.y() + chair_rate_.z() * r.x(), 0.0);
    V_d[5] = chair_rate_.z();
    forward_kinematics(*model_, data_, q_d_, *chain_);
    const Eigen::Isometry3d X_WH = tip_pose_W(data_, *chain_, X_WB_);
    v_.head<3>() = V_d.head<3>() + c_.k_k * (X_WHd.translation() - X_WH.translation());
    v_.tail<3>() = V_d.tail<3>() + c_.k_k * rotation_error(X_WH.linear(), X_WHd.linear());
    chain_jacobian(*model_, data_, *chain_, J_);  // B and W share their axes
    // A dof at a joint limit whose step points outwards is frozen (an infinite weight) and the
    // step solved again, so that the others make up for it.
    step_weights_ = weights_;
    for (int pass = 0; pass < 3; ++pass) {
      weighted_damped_pseudo_inverse(J_, step_weights_, c_.ik_damping, v_, dq_);
      bool frozen = false;
      for (int k = 0; k < chain_->num_dofs(); ++k) {
        const int dof = chain_->dofs[static_cast<std::size_t>(k)].value;
        const double next = q_d_[dof] + dt_s_ * dq_[k];
        if ((next < model_->lower_limits()[dof] && dq_[k] < 0.0) ||
            (next > model_->upper_limits()[dof] && dq_[k] > 0.0)) {
          if (!std::isinf(step_weights_[k])) {
            step_weights_[k] = std::numeric_limits<double>::infinity();
            frozen = true;
          }
        }
      }
      if (!frozen) break;
    }
    for (int k = 0; k < chain_->num_dofs(); ++k) {
      const int dof = chain_->dofs[static_cast<std::size_t>(k)].value;
      q_d_[dof] = std::clamp(q_d_[dof] + dt_s_ * dq_[k], model_->lower_limits()[dof],
                             model_->upper_limits()[dof]);
    }
    servo_qdot_ = dq_.head(5);
    // The arm's impedance target: the chain tip at q_d; its twist is the arm dofs' own part.
    forward_kinematics(*model_, data_, q_d_, *chain_);
    command.mode = CommandMode::kImpedance;
    command.X_WT = tip_pose_W(data_, *chain_, X_WB_);
    command.V_WT_W.noalias() = J_.rightCols(7) * dq_.tail(7);
    apply_impedance(command);
  }

  const ChairPushConfig& c_;
  const ChairPlan& plan_;
  ChairController kind_;
  int arm_;
  double dt_s_;
  std::shared_ptr<const RobotModel> model_;
  RobotData data_;
  const KinematicChain* chain_;
  const KinematicChain* arm_chain_;
  Eigen::VectorXd q_scratch_;
  Eigen::Isometry3d X_RH_hold_ = Eigen::Isometry3d::Identity();
  Eigen::MatrixXd J_;
  Eigen::VectorXd weights_;
  Eigen::VectorXd step_weights_;
  Eigen::VectorXd dq_;
  Eigen::VectorXd v_;
  Eigen::VectorXd servo_q_;
  Eigen::VectorXd servo_qdot_;
  std::array<int, 5> servo_dof_{};
  Eigen::Isometry3d X_WB_;
  Eigen::VectorXd q_d_;
  Eigen::VectorXd q_arm_hold_;
  std::optional<DiscreteDmp> approach_;
  std::optional<DiscreteDmp> path_;
  std::optional<DiscreteDmpState> approach_state_;
  std::optional<DiscreteDmpState> path_state_;
  std::optional<DiscreteDmpWorkspace> approach_ws_;
  std::optional<DiscreteDmpWorkspace> path_ws_;
  Eigen::VectorXd zero3_;
  StateId last_state_ = StateId::kLocalize;
  Eigen::Isometry3d reach_start_ = Eigen::Isometry3d::Identity();
  std::array<double, 2> hip_start_ = {0.0, 0.0};
  Eigen::Isometry3d hold_pose_W_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_CH_ = Eigen::Isometry3d::Identity();
  Planar X_CP_;
  Planar chair_cmd_;
  Eigen::Vector3d chair_rate_ = Eigen::Vector3d::Zero();
  Eigen::Isometry3d tcp_W_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d F_W_ = Eigen::Vector3d::Zero();
};

// ---------------------------------------------------------------------------------------------
// The states that run in the loop: each decides, from what the robot senses, whether to stay,
// move on or fail.

struct Transition {
  StateId next;
  std::string_view failure;  // set with next == kFailed
};

struct LoopContext {
  const ChairPushConfig& c;
  ChairPlan& plan;
  World& world;
  BodyHandle chair;
  MultiBodyHandle robot;
  std::array<GraspHandle, 2>& grasps;
  std::array<ChairArmController*, 2> arms;
  std::array<int, 2> hand_links;
  double t_s;         // time in the state
  double now_s;       // episode time
  bool collided;      // the robot or the chair touched the table or an obstacle (not intended)
  Planar chair_true;  // from the world
  Planar platform;    // sensed platform pose
};

class ApproachChair {
 public:
  static Transition step(const LoopContext& x) {
    if (x.collided) return {StateId::kFailed, "collision"};
    const Planar& g = x.plan.base_goal;
    const bool there = (x.platform.p() - g.p()).norm() < 0.02 &&
                       std::abs(wrap(x.platform.yaw - g.yaw)) < 2.0 * kDegToRad;
    if (x.t_s >= x.plan.approach_s && there) return {StateId::kGrasp, {}};
    if (x.t_s > x.plan.approach_s + 3.0) return {StateId::kFailed, "timeout-approach"};
    return {StateId::kApproach, {}};
  }
};

class GraspChair {
 public:
  static Transition step(const LoopContext& x) {
    if (x.collided) return {StateId::kFailed, "collision"};
    bool all = true;
    for (int a = 0; a < 2; ++a) {
      if (!x.plan.grasping[a]) continue;
      // The hand closes once its TCP is within tolerance of its grasp point, or once it touches
      // the chair's back on the way down (a hand closes on contact).
      const bool near =
          (x.arms[a]->tcp_W().translation() - x.plan.grasp_W[a].translation()).norm() <=
          x.c.grasp_tolerance_m;
      const bool touching =
          x.world.contact_between(BodyRef(x.robot, x.hand_links[a]), x.chair).num_points > 0;
      if (!x.plan.welded[a] && x.t_s >= 0.7 * x.c.reach_s && (near || touching)) {
        x.world.engage(x.grasps[a]);
        x.plan.welded[a] = true;
        x.plan.X_HandChair[a] = x.world.multibody(x.robot).link_pose(x.hand_links[a]).inverse() *
                                x.world.body_pose(x.chair);
      }
      all = all && x.plan.welded[a];
    }
    if (all) return {StateId::kPush, {}};
    if (x.t_s > x.c.reach_s + 1.0) {
      return {StateId::kFailed, "grasp-missed"};
    }
    return {StateId::kGrasp, {}};
  }
};

class PushChair {
 public:
  static Transition step(const LoopContext& x) {
    if (x.collided) return {StateId::kFailed, "collision"};
    for (int a = 0; a < 2; ++a) {
      if (!x.plan.grasping[a]) continue;
      // The grasp is lost when its weld was released or gave way: the chair moved more than
      // `grasp.slip_m` in the hand since it closed.
      const Eigen::Isometry3d X_HC =
          x.world.multibody(x.robot).link_pose(x.hand_links[a]).inverse() *
          x.world.body_pose(x.chair);
      const double slip_m = (X_HC.translation() - x.plan.X_HandChair[a].translation()).norm();
      x.plan.max_slip_m = std::max(x.plan.max_slip_m, slip_m);
      if (!x.world.is_held(x.grasps[a]) || slip_m > x.c.grasp_slip_m) {
        return {StateId::kFailed, "lost-grasp"};
      }
    }
    if (x.t_s >= x.plan.path_s + x.c.settle_s) return {StateId::kRelease, {}};
    return {StateId::kPush, {}};
  }
};

class Release {
 public:
  static void enter(const LoopContext& x) {
    for (int a = 0; a < 2; ++a) {
      x.world.release(x.grasps[a]);
      x.plan.welded[a] = false;
    }
  }
  static Transition step(const LoopContext& x) {
    if (x.t_s >= x.c.release_s) return {StateId::kDone, {}};
    return {StateId::kRelease, {}};
  }
};

// ---------------------------------------------------------------------------------------------

class ChairPushHooks final : public EpisodeHooks {
 public:
  ChairPushHooks(TraceRecorder& trace, const ChairPushConfig& c, ChairPlan& plan,
                 BulletArmsWorld& arms_world, std::array<ChairArmController*, 2> arms,
                 std::array<GraspHandle, 2>& grasps, const Eigen::Vector3d& com_C,
                 std::mt19937_64& vision_rng, std::vector<TaskResult::StateSpan>& states,
                 const std::vector<Obstacle>& obstacles, const Planar& table,
                 std::shared_ptr<const MeshBvh> chair_bvh)
      : trace_(trace),
        c_(c),
        plan_(plan),
        world_(arms_world.scene().world()),
        arms_(arms),
        grasps_(grasps),
        com_C_(com_C),
        rng_(vision_rng),
        states_(states),
        robot_(arms_world.scene().robot("armar")),
        chair_(arms_world.scene().body("chair")),
        q_(world_.multibody(robot_).num_dofs()),
        q_prev_(world_.multibody(robot_).num_dofs()) {
    const MultiBody& mb = world_.multibody(robot_);
    for (const char* j : {"platform_x", "platform_y", "platform_yaw"})
      platform_dofs_.push_back(mb.dof_index(j));
    for (const char* j : {"hip_pitch", "hip_yaw"}) torso_dofs_.push_back(mb.dof_index(j));
    hand_links_ = {mb.link_index("right_hand"), mb.link_index("left_hand")};
    for (int a = 0; a < 2; ++a) {
      const std::string side = a == 0 ? "right_" : "left_";
      for (const char* j :
           {"shoulder1", "shoulder2", "upperarm", "elbow", "underarm", "wrist1", "wrist2"}) {
        const int dof = mb.dof_index(side + j);
        if (dof >= 0) arm_dofs_[a].push_back(dof);
      }
    }
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      obstacle_bodies_.push_back(arms_world.scene().body("obstacle_" + std::to_string(i)));
    }
    for (int i = 0; i < 5; ++i) {
      table_bodies_.push_back(
          arms_world.scene().body(i == 0 ? "table_top" : "table_leg_" + std::to_string(i)));
    }
    // FCL: the chair's parts as one mesh, the platform as a box around its cylinder, the
    // obstacles and the table's legs and top.
    geo_chair_ = geometry_.add_mesh("chair", std::move(chair_bvh), Eigen::Isometry3d::Identity());
    // The platform's cylinder as a sphere of its radius at its mid-height: its horizontal
    // distance to the (taller) obstacles and legs is the cylinder's.
    geo_platform_ =
        geometry_.add_sphere("platform", kPlatformRadiusM, Eigen::Isometry3d::Identity());
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      footprints_.push_back(
          {Planar{obstacles[i].centre.x(), obstacles[i].centre.y(), 0.0}, obstacles[i].half()});
      geo_obstacles_.push_back(geometry_.add_box(
          "obstacle_" + std::to_string(i),
          Eigen::Vector3d(obstacles[i].size.x(), obstacles[i].size.y(), kObstacleHeightM),
          Planar{obstacles[i].centre.x(), obstacles[i].centre.y(), 0.0}.iso(0.5 *
                                                                            kObstacleHeightM)));
    }
    for (const BoxPiece& piece : table_pieces(table)) {
      const int id =
          geometry_.add_box("table_" + std::to_string(geometry_.size()), piece.size, piece.X_W);
      (piece.is_top ? geo_table_top_ : geo_legs_).push_back(id);
      if (!piece.is_top) footprints_.push_back({Planar::of(piece.X_W), 0.5 * piece.size.head<2>()});
    }
    col_state_ = trace.add_column("state");
    col_chair_[0] = trace.add_column("chair_x_m");
    col_chair_[1] = trace.add_column("chair_y_m");
    col_chair_[2] = trace.add_column("chair_yaw_rad");
    col_desired_[0] = trace.add_column("chair_desired_x_m");
    col_desired_[1] = trace.add_column("chair_desired_y_m");
    col_desired_[2] = trace.add_column("chair_desired_yaw_rad");
    col_cmd_[0] = trace.add_column("chair_command_x_m");
    col_cmd_[1] = trace.add_column("chair_command_y_m");
    col_seen_[0] = trace.add_column("chair_seen_x_m");
    col_seen_[1] = trace.add_column("chair_seen_y_m");
    col_lateral_ = trace.add_column("lateral_error_m");
    col_platform_[0] = trace.add_column("platform_x_m");
    col_platform_[1] = trace.add_column("platform_y_m");
    col_platform_[2] = trace.add_column("platform_yaw_rad");
    col_motion_[0] = trace.add_column("platform_motion");
    col_motion_[1] = trace.add_column("torso_motion");
    col_motion_[2] = trace.add_column("arm_motion");
    for (int a = 0; a < 2; ++a) {
      const std::string p = kArmNames[a];
      col_tcp_[a][0] = trace.add_column(p + "_tcp_x_m");
      col_tcp_[a][1] = trace.add_column(p + "_tcp_y_m");
      col_tcp_[a][2] = trace.add_column(p + "_tcp_z_m");
      col_force_[a] = trace.add_column(p + "_wrist_force_n");
    }
    world_.multibody(robot_).joint_positions(q_prev_);
  }

  // LocalizeChair and ComputeTargetRobotPose ran before the loop at t = 0; the loop starts in
  // ApproachChair.
  void begin(StateId first) {
    plan_.state = first;
    plan_.state_enter_s = 0.0;
    states_.push_back({state_name(first), 0.0, 0.0});
  }

  Status after_tick(const ArmObservation& first, bool recording) override {
    const double now = first.time_s;
    const Eigen::Isometry3d X_WC = world_.body_pose(chair_) * Eigen::Translation3d(-com_C_);
    const Planar chair = Planar::of(X_WC);
    const MultiBody& mb = world_.multibody(robot_);
    mb.joint_positions(q_);
    const Planar platform{q_[platform_dofs_[0]], q_[platform_dofs_[1]], q_[platform_dofs_[2]]};
    // Vision: a measurement of the chair's pose at vision.rate_hz, white noise.
    if (now + 1e-9 >= next_vision_s_) {
      next_vision_s_ += 1.0 / c_.vision_rate_hz;
      plan_.chair_seen = {chair.x + c_.track_noise_m * gauss_(rng_),
                          chair.y + c_.track_noise_m * gauss_(rng_),
                          chair.yaw + c_.track_noise_deg * kDegToRad * gauss_(rng_)};
      plan_.seen_s = now;
    }
    const bool collided = collision();
    // The poses the clearances are measured at (every 10 ticks, into space reserved before the
    // loop; FCL measures them after it: its queries allocate).
    if (tick_++ % 10 == 0 && poses_.size() < poses_.capacity()) {
      poses_.push_back({world_.body_pose(chair_), platform.iso(kBaseZM + 0.2)});
    }
    // Joint motion of the push, per group (measured).
    if (plan_.state == StateId::kPush) {
      const auto add = [&](const std::vector<int>& dofs, double& sum) {
        for (int d : dofs) sum += std::abs(q_[d] - q_prev_[d]);
      };
      add(platform_dofs_, motion_[0]);
      add(torso_dofs_, motion_[1]);
      for (int a = 0; a < 2; ++a) {
        if (plan_.grasping[a]) add(arm_dofs_[a], motion_[2]);
      }
      // Lateral error: across the desired path's direction.
      const ChairArmController& lead = *arms_[plan_.lead];
      const Planar d = lead.chair_desired();
      const Eigen::Vector2d v = lead.chair_desired_velocity();
      if (v.norm() > 1e-3) normal_ = Eigen::Vector2d(-v.y(), v.x()).normalized();
      lateral_m_ = (chair.p() - d.p()).dot(normal_);
      lateral_.add(lateral_m_);
    }
    q_prev_ = q_;

    LoopContext x{c_,      plan_,       world_,
                  chair_,  robot_,      grasps_,
                  arms_,   hand_links_, now - plan_.state_enter_s,
                  now,     collided,    chair,
                  platform};
    Transition tr{plan_.state, {}};
    switch (plan_.state) {
      case StateId::kApproach:
        tr = ApproachChair::step(x);
        break;
      case StateId::kGrasp:
        tr = GraspChair::step(x);
        break;
      case StateId::kPush:
        tr = PushChair::step(x);
        break;
      case StateId::kRelease:
        tr = Release::step(x);
        break;
      default:
        break;
    }
    if (recording) record(chair, platform);
    final_chair_ = chair;
    if (tr.next != plan_.state) {
      states_.back().exit_s = now;
      plan_.state = tr.next;
      plan_.state_enter_s = now;
      states_.push_back({state_name(tr.next), now, now});
      if (tr.next == StateId::kRelease) Release::enter(x);
      if (tr.next == StateId::kFailed) {
        const std::string_view reason = tr.failure == "collision" ? collision_ : tr.failure;
        return Status::failed(std::string(reason) + " in " + states_[states_.size() - 2].name);
      }
    }
    return Status::ok();
  }

  bool finished() const override { return plan_.state == StateId::kDone; }

  double lateral_rms_m() const { return lateral_.rms(); }
  // Reserves room for the poses of an episode of `ticks` ticks.
  void reserve(std::int64_t ticks) { poses_.reserve(static_cast<std::size_t>(ticks / 10 + 2)); }
  // The smallest FCL distance over the episode of the chair's parts and the platform to the
  // obstacles and the table's legs, and of the platform to the
  // table's top (the chair's seat goes under it on purpose).
  double clearance_m() {
    double clearance = std::numeric_limits<double>::infinity();
    // The obstacles and legs in the order of footprints_.
    std::vector<int> pieces = geo_obstacles_;
    pieces.insert(pieces.end(), geo_legs_.begin(), geo_legs_.end());
    for (const auto& [X_WChair, X_WPlatform] : poses_) {
      geometry_.set_pose(geo_chair_, X_WChair);
      geometry_.set_pose(geo_platform_, X_WPlatform);
      const Eigen::Vector2d chair_xy = X_WChair.translation().head<2>();
      const Eigen::Vector2d platform_xy = X_WPlatform.translation().head<2>();
      for (std::size_t i = 0; i < pieces.size(); ++i) {
        // The exact (FCL) distance only where the footprints' distance, less the chair's or the
        // platform's reach from its centre, could beat the smallest so far.
        const Footprint& f = footprints_[i];
        const auto apart = [&](const Eigen::Vector2d& p) {
          return (f.pose.inverse_apply(p).cwiseAbs() - f.half).cwiseMax(0.0).norm();
        };
        if (apart(chair_xy) - kChairReachM < clearance) {
          clearance = std::min(clearance, geometry_.distance(geo_chair_, pieces[i]).distance_m);
        }
        if (apart(platform_xy) - kPlatformRadiusM < clearance) {
          clearance = std::min(clearance, geometry_.distance(geo_platform_, pieces[i]).distance_m);
        }
      }
      for (int t : geo_table_top_) {
        clearance = std::min(clearance, geometry_.distance(geo_platform_, t).distance_m);
      }
    }
    return clearance;
  }
  const std::array<double, 3>& motion() const { return motion_; }
  const Planar& final_chair() const { return final_chair_; }

 private:
  // A contact of the robot or the chair with an obstacle, of the robot with the table, or of the
  // chair with a table leg (the seat under the top is the intended motion).
  // Sets collision_ to what touched what (the failure's reason names it).
  bool collision() {
    const auto touch = [&](BodyRef a, BodyRef b, std::string_view what) {
      if (world_.contact_between(a, b).num_points == 0) return false;
      collision_ = what;
      return true;
    };
    for (BodyHandle o : obstacle_bodies_) {
      if (touch(robot_, o, "collision-robot-obstacle")) return true;
      if (touch(chair_, o, "collision-chair-obstacle")) return true;
    }
    for (std::size_t i = 0; i < table_bodies_.size(); ++i) {
      if (touch(robot_, table_bodies_[i], "collision-robot-table")) return true;
      if (i > 0 && touch(chair_, table_bodies_[i], "collision-chair-table-leg")) return true;
    }
    return false;
  }

  void record(const Planar& chair, const Planar& platform) {
    const ChairArmController& lead = *arms_[plan_.lead];
    const Planar d = lead.chair_desired();
    trace_.set(col_state_, static_cast<double>(plan_.state));
    trace_.set(col_chair_[0], chair.x);
    trace_.set(col_chair_[1], chair.y);
    trace_.set(col_chair_[2], chair.yaw);
    trace_.set(col_desired_[0], d.x);
    trace_.set(col_desired_[1], d.y);
    trace_.set(col_desired_[2], d.yaw);
    trace_.set(col_cmd_[0], lead.chair_command().x);
    trace_.set(col_cmd_[1], lead.chair_command().y);
    trace_.set(col_seen_[0], plan_.chair_seen.x);
    trace_.set(col_seen_[1], plan_.chair_seen.y);
    trace_.set(col_lateral_, lateral_m_);
    trace_.set(col_platform_[0], platform.x);
    trace_.set(col_platform_[1], platform.y);
    trace_.set(col_platform_[2], platform.yaw);
    for (int k = 0; k < 3; ++k) trace_.set(col_motion_[k], motion_[k]);
    for (int a = 0; a < 2; ++a) {
      for (int k = 0; k < 3; ++k) trace_.set(col_tcp_[a][k], arms_[a]->tcp_W().translation()[k]);
      trace_.set(col_force_[a], arms_[a]->F_W().norm());
    }
  }

  TraceRecorder& trace_;
  const ChairPushConfig& c_;
  ChairPlan& plan_;
  World& world_;
  std::array<ChairArmController*, 2> arms_;
  std::array<GraspHandle, 2>& grasps_;
  Eigen::Vector3d com_C_;
  std::mt19937_64& rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  std::vector<TaskResult::StateSpan>& states_;
  MultiBodyHandle robot_;
  BodyHandle chair_;
  std::vector<BodyHandle> obstacle_bodies_;
  std::vector<BodyHandle> table_bodies_;
  std::vector<int> platform_dofs_;
  std::array<int, 2> hand_links_ = {-1, -1};
  std::vector<int> torso_dofs_;
  std::array<std::vector<int>, 2> arm_dofs_;
  Eigen::VectorXd q_;
  Eigen::VectorXd q_prev_;
  std::array<double, 3> motion_ = {0.0, 0.0, 0.0};
  GeometryScene geometry_;
  int geo_chair_ = -1;
  int geo_platform_ = -1;
  std::vector<int> geo_obstacles_;
  std::vector<int> geo_legs_;
  std::vector<int> geo_table_top_;
  std::vector<std::pair<Eigen::Isometry3d, Eigen::Isometry3d>> poses_;
  struct Footprint {
    Planar pose;
    Eigen::Vector2d half;
  };
  std::vector<Footprint> footprints_;  // of the obstacles, then the legs
  long tick_ = 0;
  double next_vision_s_ = 0.0;
  WindowStats lateral_;
  double lateral_m_ = 0.0;
  Eigen::Vector2d normal_ = Eigen::Vector2d::UnitY();
  Planar final_chair_;
  std::string_view collision_ = "collision";
  int col_state_;
  int col_chair_[3];
  int col_desired_[3];
  int col_cmd_[2];
  int col_seen_[2];
  int col_lateral_;
  int col_platform_[3];
  int col_motion_[3];
  int col_tcp_[2][3];
  int col_force_[2];
};

// ARMAR-III's start configuration: elbows bent, hands in front (as box-carry).
Eigen::VectorXd start_configuration(const RobotModel& model, const Planar& platform) {
  return armar3_start_configuration(model, platform.x, platform.y, platform.yaw);
}

// A min-jerk demonstration through planar waypoints, sampled every dt_s, yaw unwrapped.
Eigen::MatrixXd planar_demo(const std::vector<Planar>& via, const std::vector<double>& times,
                            double dt_s) {
  const int samples = static_cast<int>(std::lround(times.back() / dt_s)) + 1;
  Eigen::MatrixXd demo(samples, 3);
  std::size_t seg = 1;
  for (int i = 0; i < samples; ++i) {
    const double t = std::min(i * dt_s, times.back());
    while (seg + 1 < times.size() && t > times[seg]) ++seg;
    const double span = times[seg] - times[seg - 1];
    const double s = span > 0.0 ? minimum_jerk((t - times[seg - 1]) / span) : 1.0;
    const Planar& a = via[seg - 1];
    const Planar& b = via[seg];
    demo.row(i) << a.x + s * (b.x - a.x), a.y + s * (b.y - a.y), a.yaw + s * wrap(b.yaw - a.yaw);
  }
  return demo;
}

// A collision-free route for a planar pose from `start` to `goal`: straight if it is free, else
// the shortest route A* finds over an 8-connected grid of the room (+-4 m, `kRouteGridM`
// spacing) between free nodes joined by free legs, from the start to the goal through the grid
// nodes near each (within 1.5 spacings), and then shortened: from each kept point on, the
// farthest later point it sees along a free leg is the next. `blocked` says whether a pose comes
// closer to an obstacle than the planner's margin. The heading along the route follows the share
// of the way from start to goal (at a point p: |p - start| / (|p - start| + |goal - p|)). Each leg
// is checked every 2 cm and 2 degrees (position and heading interpolated as the minimum-jerk
// demonstration does); a start inside the margin may be left along the first leg. Empty when no
// route is found.
constexpr double kRouteGridM = 0.1;

template <class Blocked>
std::vector<Planar> plan_route(const Planar& start, const Planar& goal, Blocked&& blocked) {
  const auto leg_free = [&](const Planar& a, const Planar& b) {
    bool leaving = blocked(a);
    const double dyaw = wrap(b.yaw - a.yaw);
    const int n =
        std::max(2, static_cast<int>(std::ceil(std::max((b.p() - a.p()).norm() / 0.02,
                                                        std::abs(dyaw) / (2.0 * kDegToRad)))));
    for (int i = 0; i <= n; ++i) {
      const double s = static_cast<double>(i) / n;
      const bool hit =
          blocked(Planar{a.x + s * (b.x - a.x), a.y + s * (b.y - a.y), a.yaw + s * dyaw});
      if (hit && !leaving) return false;
      leaving = leaving && hit;
    }
    return true;
  };
  if (leg_free(start, goal)) return {start, goal};

  // Grid nodes 0 .. n*n-1, then the start (n*n) and the goal (n*n + 1).
  constexpr double kRoomM = 4.0;
  const int n = static_cast<int>(std::lround(2.0 * kRoomM / kRouteGridM)) + 1;
  const int start_id = n * n;
  const int goal_id = n * n + 1;
  const double total_yaw = wrap(goal.yaw - start.yaw);
  const auto pose_of = [&](int id) {
    if (id == start_id) return start;
    if (id == goal_id) return goal;
    const Eigen::Vector2d p(-kRoomM + (id % n) * kRouteGridM, -kRoomM + (id / n) * kRouteGridM);
    const double from = (p - start.p()).norm();
    const double to = (goal.p() - p).norm();
    const double share = from + to > 0.0 ? from / (from + to) : 0.0;
    return Planar{p.x(), p.y(), start.yaw + share * total_yaw};
  };
  std::vector<signed char> node_free(static_cast<std::size_t>(n * n), -1);
  const auto is_free = [&](int id) {
    signed char& f = node_free[static_cast<std::size_t>(id)];
    if (f < 0) f = blocked(pose_of(id)) ? 0 : 1;
    return f == 1;
  };
  // The grid nodes within 1.5 spacings of a point.
  const auto near_nodes = [&](const Eigen::Vector2d& p, std::vector<int>& out) {
    out.clear();
    const int ci = static_cast<int>(std::lround((p.x() + kRoomM) / kRouteGridM));
    const int cj = static_cast<int>(std::lround((p.y() + kRoomM) / kRouteGridM));
    for (int j = cj - 2; j <= cj + 2; ++j) {
      for (int i = ci - 2; i <= ci + 2; ++i) {
        if (i < 0 || j < 0 || i >= n || j >= n) continue;
        const int id = j * n + i;
        if ((pose_of(id).p() - p).norm() <= 1.5 * kRouteGridM) out.push_back(id);
      }
    }
  };
  std::vector<int> goal_nodes;
  near_nodes(goal.p(), goal_nodes);
  std::vector<double> cost(static_cast<std::size_t>(n * n + 2),
                           std::numeric_limits<double>::infinity());
  std::vector<int> parent(static_cast<std::size_t>(n * n + 2), -1);
  std::vector<char> closed(static_cast<std::size_t>(n * n + 2), 0);
  using Entry = std::pair<double, int>;  // (cost + heuristic, node): ties break on the node id
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const auto relax = [&](int from, int to, double length) {
    const double c = cost[static_cast<std::size_t>(from)] + length;
    if (c >= cost[static_cast<std::size_t>(to)]) return;
    cost[static_cast<std::size_t>(to)] = c;
    parent[static_cast<std::size_t>(to)] = from;
    open.push({c + (goal.p() - pose_of(to).p()).norm(), to});
  };
  cost[static_cast<std::size_t>(start_id)] = 0.0;
  open.push({(goal.p() - start.p()).norm(), start_id});
  std::vector<int> near;
  while (!open.empty()) {
    const int id = open.top().second;
    open.pop();
    if (closed[static_cast<std::size_t>(id)] != 0) continue;
    closed[static_cast<std::size_t>(id)] = 1;
    if (id == goal_id) break;
    const Planar here = pose_of(id);
    if (id == start_id) {
      near_nodes(start.p(), near);
      for (const int next : near) {
        if (is_free(next) && leg_free(start, pose_of(next)))
          relax(id, next, (pose_of(next).p() - start.p()).norm());
      }
      continue;
    }
    if (std::find(goal_nodes.begin(), goal_nodes.end(), id) != goal_nodes.end() &&
        leg_free(here, goal)) {
      relax(id, goal_id, (goal.p() - here.p()).norm());
    }
    const int i = id % n;
    const int j = id / n;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        if ((di == 0 && dj == 0) || i + di < 0 || j + dj < 0 || i + di >= n || j + dj >= n)
          continue;
        const int next = (j + dj) * n + (i + di);
        if (closed[static_cast<std::size_t>(next)] != 0 || !is_free(next)) continue;
        const Planar there = pose_of(next);
        if (leg_free(here, there)) relax(id, next, (there.p() - here.p()).norm());
      }
    }
  }
  if (parent[static_cast<std::size_t>(goal_id)] < 0) return {};
  std::vector<Planar> path;
  for (int id = goal_id; id >= 0; id = parent[static_cast<std::size_t>(id)]) {
    path.push_back(pose_of(id));
  }
  std::reverse(path.begin(), path.end());
  // Shortened: from each kept point, the farthest later one it sees.
  std::vector<Planar> route = {path.front()};
  std::size_t at = 0;
  while (at + 1 < path.size()) {
    std::size_t next = at + 1;
    for (std::size_t k = path.size() - 1; k > at + 1; --k) {
      if (leg_free(path[at], path[k])) {
        next = k;
        break;
      }
    }
    route.push_back(path[next]);
    at = next;
  }
  return route;
}

std::vector<std::string> controller_names() {
  std::vector<std::string> names;
  for (const auto& [name, value] : kControllers) names.push_back(name);
  return names;
}

class ChairPushTask final : public BoundTask<ChairPushConfig> {
 public:
  ChairPushTask()
      : BoundTask("chair-push",
                  "ARMAR-III pushes an office chair under a table: the report's statechart, a "
                  "grasp and base pose from reachability maps, the 12-dof weighted IK and the "
                  "chair controller (report 2.2)",
                  controller_names(), make_binding()) {}

 protected:
  TaskResult run_config(const ChairPushConfig& c, std::string_view controller,
                        TaskContext& context) const override {
    const ChairController kind = choice_value(kControllers, controller);
    EpisodeClock clock = c.world.clock();
    const double dt_s = clock.control_dt_s();
    const std::shared_ptr<const RobotModel> model =
        context.assets->robot_model("robots/armar3/armar3.urdf");

    // The true scene.
    const Planar table{c.table_x_m, c.table_y_m, c.table_yaw_deg * kDegToRad};
    const Planar target_true = chair_target(c, table);
    Planar chair0{c.chair_x_m, c.chair_y_m, c.chair_yaw_deg * kDegToRad};
    if (c.path == PathKind::kStraight)
      chair0 = target_true.compose({-c.straight_length_m, 0.0, 0.0});
    const std::vector<Obstacle> obstacles = obstacles_for(c, chair0, target_true);
    const Planar robot0{c.robot_x_m, c.robot_y_m, c.robot_yaw_deg * kDegToRad};
    check_scene(c, table, chair0, robot0, obstacles);

    TaskResult result;
    result.plant = Plant::kBullet;
    ChairPlan plan;
    // LocalizeChair: one vision draw of every pose.
    std::mt19937_64& vision = context.streams[RngStream::kVision];
    std::normal_distribution<double> gauss(0.0, 1.0);
    const auto seen = [&](const Planar& p) {
      const double ex = c.vision_noise_m * gauss(vision);
      const double ey = c.vision_noise_m * gauss(vision);
      const double eyaw = c.vision_noise_deg * kDegToRad * gauss(vision);
      return Planar{p.x + ex, p.y + ey, p.yaw + eyaw};
    };
    plan.estimate.chair = seen(chair0);
    plan.estimate.table = seen(table);
    for (const Obstacle& o : obstacles) {
      const Planar e = seen({o.centre.x(), o.centre.y(), 0.0});
      plan.estimate.obstacles.push_back({e.p(), o.size});
    }
    result.states.push_back({state_name(StateId::kLocalize), 0.0, 0.0});
    plan.target = chair_target(c, plan.estimate.table);

    // ComputeTargetRobotPose.
    result.states.push_back({state_name(StateId::kCompute), 0.0, 0.0});
    const Eigen::VectorXd q0 = start_configuration(*model, robot0);
    const std::string failure = compute_target_pose(c, *model, q0, plan, context);
    if (!failure.empty()) {
      result.states.push_back({state_name(StateId::kFailed), 0.0, 0.0});
      result.status = Status::failed(failure);
      result.metrics = empty_metrics();
      result.labels.push_back({"grasp", "none"});
      return result;
    }
    result.labels.push_back(
        {"grasp", plan.two_hands() ? "both" : (plan.grasping[0] ? "right" : "left")});

    // Before the push the robot localizes the target at the table with foveal vision (report
    // 2.2), to the tracking accuracy; the table does not move, so the estimate is drawn now.
    {
      const double ex = c.track_noise_m * gauss(vision);
      const double ey = c.track_noise_m * gauss(vision);
      const double eyaw = c.track_noise_deg * kDegToRad * gauss(vision);
      plan.target = chair_target(c, Planar{table.x + ex, table.y + ey, table.yaw + eyaw});
    }
    // The DMPs: the base's approach and the chair's path.
    DiscreteDmpParams dmp_params;
    dmp_params.kernels = c.kernels;
    dmp_params.amplitude_scaling = false;
    const double half_margin = 0.5 * c.clearance_margin_m;
    // The approach: the platform clear of the obstacles, the chair and the table.
    const auto robot_blocked = [&](const Planar& p) {
      for (const Obstacle& o : plan.estimate.obstacles) {
        if (obstacle_distance(p.p(), o) < kRobotEnvelopeM + half_margin) return true;
      }
      return (p.p() - plan.estimate.chair.p()).norm() <
                 kPlatformRadiusM + kChairFootprintM + half_margin ||
             table_distance(p.p(), plan.estimate.table) < kPlatformRadiusM + half_margin;
    };
    const std::vector<Planar> approach_route = plan_route(robot0, plan.base_goal, robot_blocked);
    // The push: the chair clear of the obstacles and table legs, the robot behind it (where it
    // will stand relative to the chair) clear of the obstacles and the table.
    const Planar platform_C = plan.estimate.chair.inverse().compose(plan.base_goal);
    std::vector<BoxPiece> legs = table_pieces(plan.estimate.table);
    legs.erase(legs.begin());  // the top: the seat goes under it
    const auto chair_blocked = [&](const Planar& chair) {
      const Planar robot = chair.compose(platform_C);
      for (const Obstacle& o : plan.estimate.obstacles) {
        if (obstacle_distance(chair.p(), o) < kChairFootprintM + half_margin ||
            obstacle_distance(robot.p(), o) < kRobotEnvelopeM + half_margin) {
          return true;
        }
      }
      for (const BoxPiece& leg : legs) {
        const Eigen::Vector2d d =
            Planar::of(leg.X_W).inverse_apply(chair.p()).cwiseAbs() - 0.5 * leg.size.head<2>();
        if (d.cwiseMax(0.0).norm() < kChairFootprintM + half_margin) return true;
      }
      return table_distance(robot.p(), plan.estimate.table) < kPlatformRadiusM + half_margin;
    };
    std::vector<Planar> via;
    if (c.path == PathKind::kPlanned) {
      const Planar pre = plan.target.compose({-c.target_depth_m - c.pre_target_m, 0.0, 0.0});
      via = plan_route(plan.estimate.chair, pre, chair_blocked);
      if (!via.empty()) via.push_back(plan.target);
    } else {
      via = {plan.estimate.chair, plan.target};
    }
    if (approach_route.empty() || via.empty()) {
      result.states.push_back({state_name(StateId::kFailed), 0.0, 0.0});
      result.status = Status::failed(approach_route.empty() ? "no-collision-free-approach"
                                                            : "no-collision-free-path");
      result.metrics = empty_metrics();
      return result;
    }
    // Minimum-jerk legs, timed by the platform's and the chair's mean speeds (a minimum-jerk
    // leg peaks at 1.875 times its mean speed).
    const auto timed = [](std::vector<Planar>& route, double speed_m_s, double yaw_rate) {
      std::vector<double> times = {0.0};
      for (std::size_t i = 1; i < route.size(); ++i) {
        route[i].yaw = route[i - 1].yaw + wrap(route[i].yaw - route[i - 1].yaw);
        const double len = (route[i].p() - route[i - 1].p()).norm();
        times.push_back(times.back() +
                        std::max({1.0, 1.875 * len / speed_m_s,
                                  std::abs(route[i].yaw - route[i - 1].yaw) / yaw_rate}));
      }
      return times;
    };
    std::vector<Planar> approach_via = approach_route;
    const std::vector<double> approach_times = timed(approach_via, c.base_speed_m_s, 0.5);
    plan.approach_s = approach_times.back();
    DiscreteDmp approach =
        fit_discrete_dmp(dmp_params, planar_demo(approach_via, approach_times, dt_s), dt_s).dmp;
    const std::vector<double> times = timed(via, c.chair_speed_m_s, 0.4);
    plan.path_s = times.back();
    DiscreteDmp path = fit_discrete_dmp(dmp_params, planar_demo(via, times, dt_s), dt_s).dmp;

    // The world.
    const ChairGeometry geometry = chair_geometry(c.chair_mass_kg);
    BulletArmsWorld arms_world(
        build_scene(scene_spec(c, table, chair0, obstacles, geometry), *context.assets),
        arm_specs(c), JointHold{c.hip_stiffness, c.hip_damping});
    arms_world.set_robot_configuration(0, q0);
    World& w = arms_world.scene().world();
    const MultiBodyHandle robot = arms_world.scene().robot("armar");
    const BodyHandle chair_body = arms_world.scene().body("chair");
    std::array<GraspHandle, 2> grasps;
    for (int a = 0; a < 2; ++a) {
      const int hand = w.multibody(robot).link_index(a == 0 ? "right_hand" : "left_hand");
      grasps[static_cast<std::size_t>(a)] = w.prepare_grasp(robot, hand, chair_body);
    }
    std::array<std::unique_ptr<ChairArmController>, 2> controllers;
    for (int a = 0; a < 2; ++a) {
      controllers[a] = std::make_unique<ChairArmController>(c, plan, kind, a, model, dt_s);
      controllers[a]->set_plans(approach, path);
      controllers[a]->set_start(q0);
    }
    std::array<ChairArmController*, 2> arm_ptrs = {controllers[0].get(), controllers[1].get()};
    TriangleMesh merged;
    for (const CompoundPart& part : geometry.parts_B) {
      const int offset = static_cast<int>(merged.vertices_m.size());
      merged.vertices_m.insert(merged.vertices_m.end(), part.mesh->vertices_m.begin(),
                               part.mesh->vertices_m.end());
      for (const auto& t : part.mesh->triangles) {
        merged.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
      }
    }
    ChairPushHooks hooks(context.trace, c, plan, arms_world, arm_ptrs, grasps, geometry.com_C,
                         vision, result.states, obstacles, table, make_mesh_bvh(merged));
    hooks.begin(StateId::kApproach);
    result.states.reserve(16);  // the loop's transitions allocate nothing
    // The budget: every state's timeout.
    clock.ticks = clock.ticks_in(plan.approach_s + 3.0 + c.reach_s + 1.0 + plan.path_s +
                                 c.settle_s + c.release_s + 1.0);
    hooks.reserve(clock.ticks);
    ArmController* const arm_controllers[] = {controllers[0].get(), controllers[1].get()};
    const EpisodeStats stats = run_episode(clock, arms_world, arm_controllers, PeerChannelParams{},
                                           PeerTopology::none(2), hooks, context);
    result.take(stats);
    if (!result.states.empty()) result.states.back().exit_s = stats.sim_time_s;

    MetricSet& m = result.metrics;
    const Planar& chair_end = hooks.final_chair();
    m.set("final_position_error_m", (chair_end.p() - target_true.p()).norm());
    m.set("final_yaw_error_deg", std::abs(wrap(chair_end.yaw - target_true.yaw)) / kDegToRad);
    m.set("lateral_rms_m", hooks.lateral_rms_m());
    const double clearance_m = hooks.clearance_m();
    m.set("min_obstacle_clearance_m", std::isfinite(clearance_m) ? clearance_m : 10.0);
    const auto& motion = hooks.motion();
    m.set("platform_motion", motion[0]);
    m.set("torso_motion", motion[1]);
    m.set("arm_motion", motion[2]);
    const double total = motion[0] + motion[1] + motion[2];
    m.set("platform_share", total > 0.0 ? motion[0] / total : 0.0);
    for (StateId s : {StateId::kApproach, StateId::kGrasp, StateId::kPush, StateId::kRelease}) {
      double time = 0.0;
      for (const auto& span : result.states) {
        if (span.name == state_name(s)) time += span.exit_s - span.enter_s;
      }
      m.set(std::string("time_") + state_name(s) + "_s", time);
    }
    m.set("done", plan.state == StateId::kDone ? 1.0 : 0.0);
    m.set("grasp_slip_max_m", plan.max_slip_m);
    // The base pose ComputeTargetRobotPose chose, in the chair's frame as it was estimated.
    const Planar base_C = plan.estimate.chair.inverse().compose(plan.base_goal);
    m.set("base_x_chair_m", base_C.x);
    m.set("base_y_chair_m", base_C.y);
    m.set("base_yaw_chair_deg", wrap(base_C.yaw) / kDegToRad);
    if (result.status.is_ok() && plan.state != StateId::kDone) {
      result.status = Status::failed("timeout in " + std::string(state_name(plan.state)));
    }
    if (result.status.is_ok()) {
      result.status =
          check_goals(m, {{"final_position_error_m", c.goal_position_m, "goal.position_m"},
                          {"final_yaw_error_deg", c.goal_yaw_deg, "goal.yaw_deg"},
                          {"min_obstacle_clearance_m", 0.0, "plan.clearance_m", false}});
    }
    return result;
  }

 private:
  static MetricSet empty_metrics() {
    MetricSet m;
    for (const char* name : {"final_position_error_m", "final_yaw_error_deg", "lateral_rms_m",
                             "min_obstacle_clearance_m", "platform_motion", "torso_motion",
                             "arm_motion", "platform_share"}) {
      m.set(name, 0.0);
    }
    m.set("done", 0.0);
    m.set("grasp_slip_max_m", 0.0);
    return m;
  }

  // ComputeTargetRobotPose: the grasp and the base pose, or the failure's reason.
  static std::string compute_target_pose(const ChairPushConfig& c, const RobotModel& model,
                                         const Eigen::VectorXd& q0, ChairPlan& plan,
                                         TaskContext& context) {
    const Planar& chair = plan.estimate.chair;
    ReachabilityGrid grid;
    grid.min_corner_m = Eigen::Vector3d(-0.4, -1.2, 0.3);
    grid.cell_size_m = 0.05;
    grid.cells = Eigen::Vector3i(32, 48, 28);
    std::array<std::shared_ptr<const ReachabilityMap>, 2> maps;
    for (int a = 0; a < 2; ++a) {
      maps[a] = context.assets->reachability_map(
          "robots/armar3/armar3.urdf", a == 0 ? "right_torso_arm" : "left_torso_arm", grid,
          static_cast<std::uint64_t>(c.reach_samples), 20121 + static_cast<std::uint64_t>(a));
    }
    // The hand's orientation at the grasp: as at the start relative to the platform, turned to
    // face along the chair's x.
    RobotData data(model);
    Eigen::VectorXd q_rest = q0;
    for (const char* j : {"platform_x", "platform_y", "platform_yaw"})
      q_rest[model.dof_index(j).value] = 0.0;
    forward_kinematics(model, data, q_rest);
    std::array<Eigen::Matrix3d, 2> R_PH;
    for (int a = 0; a < 2; ++a) {
      R_PH[a] = tip_pose_W(data, model.chain(a == 0 ? "right_arm" : "left_arm"),
                           Eigen::Isometry3d::Identity())
                    .linear();
    }
    BasePoseQuery query;
    query.p_WGrasp = Eigen::Vector3d(chair.x, chair.y, 0.0);
    query.search_radius_m = 1.4;
    query.xy_step_m = 0.05;
    query.yaw_steps = 36;
    query.footprint_radius_m = kRobotEnvelopeM + c.clearance_margin_m;
    for (const Obstacle& o : plan.estimate.obstacles) {
      query.obstacles.push_back({o.centre - o.half(), o.centre + o.half()});
    }
    // Behind the chair's back, far enough that the platform stays clear of the table when the
    // chair is in place, clear of the chair, facing within `plan.max_turn_deg` of its push
    // direction.
    const double behind_m = -(kBackRearM + 0.05);
    const double min_back_m = c.target_depth_m + kPlatformRadiusM + c.clearance_margin_m + 0.05;
    query.admissible = [&](double x, double y, double yaw) {
      const Eigen::Vector2d local = chair.inverse_apply(Eigen::Vector2d(x, y));
      if (local.x() > behind_m - kPlatformRadiusM + 0.1) return false;
      if (local.x() > -min_back_m) return false;
      if (local.norm() < kChairFootprintM + kPlatformRadiusM + c.clearance_margin_m) return false;
      const bool ok = std::abs(wrap(yaw - chair.yaw)) <= c.max_turn_deg * kDegToRad;
      return ok;
    };
    struct Option {
      std::array<bool, 2> hands;
      const char* name;
    };
    std::vector<Option> options;
    if (c.hands == HandChoice::kAuto || c.hands == HandChoice::kBoth)
      options.push_back({{true, true}, "both"});
    if (c.hands == HandChoice::kAuto || c.hands == HandChoice::kRight)
      options.push_back({{true, false}, "right"});
    if (c.hands == HandChoice::kAuto || c.hands == HandChoice::kLeft)
      options.push_back({{false, true}, "left"});
    const double root_z = kBaseZM;
    double best_m = 0.0;
    bool found = false;
    for (const Option& option : options) {
      std::vector<GraspTarget> targets;
      std::array<Eigen::Isometry3d, 2> grasp_W;
      for (int a = 0; a < 2; ++a) {
        const Eigen::Vector3d g_C = grasp_point_C(c, a);
        const Eigen::Vector2d g = chair.apply(g_C.head<2>());
        grasp_W[a].setIdentity();
        grasp_W[a].translation() = Eigen::Vector3d(g.x(), g.y(), g_C.z());
        grasp_W[a].linear() =
            Eigen::AngleAxisd(chair.yaw - (a == 1 ? 1.0 : -1.0) * c.grasp_turn_deg * kDegToRad,
                              Eigen::Vector3d::UnitZ())
                .toRotationMatrix() *
            R_PH[a];
        if (option.hands[a]) {
          GraspTarget target{maps[a].get(), grasp_W[a].translation()};
          target.orientation = c.reach_orientation_deg > 0.0;
          target.R_WGrasp = grasp_W[a].linear();
          target.orientation_tolerance_rad = c.reach_orientation_deg * kDegToRad;
          targets.push_back(target);
        }
      }
      const std::vector<BasePose> ranked = ranked_base_poses(targets, query, root_z, 40);
      // The first candidate whose hands' full poses (position and orientation) IK reaches with
      // the torso and arm (right_torso_arm / left_torso_arm).
      for (const BasePose& pose : ranked) {
        if (pose.manipulability <= best_m) break;
        if (!on_own_side(option.hands, grasp_W, pose)) continue;
        Eigen::VectorXd q_grasp;
        if (!ik_reaches(model, q0, option.hands, grasp_W, pose, q_grasp)) continue;
        plan.hip_pitch = q_grasp[model.dof_index("hip_pitch").value];
        plan.hip_yaw = q_grasp[model.dof_index("hip_yaw").value];
        plan.grasping = option.hands;
        plan.lead = option.hands[0] ? 0 : 1;
        plan.base_goal = {pose.x_m, pose.y_m, pose.yaw_rad};
        plan.grasp_W = grasp_W;
        best_m = pose.manipulability;
        found = true;
        break;
      }
      // Two hands are firmer than one: taken whenever feasible.
      if (found && option.hands[0] && option.hands[1]) break;
    }
    if (!found) return "no-feasible-grasp";
    return {};
  }

  // A hand pushes on its own side of the robot: the right hand's grasp right of the platform's
  // sagittal plane, the left's left of it (a hand reaching across the body pushes weakly and its
  // arm would sweep the torso).
  static bool on_own_side(const std::array<bool, 2>& hands,
                          const std::array<Eigen::Isometry3d, 2>& grasp_W, const BasePose& pose) {
    const Planar base{pose.x_m, pose.y_m, pose.yaw_rad};
    for (int a = 0; a < 2; ++a) {
      if (!hands[a]) continue;
      const double y = base.inverse_apply(grasp_W[a].translation().head<2>()).y();
      if ((a == 0 && y > 0.0) || (a == 1 && y < 0.0)) return false;
    }
    return true;
  }

  static bool ik_reaches(const RobotModel& model, const Eigen::VectorXd& q0,
                         const std::array<bool, 2>& hands,
                         const std::array<Eigen::Isometry3d, 2>& grasp_W, const BasePose& pose,
                         Eigen::VectorXd& q) {
    RobotData data(model);
    q = q0;
    q[model.dof_index("platform_x").value] = pose.x_m;
    q[model.dof_index("platform_y").value] = pose.y_m;
    q[model.dof_index("platform_yaw").value] = pose.yaw_rad;
    const Eigen::Isometry3d X_WB(Eigen::Translation3d(0.0, 0.0, kBaseZM));
    IkParams params;
    params.max_iterations = 200;
    params.position_tolerance_m = 5e-3;
    params.orientation_tolerance_rad = 3.0 * kDegToRad;
    for (int a = 0; a < 2; ++a) {
      if (!hands[a]) continue;
      const KinematicChain& chain = model.chain(a == 0 ? "right_torso_arm" : "left_torso_arm");
      // Two hands share the hip: the first arm may lean it forward (pitch; its yaw stays
      // straight), the second reaches from there with its arm alone.
      if (hands[0] && hands[1]) {
        params.weights = Eigen::VectorXd::Ones(chain.num_dofs());
        params.weights[1] = std::numeric_limits<double>::infinity();
        if (a == 1) params.weights[0] = std::numeric_limits<double>::infinity();
      } else {
        params.weights.resize(0);
      }
      const IkResult r = solve_ik(model, data, chain, X_WB.inverse() * grasp_W[a], params, q);
      if (r.status != IkStatus::kConverged) return false;
    }
    return true;
  }

  // Refuses, before anything is built, a scene that cannot be set up: the chair, the robot or an
  // obstacle overlapping the table or each other.
  static void check_scene(const ChairPushConfig& c, const Planar& table, const Planar& chair,
                          const Planar& robot, const std::vector<Obstacle>& obstacles) {
    const auto refuse = [](const std::string& what) { throw InputError(what); };
    // A position in a message, to the millimetre.
    const auto mm = [](double v) { return format_double(std::round(v * 1e3) / 1e3); };
    if (table_distance(chair.p(), table) < kChairFootprintM + 0.05) {
      refuse((c.path == PathKind::kStraight ? std::string("path.straight_length_m ") +
                                                  format_double(c.straight_length_m) + ": "
                                            : std::string("chair.x_m, chair.y_m: ")) +
             "the chair's start (" + mm(chair.x) + ", " + mm(chair.y) +
             ") m overlaps the table (table.x_m, table.y_m); it must stand " +
             format_double(kChairFootprintM + 0.05) + " m clear of the table's top");
    }
    if (table_distance(robot.p(), table) < kPlatformRadiusM + 0.05) {
      refuse("robot.x_m, robot.y_m: the robot's start overlaps the table");
    }
    if ((robot.p() - chair.p()).norm() < kPlatformRadiusM + kChairFootprintM + 0.05) {
      refuse("robot.x_m, robot.y_m: the robot's start overlaps the chair (at least " +
             format_double(kPlatformRadiusM + kChairFootprintM + 0.05) + " m between them)");
    }
    for (const Obstacle& o : obstacles) {
      if (obstacle_distance(chair.p(), o) < kChairFootprintM ||
          obstacle_distance(robot.p(), o) < kRobotEnvelopeM || overlaps_table(o, table)) {
        refuse("obstacle.layout " + choice_name(kLayouts, c.layout) + ": an obstacle at (" +
               mm(o.centre.x()) + ", " + mm(o.centre.y()) +
               ") m overlaps the chair, the robot or the table");
      }
    }
    for (const double v : {chair.x, chair.y, robot.x, robot.y}) {
      if (std::abs(v) > 4.0) refuse("chair or robot start outside the room (+-4 m)");
    }
  }

  static std::vector<ArmSpec> arm_specs(const ChairPushConfig& c) {
    std::vector<ArmSpec> specs;
    for (int a = 0; a < 2; ++a) {
      ArmSpec arm{"armar", a == 0 ? "right_arm" : "left_arm",
                  a == 0 ? "right_wrist" : "left_wrist"};
      arm.servo_dofs = {{"platform_x", c.platform_stiffness, c.platform_damping},
                        {"platform_y", c.platform_stiffness, c.platform_damping},
                        {"platform_yaw", c.yaw_stiffness, c.yaw_damping},
                        {"hip_pitch", c.hip_stiffness, c.hip_damping},
                        {"hip_yaw", c.hip_stiffness, c.hip_damping}};
      specs.push_back(std::move(arm));
    }
    return specs;
  }

  static SceneSpec scene_spec(const ChairPushConfig& c, const Planar& table, const Planar& chair,
                              const std::vector<Obstacle>& obstacles,
                              const ChairGeometry& geometry) {
    SceneSpec spec;
    spec.world.step_s = c.world.physics_dt_s;
    spec.world.solver_iterations = c.world.solver_iterations;
    spec.ground_material.friction = 1.0;
    spec.robots.push_back({"armar",
                           "robots/armar3/armar3.urdf",
                           Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, kBaseZM)),
                           true,
                           {}});
    spec.sensors.push_back({"right_wrist", "armar", "right_hand"});
    spec.sensors.push_back({"left_wrist", "armar", "left_hand"});
    int leg = 0;
    for (const BoxPiece& piece : table_pieces(table)) {
      BodySpec b;
      b.name = piece.is_top ? "table_top" : "table_leg_" + std::to_string(++leg);
      b.size_m = piece.size;
      b.mass_kg = 0.0;
      b.X_WB = piece.X_W;
      spec.bodies.push_back(b);
    }
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      BodySpec b;
      b.name = "obstacle_" + std::to_string(i);
      b.size_m = Eigen::Vector3d(obstacles[i].size.x(), obstacles[i].size.y(), kObstacleHeightM);
      b.mass_kg = 0.0;
      b.X_WB =
          Planar{obstacles[i].centre.x(), obstacles[i].centre.y(), 0.0}.iso(0.5 * kObstacleHeightM);
      spec.bodies.push_back(b);
    }
    BodySpec chair_spec;
    chair_spec.name = "chair";
    chair_spec.shape = BodyShape::kMesh;
    chair_spec.mesh_parts = geometry.parts_B;
    chair_spec.mass_kg = c.chair_mass_kg;
    chair_spec.X_WB = chair.iso() * Eigen::Translation3d(geometry.com_C);
    // Bullet multiplies the two bodies' friction coefficients: the floor's is 1.
    chair_spec.material.friction = c.caster_friction;
    spec.bodies.push_back(chair_spec);
    return spec;
  }
};

}  // namespace

std::unique_ptr<Task> make_chair_push_task() { return std::make_unique<ChairPushTask>(); }

}  // namespace tandem
