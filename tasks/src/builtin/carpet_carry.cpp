// `carpet-carry`: two ARMAR-IIIs carry a soft carpet runner from a side table to a target table
// (report 2.1, carrying a carpet with two robots). The carpet is a btSoftBody patch with a light
// clamp bar anchored across each end; each robot stands beyond one end, grasps its bar with its
// right hand (a weld once the hand is at the bar), lifts, drives its holonomic platform (x, y,
// yaw) to the target table, lowers the carpet onto it and lets go.
//
// Each robot has its own controller (no central one): a discrete DMP of its platform pose (x, y,
// yaw, driven through the platform's joint servo) and one of its hand position in W (Cartesian
// impedance), both fitted from its own demonstration. The demonstrations follow the carpet's
// planned pose from the side table to the target; the second robot's demonstration holds its
// end `demo.distance_offset_m` closer to the first robot and `demo.height_offset_m` higher
// during the carry (back on the plan when the carpet is set down), so that uncoupled the carpet
// sags and tilts. Coupled, the robots pull their hands together through two virtual springs
// (P2 eq 10): one on the horizontal distance between the hands (rest at the carpet's length less
// `spring.slack_m`, the carpet held slightly taut), one on their height difference. Each robot
// computes its own spring terms from its own hand and the peer's last message (the peer channel)
// during lift, carry and the hold after it; as velocity coupling (P2 eq 7) they move an offset of
// its platform and hand from the DMPs' path, which relaxes back onto it (quickly while the carpet
// is lowered, so that it lands as planned). `ilc` also learns the coupling over epochs as a
// feed-forward on the epoch's phase (current-iteration ILC, P3 eq 10, the spring forces as its
// errors). Every epoch runs in a fresh world built before the loop; what was learned stays in the
// controllers. The carpet collides with the tables, the floor and the robots. Each robot's left
// arm is idle, held by a joint PD of its own.
//
// Metrics per epoch (`cycles`; the run's are the last epoch's): `placement_error_m` (the carpet's
// centre, the mean of its nodes, against the target in the horizontal plane, at the end of the
// epoch), `yaw_error_deg` (the direction from one end's nodes to the other's against the
// target's), `distance_error_rms_m` (horizontal hand distance against the springs' rest while
// they act: lift, carry and its hold), `height_diff_rms_m`, `min_clearance_m` (lowest carpet node
// above the floor while it is carried, from lifted until lowering begins), `peak_anchor_force_n`
// (the largest force either wrist reads from its carpet end over lift, carry and lowering,
// low-passed with a 20 ms time constant), `carpet_touched_floor` (a node came within `goal.floor_m`
// of the floor at any time), `grasped`. Run-level: `carpet_touched_floor` is 1 when it happened in
// any epoch.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/engine/triangle_mesh.hpp"
#include "tandem/primitives/discrete_dmp.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/primitives/ilc.hpp"
#include "tandem/tasks/armar3_start.hpp"
#include "tandem/tasks/assets.hpp"
#include "tandem/tasks/bullet_arms.hpp"
#include "tandem/tasks/epoch_worlds.hpp"
#include "tandem/tasks/param_binding.hpp"
#include "tandem/tasks/schema_pieces.hpp"
#include "tandem/tasks/task.hpp"

namespace tandem {

namespace {

enum class CarpetController { kUncoupled, kFeedback, kIlc };
enum class CarriedObject { kCarpet, kTable };
enum class Partner { kRobot, kHuman };

const ChoiceTable<CarpetController> kControllers{{"ilc", CarpetController::kIlc},
                                                 {"fb", CarpetController::kFeedback},
                                                 {"uncoupled", CarpetController::kUncoupled}};
const ChoiceTable<CarriedObject> kObjects{{"carpet", CarriedObject::kCarpet},
                                          {"table", CarriedObject::kTable}};
const ChoiceTable<Partner> kPartners{{"robot", Partner::kRobot}, {"human", Partner::kHuman}};

constexpr double kDegToRad = std::numbers::pi / 180.0;
// The clamp bar across each carpet end: along the carpet, across it (the carpet's width) and
// up [m]. The hand grasps its middle from above.
constexpr double kBarLengthM = 0.04;
constexpr double kBarHeightM = 0.02;
// The carpet's nodes start this far above the table top (its collision margin is 5 mm).
constexpr double kCarpetLiftM = 0.006;
// The robots' bases float this far above the floor: the platform's joints carry it, its wheels
// are not modelled (no floor friction on the 100 kg platform).
constexpr double kBaseZM = 0.01;
// ARMAR-III's platform radius [m] (robots/armar3/armar3.urdf) and its platform joints' range.
constexpr double kPlatformRadiusM = 0.35;
constexpr double kPlatformLimitM = 5.0;
// The tables are this much wider than the carpet [m].
constexpr double kTableMarginM = 0.6;
// Time constant of the low-pass on the wrist force behind `peak_anchor_force_n` [s].
constexpr double kForceFilterS = 0.02;
// object=table: the carried table's mesh (a 1.2 x 0.8 m top, 0.76 m high, its origin on the floor
// below its centre) and how far inside the top's short ends the hands grasp it [m].
constexpr const char* kTableMesh = "meshes/table.obj";
constexpr double kTableGraspInsetM = 0.05;
// partner=human: the radius of the person's hand body [m].
constexpr double kHumanHandRadiusM = 0.025;

struct CarpetCarryConfig {
  WorldConfig world;
  int epochs = 0;
  CarriedObject object = CarriedObject::kCarpet;
  Partner partner = Partner::kRobot;
  double table_mass_kg = 0.0;
  double human_delay_s = 0.0;
  double human_duration_s = 0.0;
  double human_tremor_m = 0.0;
  double human_tremor_hz = 0.0;
  double human_stiffness_n_per_m = 0.0;
  double human_damping_ns_per_m = 0.0;
  double human_hand_mass_kg = 0.0;
  double admittance_gain_m_per_n = 0.0;
  double admittance_learning_gain = 0.0;
  double length_m = 0.0;
  double width_m = 0.0;
  double mass_kg = 0.0;
  double node_spacing_m = 0.0;
  double carpet_stiffness = 0.0;
  double carpet_bending = 0.0;
  double carpet_friction = 0.0;
  double carpet_damping = 0.0;
  double bar_mass_kg = 0.0;
  double table_height_m = 0.0;
  double target_x_m = 0.0;
  double target_y_m = 0.0;
  double target_yaw_deg = 0.0;
  double reach_m = 0.0;
  double reach_s = 0.0;
  double close_s = 0.0;
  double hold_s = 0.0;
  double lift_s = 0.0;
  double carry_s = 0.0;
  double lower_s = 0.0;
  double rest_s = 0.0;
  double clearance_m = 0.0;
  double grasp_height_m = 0.0;
  double grasp_tolerance_m = 0.0;
  double lift_m = 0.0;
  double slack_m = 0.0;
  double distance_offset_m = 0.0;
  double height_offset_m = 0.0;
  int kernels = 0;
  double distance_spring_n_per_m = 0.0;
  double height_spring_n_per_m = 0.0;
  double coupling_gain_m_per_n = 0.0;
  double relax_s = 0.0;
  double return_s = 0.0;
  bool predict_peer = true;
  int ilc_samples = 0;
  double ilc_q = 0.0;
  double ilc_learning_gain = 0.0;
  int ilc_delay = 0;
  ImpedanceConfig impedance;
  double platform_stiffness_n_per_m = 0.0;
  double platform_damping_ns_per_m = 0.0;
  double yaw_stiffness_nm_per_rad = 0.0;
  double yaw_damping_nms_per_rad = 0.0;
  double idle_stiffness_nm_per_rad = 0.0;
  double idle_damping_nms_per_rad = 0.0;
  PeerChannelParams channel;
  double goal_placement_m = 0.0;
  double goal_yaw_deg = 0.0;
  double goal_floor_m = 0.0;
  double goal_distance_rms_m = 0.0;
  double goal_human_placement_m = 0.0;
  double goal_tilt_deg = 0.0;
};

ParamBinding<CarpetCarryConfig> make_binding() {
  using C = CarpetCarryConfig;
  const auto positive = ParamRange::positive();
  const ParamRange seconds{0.0, 60.0, true, false};
  ParamBinding<C> b;
  // 6 solver iterations: two robots' joint-limit rows dominate the step; placement, distance and
  // clearance agree with 10 iterations to a few tenths of a millimetre.
  b.include(&C::world, world_binding(WorldConfig{1e-3, 6, 500.0}, true));
  b.integer("epochs", &C::epochs, 6, ParamRange::closed(1, 100),
            "episodes, the world rebuilt for each; ILC learns from one to the next");
  b.choice("object", &C::object, kObjects, CarriedObject::kCarpet,
           "what is carried: the soft carpet runner between two tables, or a rigid table "
           "(meshes/table.obj) set down at the target pose on the floor (the report's scenario 2)");
  b.choice("partner", &C::partner, kPartners, Partner::kRobot,
           "who holds the other end: a second ARMAR-III (peer messages, virtual springs), or a "
           "simulated person (no messages: the robot couples from its wrist F/T by admittance)");
  b.real("table.mass_kg", &C::table_mass_kg, 15.0, ParamRange::closed(1.0, 40.0), "kg",
         "object=table: the carried table's mass (centre of mass at its mesh's centroid)");
  b.real("human.delay_s", &C::human_delay_s, 0.3, ParamRange::closed(0.0, 5.0), "s",
         "partner=human: the person's path starts this much after the robot's plan (lift, carry "
         "and set-down all shifted; the robot is not told)");
  b.real("human.duration_s", &C::human_duration_s, 3.6, seconds, "s",
         "partner=human: the person carries in this long (minimum jerk), the robot's plan in "
         "phase.carry_s");
  b.real("human.tremor_m", &C::human_tremor_m, 0.002, ParamRange::closed(0.0, 0.05), "m",
         "partner=human: rms tremor of the person's intended hand path per axis (three sines "
         "near human.tremor_hz, seeded by the run's seed, new each epoch)");
  b.real("human.tremor_hz", &C::human_tremor_hz, 9.0, ParamRange::closed(0.5, 30.0), "Hz",
         "partner=human: the tremor's centre frequency (its sines at 0.8 to 1.2 times it)");
  b.real("human.stiffness_n_per_m", &C::human_stiffness_n_per_m, 800.0, positive, "N/m",
         "partner=human: stiffness of the person's arm about its intended path");
  b.real("human.damping_ns_per_m", &C::human_damping_ns_per_m, 80.0, positive, "N s/m",
         "partner=human: damping of the person's arm");
  b.real("human.hand_mass_kg", &C::human_hand_mass_kg, 0.5, ParamRange::closed(0.05, 5.0), "kg",
         "partner=human: mass of the person's hand body, welded to its end of the object");
  b.real("admittance.gain_m_per_n", &C::admittance_gain_m_per_n, 0.05,
         ParamRange::closed(0.0, 10.0), "m/N",
         "partner=human: velocity coupling C = gain F on the interaction force the wrist reads "
         "(its reading less the load the plan expects), on the robot's platform and hand");
  b.real("admittance.learning_gain_m_per_n", &C::admittance_learning_gain, 0.03,
         ParamRange::closed(0.0, 10.0), "m/N",
         "partner=human: ILC learning gain L on the interaction force (P3 eq 9)");
  b.real("carpet.length_m", &C::length_m, 1.6, ParamRange::closed(0.6, 8.0), "m",
         "carpet runner length between its end bars (refused when the robots cannot hold it)");
  b.real("carpet.width_m", &C::width_m, 0.35, ParamRange::closed(0.1, 1.0), "m", "carpet width");
  b.real("carpet.mass_kg", &C::mass_kg, 1.2, ParamRange::closed(0.05, 8.0), "kg",
         "carpet mass, spread evenly over its nodes");
  b.real("carpet.node_spacing_m", &C::node_spacing_m, 0.1, ParamRange::closed(0.02, 0.5), "m",
         "distance between the soft body's nodes (at most, along length and width)");
  b.real("carpet.stiffness", &C::carpet_stiffness, 0.9, {0.0, 1.0, true, false}, "",
         "Bullet's linear stiffness kLST of the carpet's links");
  b.real("carpet.bending", &C::carpet_bending, 0.2, {0.0, 1.0, true, false}, "",
         "kLST of the carpet's bending links");
  b.real("carpet.friction", &C::carpet_friction, 0.6, ParamRange::closed(0.0, 2.0), "",
         "carpet friction (Bullet's kDF)");
  b.real("carpet.damping", &C::carpet_damping, 0.01, {0.0, 1.0, false, true}, "",
         "carpet velocity damping per step (Bullet's kDP)");
  b.real("carpet.bar_mass_kg", &C::bar_mass_kg, 0.2, ParamRange::closed(0.01, 5.0), "kg",
         "mass of each clamp bar across a carpet end (0.04 x width x 0.02 m)");
  b.real("table.height_m", &C::table_height_m, 0.75, ParamRange::closed(0.4, 1.0), "m",
         "object=carpet: height of the side table and of the target table");
  b.real("target.x_m", &C::target_x_m, 0.3, ParamRange::closed(-10.0, 10.0), "m",
         "the object's centre at its target (carpet: on the target table; table: on the floor), "
         "from its start, along x of W");
  b.real("target.y_m", &C::target_y_m, 1.5, ParamRange::closed(-10.0, 10.0), "m",
         "same along y of W");
  b.real("target.yaw_deg", &C::target_yaw_deg, -15.0, ParamRange::closed(-180.0, 180.0), "deg",
         "the object's heading at its target, from its heading at the start");
  b.real("robot.reach_m", &C::reach_m, 0.45, ParamRange::closed(0.2, 0.8), "m",
         "each platform's centre stands this far beyond its carpet end, along the carpet");
  b.real("phase.reach_s", &C::reach_s, 1.2, seconds, "s",
         "demonstration: hands from their start to above their bars");
  b.real("phase.close_s", &C::close_s, 0.6, seconds, "s",
         "demonstration: hands down onto the bars");
  b.real("phase.hold_s", &C::hold_s, 0.4, seconds, "s",
         "demonstration: hands still (on the bars: the grasp; after the carry: settling)");
  b.real("phase.lift_s", &C::lift_s, 1.2, seconds, "s", "demonstration: lift the carpet");
  b.real("phase.carry_s", &C::carry_s, 4.0, seconds, "s",
         "demonstration: the platforms drive the carpet to the target table");
  b.real("phase.lower_s", &C::lower_s, 1.4, seconds, "s",
         "demonstration: lower the carpet onto the target table");
  b.real("phase.rest_s", &C::rest_s, 0.6, seconds, "s",
         "after the demonstration: the bars are released and the carpet rests");
  b.real("grasp.clearance_m", &C::clearance_m, 0.06, ParamRange::closed(0.0, 0.3), "m",
         "hands approach this far above their grasp points before closing in");
  b.real("grasp.height_m", &C::grasp_height_m, 0.03, ParamRange::closed(0.0, 0.1), "m",
         "the TCP grasps this far above the bar's top (the hand's bottom is 1 cm below the TCP)");
  b.real("grasp.tolerance_m", &C::grasp_tolerance_m, 0.03, positive, "m",
         "a hand grasps its bar once its TCP is this close to its grasp point");
  b.real("demo.lift_m", &C::lift_m, 0.3, ParamRange::closed(0.05, 0.6), "m",
         "the demonstrations lift the carpet ends this much above the table");
  b.real("spring.slack_m", &C::slack_m, 0.03, ParamRange::closed(0.0, 0.5), "m",
         "lifted, the hands are this much closer than the carpet's length (and the distance "
         "spring's rest): the carpet hangs slightly taut");
  b.real("demo.distance_offset_m", &C::distance_offset_m, 0.12, ParamRange::closed(-0.3, 0.3), "m",
         "the second robot's demonstration holds its end this much closer to the first during "
         "the carry (on the plan again when the carpet is set down)");
  b.real("demo.height_offset_m", &C::height_offset_m, 0.08, ParamRange::closed(-0.2, 0.2), "m",
         "and this much higher");
  b.integer("dmp.kernels", &C::kernels, 120, ParamRange::closed(2, 600),
            "Gaussian kernels per DMP DOF (platform and hand)");
  b.real("spring.distance_n_per_m", &C::distance_spring_n_per_m, 400.0, positive, "N/m",
         "virtual spring on the horizontal distance between the hands (P2 eq 10)");
  b.real("spring.height_n_per_m", &C::height_spring_n_per_m, 400.0, positive, "N/m",
         "virtual spring on the height difference of the hands (rest 0)");
  b.real("coupling.gain_m_per_n", &C::coupling_gain_m_per_n, 0.05, ParamRange::closed(0.0, 10.0),
         "m/N", "velocity coupling C = gain F_spring on each robot's platform and hand");
  b.real("coupling.relax_s", &C::relax_s, 1.0, positive, "s",
         "the coupling's offset relaxes back onto the DMPs' path with this time constant while "
         "the springs act");
  b.real("coupling.return_s", &C::return_s, 0.2, positive, "s",
         "and with this one while the carpet is lowered (the springs off), so that it lands as "
         "planned");
  b.flag("coupling.predict", &C::predict_peer, true,
         "extrapolate the peer's hand over the message's age with the velocity it sent");
  b.integer("ilc.samples", &C::ilc_samples, 100, ParamRange::closed(2, 100000),
            "ILC grid points over the epoch (P3 eq 9-10)");
  b.real("ilc.q", &C::ilc_q, 0.99, {0.0, 1.0, true, false}, "", "ILC robustness filter Q");
  b.real("ilc.learning_gain_m_per_n", &C::ilc_learning_gain, 0.03, ParamRange::closed(0.0, 10.0),
         "m/N", "ILC learning gain L on the spring forces (P3 eq 9)");
  b.integer("ilc.delay_samples", &C::ilc_delay, 2, ParamRange::closed(0, 100),
            "ILC lead d in grid points of the error used for learning");
  b.include(&C::impedance, impedance_binding("impedance", {1000.0, 1000.0, 100.0, 80.0, 2.0, 5.0}));
  b.real("platform.stiffness_n_per_m", &C::platform_stiffness_n_per_m, 40000.0, positive, "N/m",
         "platform x and y servo stiffness");
  b.real("platform.damping_ns_per_m", &C::platform_damping_ns_per_m, 4000.0, positive, "N s/m",
         "platform x and y servo damping");
  b.real("platform.yaw_stiffness_nm_per_rad", &C::yaw_stiffness_nm_per_rad, 8000.0, positive,
         "N m/rad", "platform yaw servo stiffness");
  b.real("platform.yaw_damping_nms_per_rad", &C::yaw_damping_nms_per_rad, 800.0, positive,
         "N m s/rad", "platform yaw servo damping");
  b.real("idle_arm.stiffness_nm_per_rad", &C::idle_stiffness_nm_per_rad, 50.0, positive, "N m/rad",
         "joint stiffness holding each robot's idle left arm (gravity compensated)");
  b.real("idle_arm.damping_nms_per_rad", &C::idle_damping_nms_per_rad, 1.0, positive, "N m s/rad",
         "joint damping of the idle arms (low: ARMAR-III's light wrist)");
  b.include(&C::channel, channel_binding());
  b.real("goal.placement_m", &C::goal_placement_m, 0.03, positive, "m",
         "goal: the carpet's centre ends at most this far from its target");
  b.real("goal.yaw_deg", &C::goal_yaw_deg, 3.0, positive, "deg",
         "goal: the carpet's heading ends at most this far from the target's");
  b.real("goal.floor_m", &C::goal_floor_m, 0.02, positive, "m",
         "the carpet touched the floor when a node came this close to it (goal: never)");
  b.real("goal.distance_rms_m", &C::goal_distance_rms_m, 0.05, positive, "m",
         "goal: the hands' distance stays this close (rms) to the springs' rest while carrying");
  b.real("goal.human_placement_m", &C::goal_human_placement_m, 0.05, positive, "m",
         "goal with partner=human: the object's centre ends at most this far from its target");
  b.real("goal.tilt_deg", &C::goal_tilt_deg, 3.0, positive, "deg",
         "goal with object=table: the table ends standing, tilted at most this much");
  return b;
}

double minimum_jerk_blend(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

// The timeline of the demonstrations and of an epoch [s from its start]; with partner=human also
// the person's own (delayed by `human.delay_s`, carrying in `human.duration_s`).
struct Timeline {
  double closed_s = 0.0;   // hands on the bars
  double lift_at_s = 0.0;  // lift begins (the springs on)
  double lifted_s = 0.0;   // carry begins
  double carried_s = 0.0;  // carry done
  double settled_s = 0.0;  // hold after the carry done (the springs off), lowering begins
  double lowered_s = 0.0;  // carpet set down: released
  double end_s = 0.0;

  Timeline(const CarpetCarryConfig& c, double delay_s, double carry_s) {
    closed_s = delay_s + c.reach_s + c.close_s;
    lift_at_s = closed_s + c.hold_s;
    lifted_s = lift_at_s + c.lift_s;
    carried_s = lifted_s + carry_s;
    settled_s = carried_s + c.hold_s;
    lowered_s = settled_s + c.lower_s;
    end_s = lowered_s + c.rest_s;
  }
  // How far the carried part is on: 0 before the lift, 1 from lifted to settled, back to 0 when
  // lowered (minimum jerk in between).
  double lifted_fraction(double t_s) const {
    if (t_s <= lift_at_s || t_s >= lowered_s) return 0.0;
    if (t_s < lifted_s) return minimum_jerk_blend((t_s - lift_at_s) / (lifted_s - lift_at_s));
    if (t_s <= settled_s) return 1.0;
    return 1.0 - minimum_jerk_blend((t_s - settled_s) / (lowered_s - settled_s));
  }
  // How much of its load an end carries by the plan: the carpet comes off the table and lies
  // down on it node by node (the lifted fraction); the rigid table's weight is on the hands from
  // the first fifth of the lift until it is set down.
  double load_fraction(double t_s, bool rigid) const {
    if (!rigid) return lifted_fraction(t_s);
    if (t_s <= lift_at_s || t_s >= lowered_s) return 0.0;
    return std::min(1.0, (t_s - lift_at_s) / (0.2 * (lifted_s - lift_at_s)));
  }
  // How far the carry is on, 0 to 1.
  double carry_fraction(double t_s) const {
    if (t_s <= lifted_s) return 0.0;
    if (t_s >= carried_s) return 1.0;
    return minimum_jerk_blend((t_s - lifted_s) / (carried_s - lifted_s));
  }
  // The springs act from the lift to the end of the hold after the carry.
  bool coupled(double t_s) const { return t_s >= lift_at_s && t_s < settled_s; }
};

// A pose in the horizontal plane. The carpet's frame K has its origin at the carpet's centre on
// the table top, x along its length, z up.
struct PlanarPose {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
  Eigen::Vector2d apply(const Eigen::Vector2d& p) const {
    const double c = std::cos(yaw_rad);
    const double s = std::sin(yaw_rad);
    return {x_m + c * p.x() - s * p.y(), y_m + s * p.x() + c * p.y()};
  }
};

// Where the carried object's ends are held, in its frame K (origin at its centre on the plane it
// lies on, x along its length, z up): the grasp points at x = +-end_x_m, grasp_z_m above the
// plane, which lies plane_z_m above the floor. The carpet's ends are its clamp bars on the
// tables; the table's, its top kTableGraspInsetM inside its short ends.
struct ObjectEnds {
  double end_x_m = 0.0;
  double grasp_z_m = 0.0;
  double plane_z_m = 0.0;
  double slack_m = 0.0;  // lifted, the hands are this much closer than 2 end_x_m
};

// What the task knows of the object's plan, shared by both robots' demonstrations (and the
// person's intended path, on its own timeline).
struct CarpetPlan {
  Timeline timeline;
  Timeline human;
  double table_top_z_m = 0.0;
  PlanarPose start;
  PlanarPose target;
  double end_x_m = 0.0;
  double grasp_z_m = 0.0;
  // The nominal horizontal distance of the hands at t (the distance spring's rest).
  double length_m = 0.0;
  double slack_m = 0.0;

  CarpetPlan(const CarpetCarryConfig& c, const ObjectEnds& ends)
      : timeline(c, 0.0, c.carry_s),
        human(c, c.human_delay_s, c.human_duration_s),
        table_top_z_m(ends.plane_z_m),
        target{c.target_x_m, c.target_y_m, c.target_yaw_deg * kDegToRad},
        end_x_m(ends.end_x_m),
        grasp_z_m(ends.grasp_z_m),
        length_m(2.0 * ends.end_x_m),
        slack_m(ends.slack_m) {
    // The epoch lasts until the person's end rests too.
    if (c.partner == Partner::kHuman) timeline.end_s = std::max(timeline.end_s, human.end_s);
  }

  PlanarPose carpet_at(double t_s) const { return carpet_at(t_s, timeline); }
  PlanarPose carpet_at(double t_s, const Timeline& tl) const {
    const double s = tl.carry_fraction(t_s);
    return {start.x_m + s * (target.x_m - start.x_m), start.y_m + s * (target.y_m - start.y_m),
            start.yaw_rad + s * (target.yaw_rad - start.yaw_rad)};
  }
  double rest_distance_m(double t_s) const {
    return length_m - slack_m * timeline.lifted_fraction(t_s);
  }
};

// One robot's place in the carpet's frame: which end (side -1 at -x, +1 at +x), its platform's
// pose in K, its TCP's start position in its platform frame P and its grasp point in K.
struct RobotLayout {
  double side = -1.0;
  PlanarPose platform_K;
  Eigen::Vector3d p_PTcp0 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_PTcp0 = Eigen::Matrix3d::Identity();
  Eigen::Vector3d grasp_K = Eigen::Vector3d::Zero();
};

RobotLayout layout_robot(const CarpetCarryConfig& c, const CarpetPlan& plan, double side,
                         const Eigen::Isometry3d& X_PTcp0) {
  RobotLayout r;
  r.side = side;
  r.p_PTcp0 = X_PTcp0.translation();
  r.R_PTcp0 = X_PTcp0.linear();
  r.grasp_K = Eigen::Vector3d(side * plan.end_x_m, 0.0, plan.grasp_z_m);
  // Facing the carpet: the robot at -x looks along +x.
  r.platform_K.yaw_rad = side < 0.0 ? 0.0 : std::numbers::pi;
  // The grasp point sits `robot.reach_m` ahead of the platform's centre and level with the TCP's
  // start (across), so that the hand reaches straight forward.
  const PlanarPose facing{0.0, 0.0, r.platform_K.yaw_rad};
  const Eigen::Vector2d offset_K = facing.apply(Eigen::Vector2d(c.reach_m, r.p_PTcp0.y()));
  r.platform_K.x_m = r.grasp_K.x() - offset_K.x();
  r.platform_K.y_m = r.grasp_K.y() - offset_K.y();
  return r;
}

// An end's grasp point in K lifted: up `demo.lift_m` and in by half the slack.
Eigen::Vector3d lifted_grasp_K(const CarpetCarryConfig& c, const CarpetPlan& plan,
                               const Eigen::Vector3d& grasp_K, double side) {
  return grasp_K + Eigen::Vector3d(-side * 0.5 * plan.slack_m, 0.0, c.lift_m);
}

// A robot's demonstration sampled every dt_s from 0 to lowered_s: the platform's x, y, yaw and
// the hand's position in W. With `deviates`, the second robot's deviation (distance and height,
// on while the carpet is carried).
struct Demonstration {
  Eigen::MatrixXd platform;  // T x 3: x, y [m], yaw [rad] (joint values)
  Eigen::MatrixXd hand;      // T x 3 in W
};

Demonstration demonstrate(const CarpetCarryConfig& c, const CarpetPlan& plan, const RobotLayout& r,
                          bool deviates, double dt_s) {
  const Timeline& tl = plan.timeline;
  // The hand's path in K, without the deviation.
  struct Via {
    double t_s;
    Eigen::Vector3d p_K;
  };
  const Eigen::Vector2d tcp0_K = r.platform_K.apply(r.p_PTcp0.head<2>());
  const Eigen::Vector3d start_K(tcp0_K.x(), tcp0_K.y(),
                                r.p_PTcp0.z() + kBaseZM - plan.table_top_z_m);
  const Eigen::Vector3d above = r.grasp_K + Eigen::Vector3d(0.0, 0.0, c.clearance_m);
  const Eigen::Vector3d lifted = lifted_grasp_K(c, plan, r.grasp_K, r.side);
  const Via via[] = {{0.0, start_K},           {c.reach_s, above},
                     {tl.closed_s, r.grasp_K}, {tl.lift_at_s, r.grasp_K},
                     {tl.lifted_s, lifted},    {tl.settled_s, lifted},
                     {tl.lowered_s, r.grasp_K}};
  const int samples = static_cast<int>(std::lround(tl.lowered_s / dt_s)) + 1;
  Demonstration demo{Eigen::MatrixXd(samples, 3), Eigen::MatrixXd(samples, 3)};
  std::size_t segment = 1;
  for (int i = 0; i < samples; ++i) {
    const double t = std::min(i * dt_s, tl.lowered_s);
    while (segment + 1 < std::size(via) && t > via[segment].t_s) ++segment;
    const Via& a = via[segment - 1];
    const Via& b = via[segment];
    const double span = b.t_s - a.t_s;
    const double blend = span > 0.0 ? minimum_jerk_blend((t - a.t_s) / span) : 1.0;
    Eigen::Vector3d hand_K = a.p_K + blend * (b.p_K - a.p_K);
    const PlanarPose& platform_K = r.platform_K;
    if (deviates) {
      // The hand towards the other end (along -side; the arm reaches in, the platform keeps its
      // place) and up, on while the carpet is carried.
      const double f = tl.lifted_fraction(t);
      hand_K.x() -= r.side * f * c.distance_offset_m;
      hand_K.z() += f * c.height_offset_m;
    }
    const PlanarPose carpet = plan.carpet_at(t);
    const Eigen::Vector2d hand_W = carpet.apply(hand_K.head<2>());
    const Eigen::Vector2d platform_W =
        carpet.apply(Eigen::Vector2d(platform_K.x_m, platform_K.y_m));
    demo.hand.row(i) << hand_W.x(), hand_W.y(), plan.table_top_z_m + hand_K.z();
    demo.platform.row(i) << platform_W.x(), platform_W.y(), carpet.yaw_rad + platform_K.yaw_rad;
  }
  return demo;
}

// One robot's controller: a DMP of its platform (x, y, yaw; the platform's joint servo follows
// it) and a DMP of its right hand's position in W at its start orientation turned with the
// platform (Cartesian impedance). Coupled, during lift, carry and its hold, two virtual springs
// to the peer's hand (P2 eq 10) give velocity coupling along the hand-to-hand direction and in
// height; it moves an offset of the hand and (horizontally) the platform from the DMPs' path,
// which relaxes back onto it. `ilc` adds what it learned on the epoch's phase (P3 eq 10, the
// spring forces as the errors).
//
// With partner=human there is no peer: the robot couples from its wrist F/T alone, by admittance
// (P2 eq 7 with a force instead of a spring's): the interaction force, what its wrist reads less
// what the plan expects it to carry (its share of the load, lifted, and for the carpet the
// tension of its planned sag along the carpet towards the other end), moves the same offset, in
// x, y and z of W, from the lift until the object is set down; `ilc` learns it over epochs on the
// epoch's phase.
struct HandLoad {
  double side = -1.0;      // which end the robot holds
  double weight_n = 0.0;   // its share of the object's weight [N]
  double tension_n = 0.0;  // the carpet's planned horizontal tension [N]; 0 for the table
};

class CarpetRobotController final : public ArmController {
 public:
  CarpetRobotController(const CarpetCarryConfig& c, const CarpetPlan& plan, CarpetController kind,
                        DiscreteDmp platform, DiscreteDmp hand, const Eigen::Matrix3d& R_PTcp0,
                        const HandLoad& load, double dt_s)
      : c_(c),
        plan_(plan),
        kind_(kind),
        human_(c.partner == Partner::kHuman),
        load_(load),
        dt_s_(dt_s),
        platform_(std::move(platform)),
        hand_(std::move(hand)),
        platform_state_(platform_.initial_state()),
        hand_state_(hand_.initial_state()),
        platform_workspace_(platform_.make_workspace()),
        hand_workspace_(hand_.make_workspace()),
        no_coupling_(Eigen::VectorXd::Zero(3)),
        error_(Eigen::VectorXd::Zero(human_ ? 3 : 2)),
        coupling_(Eigen::VectorXd::Zero(human_ ? 3 : 2)),
        R_PTcp0_(R_PTcp0),
        ilc_(human_ ? 3 : 2, ilc_params(c)) {}

  static IlcParams ilc_params(const CarpetCarryConfig& c) {
    const bool human = c.partner == Partner::kHuman;
    IlcParams p;
    p.samples = c.ilc_samples;
    p.q = c.ilc_q;
    p.learning_gain = human ? c.admittance_learning_gain : c.ilc_learning_gain;
    p.feedback_gain = human ? c.admittance_gain_m_per_n : c.coupling_gain_m_per_n;
    p.delay_samples = c.ilc_delay;
    return p;
  }

  // The force the wrist should read at t with a partner on the plan (what the tool exerts on the
  // object, in W): its weight share up and the carpet's tension away from the other end, both as
  // far as the object is lifted.
  Eigen::Vector3d expected_F_env_W(double t_s) const {
    const double f = plan_.timeline.load_fraction(t_s, c_.object == CarriedObject::kTable);
    const double yaw = plan_.carpet_at(t_s).yaw_rad;
    // Towards the other end: along -side of K.
    const Eigen::Vector2d toward(-load_.side * std::cos(yaw), -load_.side * std::sin(yaw));
    return {-f * load_.tension_n * toward.x(), -f * load_.tension_n * toward.y(),
            f * load_.weight_n};
  }

  // A new epoch: both DMPs from their starts; the learned feed-forward stays.
  void begin_epoch() {
    for (auto [dmp, state] : {std::pair{&platform_, &platform_state_}, {&hand_, &hand_state_}}) {
      state->y = dmp->start();
      state->z.setZero();
      state->x = 1.0;
    }
    error_.setZero();
    coupling_.setZero();
    offset_W_.setZero();
    offset_rate_W_.setZero();
  }
  void end_epoch() {
    if (kind_ == CarpetController::kIlc) ilc_.finish_trial();
  }

  void step(const ArmObservation& o, const PeerMessage* peer, ArmCommand& command) override {
    tcp_W_ = o.X_WTcp.translation();
    F_env_W_ = o.F_env_W.head<3>();
    const double t_s = static_cast<double>(o.window_tick) * dt_s_;
    const double epoch_start_s = o.time_s - t_s;
    error_.setZero();
    interaction_W_.setZero();
    Eigen::Vector2d toward_peer = Eigen::Vector2d::Zero();
    // A message sent before this epoch began comes from the previous epoch's world.
    const bool heard = peer != nullptr && peer->sent_time_s >= epoch_start_s - 1e-9;
    if (human_) {
      if (t_s >= plan_.timeline.lift_at_s && t_s < plan_.timeline.lowered_s) {
        // What the partner pushes the hand with beyond the plan's load.
        interaction_W_ = expected_F_env_W(t_s) - F_env_W_;
        if (kind_ != CarpetController::kUncoupled) error_ = interaction_W_;
      }
    } else if (heard) {
      const double age_s = c_.predict_peer ? o.time_s - peer->sent_time_s : 0.0;
      const Eigen::Vector3d peer_W = peer->p_WC_W + age_s * peer->v_WC_W;
      const Eigen::Vector2d delta = (peer_W - tcp_W_).head<2>();
      const double distance_m = delta.norm();
      if (distance_m > 1e-6) toward_peer = delta / distance_m;
      if (kind_ != CarpetController::kUncoupled && plan_.timeline.coupled(t_s)) {
        // Stretched beyond the rest the spring pulls towards the peer; too close it pushes.
        error_[0] = c_.distance_spring_n_per_m * (distance_m - plan_.rest_distance_m(t_s));
        error_[1] = c_.height_spring_n_per_m * (peer_W.z() - tcp_W_.z());
      }
    }
    coupling_.setZero();
    if (kind_ == CarpetController::kIlc) {
      // u = gain e + s(phase): the feedback of `fb` plus what was learned (P3 eq 10).
      ilc_.step(o.window_phase, error_, coupling_);
    } else if (kind_ == CarpetController::kFeedback) {
      coupling_ = c_.coupling_gain_m_per_n * error_;
    }
    // The velocity coupling C along the hand-to-hand direction and in height (P2 eq 7, scaled
    // by the DMPs' tau as their velocities are) moves an offset of the robot, platform and hand
    // alike, which relaxes back onto the DMPs' path: slowly (`coupling.relax_s`) while the springs
    // act, quickly (`coupling.return_s`) while the carpet is lowered, so that it lands as planned.
    const Eigen::Vector3d c_W = human_
                                    ? Eigen::Vector3d(coupling_[0], coupling_[1], coupling_[2])
                                    : Eigen::Vector3d(coupling_[0] * toward_peer.x(),
                                                      coupling_[0] * toward_peer.y(), coupling_[1]);
    // With a person the robot yields to it until the object is set down.
    const bool yielding = human_ ? t_s >= plan_.timeline.lift_at_s && t_s < plan_.timeline.lowered_s
                                 : plan_.timeline.coupled(t_s);
    const double relax_s = yielding ? c_.relax_s : c_.return_s;
    offset_rate_W_ = c_W / hand_.tau_s() - offset_W_ / relax_s;
    offset_W_ += dt_s_ * offset_rate_W_;
    platform_.step(platform_state_, dt_s_, platform_workspace_, no_coupling_, no_coupling_);
    hand_.step(hand_state_, dt_s_, hand_workspace_, no_coupling_, no_coupling_);

    command.mode = CommandMode::kImpedance;
    command.X_WT.linear() =
        Eigen::AngleAxisd(platform_state_.y[2], Eigen::Vector3d::UnitZ()).toRotationMatrix() *
        R_PTcp0_;
    command.X_WT.translation() = hand_state_.y + offset_W_;
    command.servo_q = platform_state_.y;
    command.servo_q.head<2>() += offset_W_.head<2>();
    command.servo_qdot = platform_state_.z / platform_.tau_s();
    command.servo_qdot.head<2>() += offset_rate_W_.head<2>();
    // The arm's twist is its chain's own, relative to the torso that the platform carries: the
    // hand's velocity in W less what the platform's motion gives it; the hand keeps its
    // orientation relative to the platform.
    const Eigen::Vector3d v_WHand = hand_state_.z / hand_.tau_s() + offset_rate_W_;
    command.V_WT_W.head<3>() = v_WHand - platform_velocity_W(command.X_WT.translation());
    command.V_WT_W.tail<3>().setZero();
    // The table is heavy: the hand carries its planned share of its weight as a feed-forward, as
    // far as the plan has lifted it (the impedance would sag `weight / stiffness` otherwise; held
    // at full weight while lowering, it lifts the table off the floor as it lands).
    command.F_ff_W.setZero();
    if (c_.object == CarriedObject::kTable)
      command.F_ff_W.z() = plan_.timeline.lifted_fraction(t_s) * load_.weight_n;
    c_.impedance.apply(command);
  }

  // The velocity in W of a point p_W carried by the platform at its commanded motion.
  Eigen::Vector3d platform_velocity_W(const Eigen::Vector3d& p_W) const {
    const double tau_s = platform_.tau_s();
    const Eigen::Vector3d v(platform_state_.z[0] / tau_s + offset_rate_W_.x(),
                            platform_state_.z[1] / tau_s + offset_rate_W_.y(), 0.0);
    const double yaw_rate = platform_state_.z[2] / tau_s;
    const Eigen::Vector3d r(p_W.x() - platform_state_.y[0] - offset_W_.x(),
                            p_W.y() - platform_state_.y[1] - offset_W_.y(), 0.0);
    return v + Eigen::Vector3d(-yaw_rate * r.y(), yaw_rate * r.x(), 0.0);
  }

  const Eigen::Vector3d& tcp_W() const { return tcp_W_; }
  const Eigen::Vector3d& F_env_W() const { return F_env_W_; }
  // The commanded hand position in W and platform pose (x, y, yaw): the DMPs' path plus the
  // coupling's offset.
  Eigen::Vector3d desired_hand_W() const { return hand_state_.y + offset_W_; }
  Eigen::Vector3d desired_platform() const {
    return {platform_state_.y[0] + offset_W_.x(), platform_state_.y[1] + offset_W_.y(),
            platform_state_.y[2]};
  }
  // This tick's spring forces (distance, height) [N], or with partner=human the interaction
  // force it couples on (x, y, z in W; zero when uncoupled).
  const Eigen::VectorXd& spring_force_n() const { return error_; }
  // partner=human: the wrist's reading less the plan's load, in W [N] (zero before the lift and
  // once lowered).
  const Eigen::Vector3d& interaction_W() const { return interaction_W_; }

 private:
  const CarpetCarryConfig& c_;
  const CarpetPlan& plan_;
  CarpetController kind_;
  bool human_;
  HandLoad load_;
  double dt_s_;
  DiscreteDmp platform_;
  DiscreteDmp hand_;
  DiscreteDmpState platform_state_;
  DiscreteDmpState hand_state_;
  DiscreteDmpWorkspace platform_workspace_;
  DiscreteDmpWorkspace hand_workspace_;
  Eigen::VectorXd no_coupling_;
  Eigen::Vector3d offset_W_ = Eigen::Vector3d::Zero();       // the coupling's offset [m]
  Eigen::Vector3d offset_rate_W_ = Eigen::Vector3d::Zero();  // [m/s]
  Eigen::VectorXd error_;
  Eigen::VectorXd coupling_;
  Eigen::Matrix3d R_PTcp0_;
  Ilc ilc_;
  Eigen::Vector3d tcp_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d F_env_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d interaction_W_ = Eigen::Vector3d::Zero();
};

// Each robot's idle left arm, held at its start joint positions by a joint-space PD of its own:
// the robot's servo of uncommanded dofs is damped too stiffly for ARMAR-III's light wrist at this
// step and would chatter against the joints' velocity limits.
class IdleArmController final : public ArmController {
 public:
  IdleArmController(double stiffness_nm_per_rad, double damping_nms_per_rad)
      : stiffness_nm_per_rad_(stiffness_nm_per_rad), damping_nms_per_rad_(damping_nms_per_rad) {}
  void step(const ArmObservation& o, const PeerMessage* /*peer*/, ArmCommand& command) override {
    // Every epoch starts from the same configuration, in a fresh world.
    if (o.window_tick == 0) q_hold_ = o.q;
    command.mode = CommandMode::kJointTorque;
    command.tau = stiffness_nm_per_rad_ * (q_hold_ - o.q) - damping_nms_per_rad_ * o.qdot;
  }

 private:
  double stiffness_nm_per_rad_;
  double damping_nms_per_rad_;
  Eigen::VectorXd q_hold_;
};

// What each epoch world keeps beside it: the carpet (object=carpet) or the table, the robots'
// prepared grasps of their ends (one with partner=human) and the person's hand body.
struct CarpetEpoch {
  SoftBodyHandle carpet;
  BodyHandle table;
  BodyHandle human_hand;
  std::array<GraspHandle, 2> grasps;
};
using CarpetWorlds = EpochWorlds<CarpetEpoch>;

// partner=human's tremor in one epoch: three sines per axis of W, rms `human.tremor_m` per axis.
struct Tremor {
  std::array<std::array<double, 3>, 3> hz{};         // [axis][sine]
  std::array<std::array<double, 3>, 3> phase_rad{};  // [axis][sine]
};

// Every epoch's tremor, drawn before the loop from the run's seeded stream for simulated people
// (RngStream::kTutor): frequencies uniform in 0.8 to 1.2 times `human.tremor_hz`, phases uniform.
std::vector<Tremor> draw_tremors(const CarpetCarryConfig& c, std::mt19937_64& rng) {
  std::vector<Tremor> tremors(static_cast<std::size_t>(c.epochs));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (Tremor& t : tremors) {
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k < 3; ++k) {
        t.hz[a][k] = c.human_tremor_hz * (0.8 + 0.4 * unit(rng));
        t.phase_rad[a][k] = 2.0 * std::numbers::pi * unit(rng);
      }
    }
  }
  return tremors;
}

// partner=human: the person holding the second end. Its hand body is welded to that end; each
// physics step a Cartesian impedance (`human.stiffness_n_per_m`, `human.damping_ns_per_m`) pulls
// it towards the person's intended path, the plan's path of that end on the person's own timeline
// (delayed by `human.delay_s`, carrying in `human.duration_s`, minimum jerk) plus its tremor, and
// a feed-forward carries the hand's weight and, while its plan carries it, its share of the
// object's weight. Once its end is set down it stops trembling and holds its hand there. It knows
// nothing of the robot and sends nothing.
class SimulatedPerson {
 public:
  SimulatedPerson(const CarpetCarryConfig& c, const CarpetPlan& plan,
                  const Eigen::Vector3d& grasp_K, double load_weight_n, std::vector<Tremor> tremors)
      : c_(c),
        plan_(plan),
        grasp_K_(grasp_K),
        lifted_K_(lifted_grasp_K(c, plan, grasp_K, 1.0)),
        load_weight_n_(load_weight_n),
        tremors_(std::move(tremors)) {}

  // Where the person means its hand to be at t of epoch `epoch` [m, W].
  Eigen::Vector3d intended_W(double t_s, int epoch) const {
    const Timeline& tl = plan_.human;
    const Eigen::Vector3d p_K = grasp_K_ + tl.lifted_fraction(t_s) * (lifted_K_ - grasp_K_);
    const Eigen::Vector2d xy = plan_.carpet_at(t_s, tl).apply(p_K.head<2>());
    Eigen::Vector3d p_W(xy.x(), xy.y(), plan_.table_top_z_m + p_K.z());
    if (t_s < tl.lowered_s && c_.human_tremor_m > 0.0) {
      const Tremor& tremor = tremors_[static_cast<std::size_t>(epoch)];
      // Three sines of amplitude a each have rms a / sqrt(2); together rms a sqrt(3 / 2).
      const double amplitude_m = c_.human_tremor_m * std::sqrt(2.0 / 3.0);
      for (int a = 0; a < 3; ++a) {
        for (int k = 0; k < 3; ++k) {
          p_W[a] += amplitude_m * std::sin(2.0 * std::numbers::pi * tremor.hz[a][k] * t_s +
                                           tremor.phase_rad[a][k]);
        }
      }
    }
    return p_W;
  }

  // The force of the person's arm on its hand body at t, the hand at p_W moving at v_W [N, W].
  Eigen::Vector3d force_W(double t_s, double dt_s, int epoch, const Eigen::Vector3d& p_W,
                          const Eigen::Vector3d& v_W, double gravity_m_per_s2) const {
    const Eigen::Vector3d desired_W = intended_W(t_s, epoch);
    const Eigen::Vector3d v_desired_W = (desired_W - intended_W(t_s - dt_s, epoch)) / dt_s;
    Eigen::Vector3d F_W = c_.human_stiffness_n_per_m * (desired_W - p_W) +
                          c_.human_damping_ns_per_m * (v_desired_W - v_W);
    F_W.z() += c_.human_hand_mass_kg * gravity_m_per_s2 +
               plan_.human.load_fraction(t_s, c_.object == CarriedObject::kTable) * load_weight_n_;
    return F_W;
  }

 private:
  const CarpetCarryConfig& c_;
  const CarpetPlan& plan_;
  Eigen::Vector3d grasp_K_;
  Eigen::Vector3d lifted_K_;
  double load_weight_n_;
  std::vector<Tremor> tremors_;
};

// The epochs' worlds with the person's arm acting on its hand body before every physics step.
class PersonCarryWorld final : public EpisodeWorld {
 public:
  PersonCarryWorld(CarpetWorlds& worlds, const SimulatedPerson& person)
      : worlds_(worlds), person_(person) {}
  Plant plant() const override { return worlds_.plant(); }
  int arms() const override { return worlds_.arms(); }
  void observe(int arm, ArmObservation& observation) override { worlds_.observe(arm, observation); }
  void command(int arm, const ArmCommand& command) override { worlds_.command(arm, command); }
  void step() override {
    World& w = worlds_.current().scene().world();
    const BodyHandle hand = worlds_.extra().human_hand;
    const Eigen::Vector3d p_W = w.body_pose(hand).translation();
    // Each epoch's world starts at 0: its clock is the epoch's.
    const Eigen::Vector3d F_W =
        person_.force_W(w.time_s(), w.params().step_s, worlds_.epoch(), p_W,
                        w.body_linear_velocity(hand), -w.params().gravity_W.z());
    w.apply_body_force(hand, F_W, p_W);
    worlds_.step();
  }
  const Status& status() const override { return worlds_.status(); }
  const World* bullet_world() const override { return worlds_.bullet_world(); }

 private:
  CarpetWorlds& worlds_;
  const SimulatedPerson& person_;
};

// The metrics of each epoch for the object and partner of the run.
WindowMetrics make_cycles(const CarpetCarryConfig& c, int epochs) {
  const bool human = c.partner == Partner::kHuman;
  if (c.object == CarriedObject::kTable) {
    if (human) {
      return WindowMetrics(epochs,
                           {"placement_error_m", "placement_yaw_error_deg", "table_tilt_deg",
                            "interaction_force_rms_n", "distance_error_rms_m", "height_diff_rms_m",
                            "min_clearance_m", "peak_anchor_force_n", "grasped"});
    }
    return WindowMetrics(epochs, {"placement_error_m", "placement_yaw_error_deg", "table_tilt_deg",
                                  "distance_error_rms_m", "height_diff_rms_m", "min_clearance_m",
                                  "peak_anchor_force_n", "grasped"});
  }
  if (human) {
    return WindowMetrics(epochs, {"placement_error_m", "yaw_error_deg", "interaction_force_rms_n",
                                  "distance_error_rms_m", "height_diff_rms_m", "min_clearance_m",
                                  "peak_anchor_force_n", "carpet_touched_floor", "grasped"});
  }
  return WindowMetrics(
      epochs, {"placement_error_m", "yaw_error_deg", "distance_error_rms_m", "height_diff_rms_m",
               "min_clearance_m", "peak_anchor_force_n", "carpet_touched_floor", "grasped"});
}

// One epoch's grasps, trace and metrics. Each robot's hand grasps its end at the first tick after
// the hands closed in at which its TCP is within tolerance of its grasp point; with a robot
// partner both let go when the object is set down, with a person the robot lets go once set down
// and its wrist no longer carries half of its share of the load (the person may be late). The
// person's hand holds its end from the start.
class CarpetCarryHooks final : public EpisodeHooks {
 public:
  // `second` is nullptr with partner=human (then `person` is not).
  CarpetCarryHooks(TraceRecorder& trace, const CarpetCarryConfig& c, const CarpetPlan& plan,
                   double dt_s, CarpetWorlds& worlds, CarpetRobotController& first,
                   CarpetRobotController* second, const SimulatedPerson* person,
                   const Eigen::Vector3d& grasp_first_W, const Eigen::Vector3d& grasp_second_W,
                   int nodes_along, const Eigen::AlignedBox3d& table_box_T, double load_weight_n)
      : trace_(trace),
        c_(c),
        plan_(plan),
        dt_s_(dt_s),
        worlds_(worlds),
        robot_{&first, second},
        person_(person),
        grasp_point_{grasp_first_W, grasp_second_W},
        nodes_along_(nodes_along),
        table_box_T_(table_box_T),
        load_weight_n_(load_weight_n),
        cycles_(make_cycles(c, worlds.epochs())) {
    const bool human = person_ != nullptr;
    const char* names[2] = {"a", "b"};
    for (int r = 0; r < 2; ++r) {
      col_[r].fill(-1);
      if (robot_[r] == nullptr) continue;
      const std::string p = names[r];
      int k = 0;
      for (const char* name :
           {"_tcp_x_m", "_tcp_y_m", "_tcp_z_m", "_desired_x_m", "_desired_y_m", "_desired_z_m",
            "_platform_x_m", "_platform_y_m", "_platform_yaw_rad"}) {
        col_[r][k++] = trace.add_column(p + name);
      }
      if (human) {
        for (const char* name : {"_interaction_x_n", "_interaction_y_n", "_interaction_z_n"})
          col_[r][k++] = trace.add_column(p + name);
      } else {
        col_[r][k++] = trace.add_column(p + "_distance_spring_n");
        col_[r][k++] = trace.add_column(p + "_height_spring_n");
      }
      col_anchor_[r] = trace.add_column(p + "_anchor_force_n");
    }
    if (human) {
      int k = 0;
      for (const char* name : {"human_x_m", "human_y_m", "human_z_m", "human_intended_x_m",
                               "human_intended_y_m", "human_intended_z_m"}) {
        col_human_[k++] = trace.add_column(name);
      }
    }
    const std::string object = c.object == CarriedObject::kTable ? "table" : "carpet";
    col_epoch_ = trace.add_column("epoch");
    col_distance_ = trace.add_column("hand_distance_m");
    col_rest_ = trace.add_column("rest_distance_m");
    col_low_ = trace.add_column(object + "_min_z_m");
    col_cx_ = trace.add_column(object + "_x_m");
    col_cy_ = trace.add_column(object + "_y_m");
    if (c.object == CarriedObject::kTable) col_yaw_ = trace.add_column("table_yaw_rad");
    col_held_ = trace.add_column("held");
  }

  void begin_epoch() {
    epoch_ = worlds_.epoch();
    for (CarpetRobotController* robot : robot_) {
      if (robot != nullptr) robot->begin_epoch();
    }
    const bool human = person_ != nullptr;
    held_ = {false, human};
    released_ = false;
    grasped_ = {false, human};
    touched_ = false;
    distance_error_.clear();
    height_diff_.clear();
    interaction_.clear();
    min_clearance_m_ = std::numeric_limits<double>::infinity();
    peak_force_n_ = 0.0;
    filtered_force_n_ = {0.0, 0.0};
  }

  Status after_tick(const ArmObservation& first_robot, bool recording) override {
    const CarpetEpoch& cw = worlds_.extra();
    World& w = worlds_.current().scene().world();
    const double t = static_cast<double>(first_robot.window_tick) * dt_s_;
    const Timeline& tl = plan_.timeline;
    const bool human = person_ != nullptr;
    for (int r = 0; r < 2; ++r) {
      if (robot_[r] != nullptr && !held_[r] && !released_ && t >= tl.closed_s && t < tl.lifted_s &&
          (robot_[r]->tcp_W() - grasp_point_[r]).norm() <= c_.grasp_tolerance_m) {
        w.engage(cw.grasps[static_cast<std::size_t>(r)]);
        held_[r] = true;
        grasped_[r] = true;
      }
    }
    // With a person the robot waits until its end no longer carries its share.
    const bool unloaded = !human || robot_[0]->F_env_W().z() < 0.5 * load_weight_n_;
    if (!released_ && t >= tl.lowered_s && unloaded) {
      for (int r = 0; r < 2; ++r) {
        if (robot_[r] == nullptr) continue;
        w.release(cw.grasps[static_cast<std::size_t>(r)]);
        held_[r] = false;
      }
      released_ = true;
    }
    const ObjectState object = object_state(w, cw);
    if (object.low_z_m < c_.goal_floor_m) touched_ = true;
    const Eigen::Vector3d a = robot_[0]->tcp_W();
    const Eigen::Vector3d b = second_end_W(w, cw);
    const double distance_m = (b - a).head<2>().norm();
    const double rest_m = plan_.rest_distance_m(t);
    if (tl.coupled(t)) {
      distance_error_.add(distance_m - rest_m);
      height_diff_.add(b.z() - a.z());
    }
    if (human && t >= tl.lift_at_s && t < tl.lowered_s)
      interaction_.add(robot_[0]->interaction_W().norm());
    if (t >= tl.lifted_s && t < tl.settled_s)
      min_clearance_m_ = std::min(min_clearance_m_, object.low_z_m);
    for (int r = 0; r < 2; ++r) {
      if (robot_[r] == nullptr) continue;
      // The wrist reading low-passed (first order, kForceFilterS): single-step spikes of the
      // contact solver are not what the object's end pulls with.
      const double force_n = held_[r] ? robot_[r]->F_env_W().norm() : 0.0;
      filtered_force_n_[r] +=
          std::min(1.0, dt_s_ / kForceFilterS) * (force_n - filtered_force_n_[r]);
      if (held_[r] && tl.coupled(t)) peak_force_n_ = std::max(peak_force_n_, filtered_force_n_[r]);
    }
    if (recording) {
      for (int r = 0; r < 2; ++r) {
        if (robot_[r] == nullptr) continue;
        const CarpetRobotController& robot = *robot_[r];
        const std::array<int, 12>& col = col_[r];
        for (int k = 0; k < 3; ++k) {
          trace_.set(col[k], robot.tcp_W()[k]);
          trace_.set(col[3 + k], robot.desired_hand_W()[k]);
          trace_.set(col[6 + k], robot.desired_platform()[k]);
        }
        if (human) {
          for (int k = 0; k < 3; ++k) trace_.set(col[9 + k], robot.interaction_W()[k]);
        } else {
          trace_.set(col[9], robot.spring_force_n()[0]);
          trace_.set(col[10], robot.spring_force_n()[1]);
        }
        trace_.set(col_anchor_[r], filtered_force_n_[r]);
      }
      if (human) {
        const Eigen::Vector3d intended = person_->intended_W(t, epoch_);
        for (int k = 0; k < 3; ++k) {
          trace_.set(col_human_[k], b[k]);
          trace_.set(col_human_[3 + k], intended[k]);
        }
      }
      trace_.set(col_epoch_, epoch_);
      trace_.set(col_distance_, distance_m);
      trace_.set(col_rest_, rest_m);
      trace_.set(col_low_, object.low_z_m);
      trace_.set(col_cx_, object.centre_W.x());
      trace_.set(col_cy_, object.centre_W.y());
      if (col_yaw_ >= 0) trace_.set(col_yaw_, object.yaw_rad);
      trace_.set(col_held_, (held_[0] ? 1.0 : 0.0) + (held_[1] ? 1.0 : 0.0));
    }
    return Status::ok();
  }

  void end_window(int window) override {
    fill(cycles_[window]);
    for (CarpetRobotController* robot : robot_) {
      if (robot != nullptr) robot->end_epoch();
    }
    if (worlds_.next()) begin_epoch();
  }

  std::vector<MetricSet> cycles(int windows) { return cycles_.take(windows); }

  // The mean of the carpet's nodes in the horizontal plane.
  static Eigen::Vector2d carpet_centre(const World& w, SoftBodyHandle carpet) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    const int nodes = w.soft_node_count(carpet);
    for (int n = 0; n < nodes; ++n) sum += w.soft_node_position(carpet, n).head<2>();
    return sum / static_cast<double>(nodes);
  }

 private:
  // Where the carried object is: its centre in the horizontal plane (the carpet's nodes' mean,
  // the table's frame), its heading, its lowest point (a carpet node, a corner of the table's
  // bounding box) and the table's tilt (the angle of its z axis from W's).
  struct ObjectState {
    Eigen::Vector2d centre_W = Eigen::Vector2d::Zero();
    double yaw_rad = 0.0;
    double low_z_m = 0.0;
    double tilt_rad = 0.0;
  };
  ObjectState object_state(const World& w, const CarpetEpoch& cw) const {
    ObjectState s;
    if (c_.object == CarriedObject::kTable) {
      const Eigen::Isometry3d X_WT = w.body_pose(cw.table);
      s.centre_W = X_WT.translation().head<2>();
      const Eigen::Vector3d x_W = X_WT.linear().col(0);
      s.yaw_rad = std::atan2(x_W.y(), x_W.x());
      s.tilt_rad = std::acos(std::clamp(X_WT.linear()(2, 2), -1.0, 1.0));
      s.low_z_m = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 8; ++k) {
        const Eigen::Vector3d corner =
            table_box_T_.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
        s.low_z_m = std::min(s.low_z_m, (X_WT * corner).z());
      }
      return s;
    }
    s.centre_W = carpet_centre(w, cw.carpet);
    s.yaw_rad = carpet_yaw_rad(w, cw.carpet);
    s.low_z_m = std::numeric_limits<double>::infinity();
    const int nodes = w.soft_node_count(cw.carpet);
    for (int n = 0; n < nodes; ++n)
      s.low_z_m = std::min(s.low_z_m, w.soft_node_position(cw.carpet, n).z());
    return s;
  }

  // The second end's hand: the second robot's TCP or the person's hand body.
  Eigen::Vector3d second_end_W(const World& w, const CarpetEpoch& cw) const {
    if (robot_[1] != nullptr) return robot_[1]->tcp_W();
    return w.body_pose(cw.human_hand).translation();
  }

  // The carpet's heading: from the mean of its first end's nodes to its other end's (the patch's
  // nodes run along its length first, row by row across).
  double carpet_yaw_rad(const World& w, SoftBodyHandle carpet) const {
    const int nodes = w.soft_node_count(carpet);
    const int along = nodes_along_;  // nodes along the carpet's length
    Eigen::Vector2d first = Eigen::Vector2d::Zero();
    Eigen::Vector2d last = Eigen::Vector2d::Zero();
    for (int row = 0; row * along < nodes; ++row) {
      first += w.soft_node_position(carpet, row * along).head<2>();
      last += w.soft_node_position(carpet, row * along + along - 1).head<2>();
    }
    const Eigen::Vector2d d = last - first;
    return std::atan2(d.y(), d.x());
  }

  void fill(MetricSet& m) {
    const CarpetEpoch& cw = worlds_.extra();
    World& w = worlds_.current().scene().world();
    for (int r = 0; r < 2; ++r) {
      if (robot_[r] != nullptr) w.release(cw.grasps[static_cast<std::size_t>(r)]);
    }
    const ObjectState object = object_state(w, cw);
    const Eigen::Vector2d target(plan_.target.x_m, plan_.target.y_m);
    double yaw_error = object.yaw_rad - plan_.target.yaw_rad;
    yaw_error = std::remainder(yaw_error, 2.0 * std::numbers::pi);
    m.set("placement_error_m", (object.centre_W - target).norm());
    if (c_.object == CarriedObject::kTable) {
      m.set("placement_yaw_error_deg", std::abs(yaw_error) / kDegToRad);
      m.set("table_tilt_deg", object.tilt_rad / kDegToRad);
    } else {
      m.set("yaw_error_deg", std::abs(yaw_error) / kDegToRad);
      m.set("carpet_touched_floor", touched_ ? 1.0 : 0.0);
    }
    if (person_ != nullptr) m.set("interaction_force_rms_n", interaction_.rms());
    m.set("distance_error_rms_m", distance_error_.rms());
    m.set("height_diff_rms_m", height_diff_.rms());
    m.set("min_clearance_m", std::isfinite(min_clearance_m_) ? min_clearance_m_ : 0.0);
    m.set("peak_anchor_force_n", peak_force_n_);
    m.set("grasped", grasped_[0] && grasped_[1] ? 1.0 : 0.0);
  }

  TraceRecorder& trace_;
  const CarpetCarryConfig& c_;
  const CarpetPlan& plan_;
  double dt_s_;
  CarpetWorlds& worlds_;
  CarpetRobotController* robot_[2];
  const SimulatedPerson* person_;
  Eigen::Vector3d grasp_point_[2];
  int nodes_along_;
  Eigen::AlignedBox3d table_box_T_;
  double load_weight_n_;
  WindowMetrics cycles_;
  std::array<bool, 2> held_ = {false, false};
  std::array<bool, 2> grasped_ = {false, false};
  bool released_ = false;
  bool touched_ = false;
  int epoch_ = 0;
  std::array<int, 12> col_[2];
  int col_anchor_[2] = {-1, -1};
  int col_human_[6] = {-1, -1, -1, -1, -1, -1};
  int col_epoch_ = -1;
  int col_distance_ = -1;
  int col_rest_ = -1;
  int col_low_ = -1;
  int col_cx_ = -1;
  int col_cy_ = -1;
  int col_yaw_ = -1;
  int col_held_ = -1;
  WindowStats distance_error_;
  WindowStats height_diff_;
  WindowStats interaction_;
  double min_clearance_m_ = 0.0;
  double peak_force_n_ = 0.0;
  std::array<double, 2> filtered_force_n_ = {0.0, 0.0};
};

// ARMAR-III's start configuration: elbows bent, arms slightly out (as box-carry).
Eigen::VectorXd start_configuration(const RobotModel& model, const PlanarPose& platform_W) {
  return armar3_start_configuration(model, platform_W.x_m, platform_W.y_m, platform_W.yaw_rad);
}

const char* const kRobotNames[2] = {"armar_a", "armar_b"};
const char* const kSensorNames[2] = {"a_wrist", "b_wrist"};
const char* const kIdleSensorNames[2] = {"a_left_wrist", "b_left_wrist"};
const char* const kBarNames[2] = {"bar_a", "bar_b"};

class CarpetCarryTask final : public Task {
 public:
  CarpetCarryTask() : binding_(make_binding()) {
    description_.name = "carpet-carry";
    description_.description =
        "two ARMAR-IIIs carry a soft carpet runner between tables, each robot under its own "
        "platform and hand DMPs, coupled by virtual springs on hand distance and height and "
        "learned over epochs with ILC (report 2.1)";
    for (const auto& [name, value] : kControllers) description_.controllers.push_back(name);
    description_.params = binding_.specs();
  }

  const TaskDescription& describe() const override { return description_; }

  TaskResult run(const ParamSet& params, std::string_view controller,
                 TaskContext& context) const override {
    const CarpetCarryConfig c = binding_.read(params);
    const bool human = c.partner == Partner::kHuman;
    const bool table = c.object == CarriedObject::kTable;
    const int robot_count = human ? 1 : 2;
    const double g = 9.81;
    // The carried table: its mesh with its frame T moved to its centroid (its centre of mass at
    // uniform density), its bounding box in T.
    std::shared_ptr<TriangleMesh> table_mesh;
    Eigen::AlignedBox3d table_box_T;
    Eigen::Vector3d table_centroid_m = Eigen::Vector3d::Zero();
    ObjectEnds ends;
    if (table) {
      const std::shared_ptr<const TriangleMesh> mesh = context.assets->mesh(kTableMesh);
      const MeshStats stats = mesh_stats(*mesh);
      table_centroid_m = stats.centroid_m;
      table_mesh = std::make_shared<TriangleMesh>(*mesh);
      for (Eigen::Vector3d& v : table_mesh->vertices_m) v -= table_centroid_m;
      table_box_T =
          Eigen::AlignedBox3d(stats.min_m - table_centroid_m, stats.max_m - table_centroid_m);
      ends.end_x_m = stats.max_m.x() - kTableGraspInsetM;
      ends.grasp_z_m = c.grasp_height_m;
      // 1 mm above the floor at the start (the contact margin).
      ends.plane_z_m = stats.max_m.z() - stats.min_m.z() + 0.001;
    } else {
      ends.end_x_m = 0.5 * c.length_m;
      ends.grasp_z_m = kBarHeightM + 0.0005 + c.grasp_height_m;
      ends.plane_z_m = c.table_height_m;
      ends.slack_m = c.slack_m;
    }
    // Each end's share of the object's weight, and the carpet's horizontal tension in its planned
    // sag (a shallow parabola of arc length L hanging sqrt(3 L slack / 8); H = w L^2 / (8 sag)).
    HandLoad load;
    if (table) {
      load.weight_n = 0.5 * c.table_mass_kg * g;
    } else {
      load.weight_n = (0.5 * c.mass_kg + c.bar_mass_kg) * g;
      if (human && c.slack_m <= 0.0) {
        throw InputError(
            "spring.slack_m must be > 0 with partner=human and object=carpet, got 0: the robot "
            "expects its carpet end's tension from the planned sag");
      }
      if (c.slack_m > 0.0) {
        const double sag_m = std::sqrt(3.0 * c.length_m * c.slack_m / 8.0);
        load.tension_n = c.mass_kg * g * c.length_m / (8.0 * sag_m);
      }
    }
    const CarpetPlan plan(c, ends);
    const Timeline& timeline = plan.timeline;
    EpisodeClock clock = c.world.clock();
    clock.ticks = clock.ticks_in(timeline.end_s);
    const double dt_s = clock.control_dt_s();
    if (timeline.lowered_s < 4.0 * dt_s || c.lift_s <= 0.0 || c.lower_s <= 0.0) {
      throw InputError(
          "phase.lift_s and phase.lower_s must be > 0 and the phases span at least 4 "
          "control ticks");
    }
    CarpetController kind = CarpetController::kIlc;
    for (const auto& [name, value] : kControllers) {
      if (name == controller) kind = value;
    }
    if (!table) check_reach(c);

    // The right hand's start pose in its platform's frame.
    Eigen::Isometry3d X_PTcp0;
    std::shared_ptr<const RobotModel> model;
    {
      SceneSpec probe_spec =
          scene_spec(c, false, nullptr, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero());
      std::vector<ArmSpec> probe_arms = arm_specs(c);
      probe_arms.resize(1);
      BulletArmsWorld probe(build_scene(probe_spec, *context.assets), probe_arms);
      model = probe.scene().robot_model(kRobotNames[0]);
      const Eigen::VectorXd q0 = start_configuration(*model, {});
      probe.set_robot_configuration(0, q0);
      X_PTcp0 = Eigen::Translation3d(0.0, 0.0, -kBaseZM) * probe.tcp_pose(0);
    }
    const RobotLayout layout[2] = {layout_robot(c, plan, -1.0, X_PTcp0),
                                   layout_robot(c, plan, 1.0, X_PTcp0)};
    check_layout(c, plan, layout, robot_count);

    DiscreteDmpParams dmp_params;
    dmp_params.kernels = c.kernels;
    dmp_params.amplitude_scaling = false;
    std::vector<std::unique_ptr<CarpetRobotController>> robots;
    Eigen::Vector3d grasp_W[2];
    PlanarPose platform_start_W[2];
    for (int r = 0; r < 2; ++r) {
      const Eigen::Vector2d grasp = plan.start.apply(layout[r].grasp_K.head<2>());
      grasp_W[r] =
          Eigen::Vector3d(grasp.x(), grasp.y(), plan.table_top_z_m + layout[r].grasp_K.z());
      if (r >= robot_count) break;
      const Demonstration demo = demonstrate(c, plan, layout[r], r == 1, dt_s);
      check_platform_speed(c, *model, demo, kRobotNames[r], dt_s);
      if (!table) check_platform_path(c, demo, kRobotNames[r]);
      DiscreteDmpFit platform = fit_discrete_dmp(dmp_params, demo.platform, dt_s);
      DiscreteDmpFit hand = fit_discrete_dmp(dmp_params, demo.hand, dt_s);
      HandLoad robot_load = load;
      robot_load.side = layout[r].side;
      robots.push_back(std::make_unique<CarpetRobotController>(
          c, plan, kind, std::move(platform.dmp), std::move(hand.dmp), layout[r].R_PTcp0,
          robot_load, dt_s));
      platform_start_W[r] = {demo.platform(0, 0), demo.platform(0, 1), demo.platform(0, 2)};
    }

    const int nodes_along =
        std::max(2, static_cast<int>(std::ceil(c.length_m / c.node_spacing_m)) + 1);
    const int nodes_across =
        std::max(2, static_cast<int>(std::ceil(c.width_m / c.node_spacing_m)) + 1);
    const Eigen::Isometry3d X_WT0(Eigen::Translation3d(
        table_centroid_m +
        Eigen::Vector3d(0.0, 0.0, 0.001 - table_box_T.min().z() - table_centroid_m.z())));
    std::vector<CarpetWorlds::Epoch> epoch_worlds;
    for (int epoch = 0; epoch < c.epochs; ++epoch) {
      CarpetWorlds::Epoch epoch_world;
      CarpetEpoch& cw = epoch_world.extra;
      epoch_world.arms = std::make_unique<BulletArmsWorld>(
          build_scene(scene_spec(c, true, table_mesh, X_WT0, grasp_W[1]), *context.assets),
          arm_specs(c), JointHold{});
      for (int r = 0; r < robot_count; ++r) {
        epoch_world.arms->set_robot_configuration(
            r, start_configuration(*epoch_world.arms->scene().robot_model(kRobotNames[r]),
                                   platform_start_W[r]));
      }
      Scene& scene = epoch_world.arms->scene();
      World& w = scene.world();
      // The two ends' bodies: the carpet's bars or the table.
      BodyHandle end_body[2];
      if (table) {
        cw.table = scene.body("table");
        end_body[0] = end_body[1] = cw.table;
      } else {
        SoftPatchParams patch;
        const double z = c.table_height_m + kCarpetLiftM;
        patch.corner00_W = Eigen::Vector3d(-0.5 * c.length_m, -0.5 * c.width_m, z);
        patch.corner10_W = Eigen::Vector3d(0.5 * c.length_m, -0.5 * c.width_m, z);
        patch.corner01_W = Eigen::Vector3d(-0.5 * c.length_m, 0.5 * c.width_m, z);
        patch.nodes_x = nodes_along;
        patch.nodes_y = nodes_across;
        patch.mass_kg = c.mass_kg;
        patch.linear_stiffness = c.carpet_stiffness;
        patch.bending_stiffness = c.carpet_bending;
        patch.friction = c.carpet_friction;
        patch.damping = c.carpet_damping;
        cw.carpet = w.add_soft_patch("carpet", patch);
        for (int r = 0; r < 2; ++r) {
          end_body[r] = scene.body(kBarNames[r]);
          const double x = layout[r].side * 0.5 * c.length_m;
          for (int k = 0; k < nodes_across; ++k) {
            const double y = -0.5 * c.width_m + c.width_m * k / (nodes_across - 1);
            w.anchor_soft_node(cw.carpet, Eigen::Vector3d(x, y, z), end_body[r]);
          }
        }
      }
      for (int r = 0; r < robot_count; ++r) {
        const MultiBodyHandle robot = scene.robot(kRobotNames[r]);
        const int hand = w.multibody(robot).link_index("right_hand");
        cw.grasps[static_cast<std::size_t>(r)] = w.prepare_grasp(robot, hand, end_body[r]);
      }
      if (human) {
        // The person holds its end from the start.
        cw.human_hand = scene.body("human_hand");
        w.weld_bodies(end_body[1], cw.human_hand);
      }
      // The carpet's contacts with tables and robots read Bullet's distance field, built now so
      // that the run allocates nothing.
      if (!table) w.prepare_soft_contacts(cw.carpet);
      epoch_worlds.push_back(std::move(epoch_world));
    }
    CarpetWorlds worlds(std::move(epoch_worlds));
    const SimulatedPerson person(c, plan, layout[1].grasp_K, load.weight_n,
                                 draw_tremors(c, context.streams[RngStream::kTutor]));
    PersonCarryWorld person_world(worlds, person);
    CarpetCarryHooks hooks(context.trace, c, plan, dt_s, worlds, *robots[0],
                           human ? nullptr : robots[1].get(), human ? &person : nullptr, grasp_W[0],
                           grasp_W[1], nodes_along, table_box_T, load.weight_n);
    hooks.begin_epoch();
    IdleArmController idle[2] = {
        IdleArmController(c.idle_stiffness_nm_per_rad, c.idle_damping_nms_per_rad),
        IdleArmController(c.idle_stiffness_nm_per_rad, c.idle_damping_nms_per_rad)};
    std::vector<ArmController*> controllers;
    PeerTopology topology;
    if (human) {
      // Nobody to hear: the robot and its idle arm.
      controllers = {robots[0].get(), &idle[0]};
      topology = PeerTopology::none(2);
    } else {
      controllers = {robots[0].get(), robots[1].get(), &idle[0], &idle[1]};
      // The robots hear each other; the idle arms hear nobody.
      topology = PeerTopology{{1, 0, -1, -1}};
    }
    clock.ticks_per_window = clock.ticks;
    clock.ticks *= c.epochs;

    TaskResult result;
    result.plant = Plant::kBullet;
    EpisodeWorld& world = human ? static_cast<EpisodeWorld&>(person_world) : worlds;
    const EpisodeStats stats =
        run_episode(clock, world, controllers, c.channel, topology, hooks, context);
    result.take(stats);
    result.cycles = hooks.cycles(stats.windows);
    if (!result.cycles.empty()) result.metrics = result.cycles.back();
    if (!result.status.is_ok()) return result;
    const double placement_m = human ? c.goal_human_placement_m : c.goal_placement_m;
    const std::string_view placement_param = human ? "goal.human_placement_m" : "goal.placement_m";
    if (table) {
      result.status = check_goals(
          result.metrics, {{"grasped", 1.0, "grasp.tolerance_m", false},
                           {"table_tilt_deg", c.goal_tilt_deg, "goal.tilt_deg"},
                           {"placement_error_m", placement_m, placement_param},
                           {"placement_yaw_error_deg", c.goal_yaw_deg, "goal.yaw_deg"},
                           {"distance_error_rms_m", c.goal_distance_rms_m, "goal.distance_rms_m"}});
      return result;
    }
    bool touched_any = false;
    for (const MetricSet& m : result.cycles)
      touched_any = touched_any || m.get("carpet_touched_floor") > 0.0;
    result.metrics.set("carpet_touched_floor", touched_any ? 1.0 : 0.0);
    result.status = check_goals(
        result.metrics, {{"carpet_touched_floor", 0.0, "goal.floor_m"},
                         {"grasped", 1.0, "grasp.tolerance_m", false},
                         {"placement_error_m", placement_m, placement_param},
                         {"yaw_error_deg", c.goal_yaw_deg, "goal.yaw_deg"},
                         {"distance_error_rms_m", c.goal_distance_rms_m, "goal.distance_rms_m"}});
    return result;
  }

 private:
  // Refuses, before anything is built, a carpet the two robots cannot hold: hanging between
  // hands lifted `demo.lift_m` above the table and `spring.slack_m` closer than its length, a
  // carpet of length L sags about sqrt(3 L slack / 8) (a shallow parabola of arc length L); its
  // middle must stay above the table tops by a quarter of the lift.
  static void check_reach(const CarpetCarryConfig& c) {
    const double allowed_sag_m = 0.75 * c.lift_m;
    if (c.slack_m > 0.0) {
      // To the millimetre below (so that 4.4999... reads 4.5).
      const double max_length_m =
          std::floor(8.0 * allowed_sag_m * allowed_sag_m / (3.0 * c.slack_m) * 1e3 + 1e-6) * 1e-3;
      if (c.length_m > max_length_m) {
        throw InputError("carpet.length_m must be at most " + format_double(max_length_m) +
                         " m, got " + format_double(c.length_m) +
                         ": longer than the robots can hold (held " + format_double(c.slack_m) +
                         " m slack (spring.slack_m) and lifted " + format_double(c.lift_m) +
                         " m (demo.lift_m), its middle would sag onto the tables)");
      }
    }
  }

  // Refuses a target the platforms cannot reach (their joints' +-5 m range) and a layout whose
  // platforms would stand on the tables (or against the carried table).
  static void check_layout(const CarpetCarryConfig& c, const CarpetPlan& plan,
                           const RobotLayout (&layout)[2], int robots) {
    // The platform's edge at least 1 cm beyond the table's end (the bars' overhang past the
    // carpet, the carried table's top past its grasp points).
    constexpr double kMinReachM = 0.40;
    static_assert(kMinReachM >= kPlatformRadiusM + kBarLengthM + 0.01 - 1e-12);
    constexpr double kMinTableReachM = 0.41;
    static_assert(kMinTableReachM >= kPlatformRadiusM + kTableGraspInsetM + 0.01 - 1e-12);
    const double min_reach_m = c.object == CarriedObject::kTable ? kMinTableReachM : kMinReachM;
    if (c.reach_m < min_reach_m) {
      throw InputError("robot.reach_m must be at least " + format_double(min_reach_m) + " m, got " +
                       format_double(c.reach_m) + ": the platforms would stand against the tables");
    }
    for (int i = 0; i < robots; ++i) {
      const RobotLayout& r = layout[i];
      for (const PlanarPose& carpet : {plan.start, plan.target}) {
        const Eigen::Vector2d p = carpet.apply(Eigen::Vector2d(r.platform_K.x_m, r.platform_K.y_m));
        const double reach = std::max(std::abs(p.x()), std::abs(p.y()));
        if (reach > kPlatformLimitM) {
          throw InputError(
              "target out of reach: a platform would drive to (" + format_double(p.x()) + ", " +
              format_double(p.y()) + ") m, beyond its joints' range of " +
              format_double(kPlatformLimitM) + " m (target.x_m " + format_double(c.target_x_m) +
              ", target.y_m " + format_double(c.target_y_m) +
              (c.object == CarriedObject::kCarpet ? ", carpet.length_m " + format_double(c.length_m)
                                                  : std::string()) +
              ")");
        }
      }
    }
  }

  // Refuses a carry the platforms cannot drive in `phase.carry_s`: the demonstration's platform
  // speed must stay within 90 % of each platform joint's velocity limit (1 m/s and 1 rad/s for
  // ARMAR-III), leaving room for the coupling. Only the carry moves the platforms, so the speed
  // scales with 1 / carry_s.
  static void check_platform_speed(const CarpetCarryConfig& c, const RobotModel& model,
                                   const Demonstration& demo, const char* robot, double dt_s) {
    constexpr double kShare = 0.9;
    const char* const joints[3] = {"platform_x", "platform_y", "platform_yaw"};
    for (int k = 0; k < 3; ++k) {
      const double limit = model.dof(model.dof_index(joints[k])).velocity_limit;
      if (limit <= 0.0) continue;
      const Eigen::Index rows = demo.platform.rows();
      const double speed =
          rows < 2 ? 0.0
                   : (demo.platform.col(k).tail(rows - 1) - demo.platform.col(k).head(rows - 1))
                             .cwiseAbs()
                             .maxCoeff() /
                         dt_s;
      if (speed > kShare * limit) {
        const double needed_s = std::ceil(c.carry_s * speed / (kShare * limit) * 10.0) / 10.0;
        const std::string unit = k < 2 ? " m/s" : " rad/s";
        throw InputError("phase.carry_s must be at least " + format_double(needed_s) +
                         " s for this target, got " + format_double(c.carry_s) + ": robot '" +
                         robot + "' would drive " + joints[k] + " at " +
                         format_double(std::round(speed * 100.0) / 100.0) + unit +
                         ", beyond 90 % of its limit of " + format_double(limit) + unit +
                         " (target.x_m " + format_double(c.target_x_m) + ", target.y_m " +
                         format_double(c.target_y_m) + ", target.yaw_deg " +
                         format_double(c.target_yaw_deg) + ")");
      }
    }
  }

  // Refuses a carry along which a platform would drive into a table: the demonstration's platform
  // centres, sampled about a thousand times, must stay a platform radius outside both
  // tables' footprints. The robots drive straight along the carpet's planned motion and do not
  // plan around obstacles.
  static void check_platform_path(const CarpetCarryConfig& c, const Demonstration& demo,
                                  const char* robot) {
    const Eigen::Vector2d half(0.5 * (c.length_m + 2.0 * kBarLengthM),
                               0.5 * (c.width_m + kTableMarginM));
    const PlanarPose tables[2] = {{}, {c.target_x_m, c.target_y_m, c.target_yaw_deg * kDegToRad}};
    const char* const names[2] = {"side table", "target table"};
    const Eigen::Index rows = demo.platform.rows();
    const Eigen::Index every = std::max<Eigen::Index>(1, rows / 1000);
    for (Eigen::Index i = 0; i < rows; i += every) {
      for (int t = 0; t < 2; ++t) {
        const Eigen::Vector2d d(demo.platform(i, 0) - tables[t].x_m,
                                demo.platform(i, 1) - tables[t].y_m);
        const double cs = std::cos(tables[t].yaw_rad);
        const double sn = std::sin(tables[t].yaw_rad);
        const Eigen::Vector2d local(cs * d.x() + sn * d.y(), -sn * d.x() + cs * d.y());
        const Eigen::Vector2d outside = (local.cwiseAbs() - half).cwiseMax(0.0);
        if (outside.norm() < kPlatformRadiusM) {
          throw InputError(std::string("target out of reach: robot '") + robot +
                           "' would drive its platform into the " + names[t] + " on the way (at " +
                           format_double(std::round(100.0 * static_cast<double>(i) /
                                                    static_cast<double>(rows - 1))) +
                           " % of its path; target.x_m " + format_double(c.target_x_m) +
                           ", target.y_m " + format_double(c.target_y_m) + ", target.yaw_deg " +
                           format_double(c.target_yaw_deg) + ")");
        }
      }
    }
  }

  // The robots' right arms (one robot with partner=human), then their idle left arms.
  static std::vector<ArmSpec> arm_specs(const CarpetCarryConfig& c) {
    const int robots = c.partner == Partner::kHuman ? 1 : 2;
    std::vector<ArmSpec> specs;
    for (int r = 0; r < robots; ++r) {
      ArmSpec arm{kRobotNames[r], "right_arm", kSensorNames[r]};
      arm.servo_dofs = {{"platform_x", c.platform_stiffness_n_per_m, c.platform_damping_ns_per_m},
                        {"platform_y", c.platform_stiffness_n_per_m, c.platform_damping_ns_per_m},
                        {"platform_yaw", c.yaw_stiffness_nm_per_rad, c.yaw_damping_nms_per_rad}};
      specs.push_back(std::move(arm));
    }
    // Then each robot's idle left arm.
    for (int r = 0; r < robots; ++r)
      specs.push_back({kRobotNames[r], "left_arm", kIdleSensorNames[r]});
    return specs;
  }

  // The scene; without `full` only the first robot and its wrist sensor (to probe its hand).
  // object=table: the table (`table_mesh`, its frame at its centroid) at X_WT0; partner=human:
  // the person's hand body at `human_grasp_W` instead of the second robot.
  static SceneSpec scene_spec(const CarpetCarryConfig& c, bool full,
                              const std::shared_ptr<const TriangleMesh>& table_mesh,
                              const Eigen::Isometry3d& X_WT0,
                              const Eigen::Vector3d& human_grasp_W) {
    const bool human = c.partner == Partner::kHuman;
    SceneSpec spec;
    spec.world.step_s = c.world.physics_dt_s;
    spec.world.solver_iterations = c.world.solver_iterations;
    for (int r = 0; r < (human ? 1 : 2); ++r) {
      spec.robots.push_back({kRobotNames[r],
                             "robots/armar3/armar3.urdf",
                             Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, kBaseZM)),
                             true,
                             {}});
      spec.sensors.push_back({kSensorNames[r], kRobotNames[r], "right_hand"});
      if (!full) break;
      spec.sensors.push_back({kIdleSensorNames[r], kRobotNames[r], "left_hand"});
    }
    if (!full) return spec;
    ContactMaterial material;
    material.friction = 0.6;
    if (human) {
      BodySpec hand;
      hand.name = "human_hand";
      hand.shape = BodyShape::kSphere;
      hand.radius_m = kHumanHandRadiusM;
      hand.mass_kg = c.human_hand_mass_kg;
      hand.X_WB.translation() = human_grasp_W;
      hand.material = material;
      spec.bodies.push_back(hand);
    }
    if (c.object == CarriedObject::kTable) {
      BodySpec table;
      table.name = "table";
      table.shape = BodyShape::kMesh;
      table.mesh_data = table_mesh;
      table.mass_kg = c.table_mass_kg;
      table.X_WB = X_WT0;
      table.material = material;
      spec.bodies.push_back(table);
      return spec;
    }
    // Wide enough that the carpet's edges lie well inside the table top: Bullet's soft-rigid
    // collision reads a sparse distance field of 0.25 m cells, which lets nodes near a box's edge
    // sink into it.
    const Eigen::Vector3d table_size(c.length_m + 2.0 * kBarLengthM, c.width_m + kTableMarginM,
                                     c.table_height_m);
    const PlanarPose tables[2] = {{}, {c.target_x_m, c.target_y_m, c.target_yaw_deg * kDegToRad}};
    const char* const table_names[2] = {"side_table", "target_table"};
    for (int t = 0; t < 2; ++t) {
      BodySpec table;
      table.name = table_names[t];
      table.size_m = table_size;
      table.mass_kg = 0.0;
      table.X_WB = Eigen::Translation3d(tables[t].x_m, tables[t].y_m, 0.5 * c.table_height_m) *
                   Eigen::AngleAxisd(tables[t].yaw_rad, Eigen::Vector3d::UnitZ());
      table.material = material;
      spec.bodies.push_back(table);
    }
    for (int r = 0; r < 2; ++r) {
      BodySpec bar;
      bar.name = kBarNames[r];
      bar.size_m = Eigen::Vector3d(kBarLengthM, c.width_m, kBarHeightM);
      bar.mass_kg = c.bar_mass_kg;
      bar.X_WB.translation() = Eigen::Vector3d((r == 0 ? -0.5 : 0.5) * c.length_m, 0.0,
                                               c.table_height_m + 0.5 * kBarHeightM + 0.0005);
      bar.material = material;
      spec.bodies.push_back(bar);
    }
    return spec;
  }

  ParamBinding<CarpetCarryConfig> binding_;
  TaskDescription description_;
};

}  // namespace

std::unique_ptr<Task> make_carpet_carry_task() { return std::make_unique<CarpetCarryTask>(); }

}  // namespace tandem
