// `box-carry`: ARMAR-III (fixed platform) carries a box, or the report's salad bowl, with both
// hands (report 2.1, Fig 2.2). Each arm has its own controller and its own discrete DMPs, one of
// the hand position and one of the hand orientation (a quaternion DMP), made from its own
// demonstration: reach to the object's side while turning the palm to face it, close in, lift,
// carry, set down. The demonstrations are made for a library of object widths and a Gaussian
// process over the library gives the DMP parameters for the scenario's width (the report's
// DMPstructure; `dmp.source=fit` fits the scenario's own demonstration instead). The second
// arm's demonstration lifts `demo.height_offset_m` higher and holds its hand
// `demo.distance_offset_m` further out, so uncoupled the arms end at different heights and
// distances and the object hangs tilted and strained. The arms couple through a virtual spring
// between the two hands (P2 eq 10) on their height difference and on their distance, each arm
// reading the other's hand only from the peer channel; `ilc` also learns the coupling term over
// epochs as a feed-forward on the phase (P3 eq 10: current-iteration ILC whose feedback is the
// spring term), `rrilc` learns it over the DMP's kernels by recursive regression within the
// epoch as well (P3 eq 11-15). The world is rebuilt every epoch; what was learned stays in the
// controllers. `grasp.mode=weld` welds the object to both hands once they are at its sides;
// `grasp.mode=friction` squeezes it between the palms and lets friction hold it. All epochs run
// in one episode loop, an epoch a window, each in its own world built before the loop.
//
// Metrics per epoch (`cycles`; the run's metrics are the last epoch's): `tilt_deg`, the angle
// between the object's z axis and W's z at the end of the hold after the carry (the object
// lifted and carried, Fig 2.2's "final position"), `max_tilt_deg` over lift, carry and hold,
// `height_diff_m` between the TCPs then, `distance_error_m` (the hands' distance against the
// grasp's), `internal_force_n`, the mean over lift, carry and hold of the squeeze along the
// hand-to-hand axis from the two wrist readings (positive: pressing the object),
// `box_target_error_m` and `box_dropped` (the object ends below the table top or further than
// `goal.target_m` from its target), `grasped`. Run-level: `epochs_to_converge` (first epoch with
// `tilt_deg` <= `goal.tilt_deg`, or epochs + 1) and `box_dropped_any_epoch`.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "tandem/core/format.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/primitives/coupling.hpp"
#include "tandem/primitives/discrete_dmp.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/primitives/gpr.hpp"
#include "tandem/primitives/ilc.hpp"
#include "tandem/primitives/orientation_dmp.hpp"
#include "tandem/primitives/recursive_learning.hpp"
#include "tandem/robots/ik.hpp"
#include "tandem/robots/robot_data.hpp"
#include "tandem/tasks/armar3_start.hpp"
#include "tandem/tasks/assets.hpp"
#include "tandem/tasks/bullet_arms.hpp"
#include "tandem/tasks/epoch_worlds.hpp"
#include "tandem/tasks/param_binding.hpp"
#include "tandem/tasks/random_streams.hpp"
#include "tandem/tasks/schema_pieces.hpp"
#include "tandem/tasks/task.hpp"

namespace tandem {

namespace {

enum class BoxController { kUncoupled, kFeedback, kIlc, kRrilc };

const ChoiceTable<BoxController> kControllers{{"ilc", BoxController::kIlc},
                                              {"rrilc", BoxController::kRrilc},
                                              {"fb", BoxController::kFeedback},
                                              {"uncoupled", BoxController::kUncoupled}};

enum class CarriedObject { kBox, kBowl };
const ChoiceTable<CarriedObject> kObjects{{"box", CarriedObject::kBox},
                                          {"bowl", CarriedObject::kBowl}};

enum class GraspMode { kWeld, kFriction };
const ChoiceTable<GraspMode> kGraspModes{{"weld", GraspMode::kWeld},
                                         {"friction", GraspMode::kFriction}};

enum class DmpSource { kLibrary, kFit };

enum class CouplingPoint { kMeasured, kDesired };
const ChoiceTable<CouplingPoint> kCouplingPoints{{"measured", CouplingPoint::kMeasured},
                                                 {"desired", CouplingPoint::kDesired}};
const ChoiceTable<DmpSource> kDmpSources{{"library", DmpSource::kLibrary},
                                         {"fit", DmpSource::kFit}};

// The demonstration library of the report's DMPstructure: the object widths whose
// demonstrations are fitted, the Gaussian process's inputs (box width; the bowl's diameter).
constexpr std::array<double, 3> kBoxLibraryWidths{0.24, 0.30, 0.40};
constexpr std::array<double, 3> kBowlLibraryDiameters{0.15, 0.18, 0.24};
// meshes/bowl.obj: a hemisphere of outer radius 0.09 m, its origin at the bottom.
constexpr double kBowlMeshRadius = 0.09;
// The table top's thickness [m].
constexpr double kTableTopThickness = 0.04;

struct BoxCarryConfig {
  WorldConfig world;
  int epochs = 0;
  CarriedObject object = CarriedObject::kBox;
  double box_width_m = 0.0;
  double box_depth_m = 0.0;
  double box_height_m = 0.0;
  double box_mass_kg = 0.0;
  double bowl_diameter_m = 0.0;
  double bowl_mass_kg = 0.0;
  double box_forward_m = 0.0;
  double box_down_m = 0.0;
  double box_side_m = 0.0;
  double box_friction = 0.0;
  double place_noise_m = 0.0;
  double hand_friction = 0.0;
  GraspMode grasp_mode = GraspMode::kWeld;
  double gap_m = 0.0;
  double grip_safety = 0.0;
  double grip_min_n = 0.0;
  double reach_s = 0.0;
  double close_s = 0.0;
  double hold_s = 0.0;
  double lift_s = 0.0;
  double carry_s = 0.0;
  double lower_s = 0.0;
  double rest_s = 0.0;
  double clearance_m = 0.0;
  double lift_m = 0.0;
  double height_offset_m = 0.0;
  double distance_offset_m = 0.0;
  double carry_x_m = 0.0;
  double carry_y_m = 0.0;
  double hip_yaw_deg = 0.0;
  DmpSource dmp_source = DmpSource::kLibrary;
  int kernels = 0;
  int orientation_kernels = 0;
  double height_spring_n_per_m = 0.0;
  double distance_spring_n_per_m = 0.0;
  double coupling_gain_m_per_n = 0.0;
  bool predict_peer = true;
  CouplingPoint coupling_point = CouplingPoint::kMeasured;
  int ilc_samples = 0;
  double ilc_q = 0.0;
  double ilc_learning_gain = 0.0;
  int ilc_delay = 0;
  double rrilc_q = 0.0;
  double rrilc_learning_gain = 0.0;
  int rrilc_delay = 0;
  double rrilc_forgetting = 0.0;
  double rrilc_covariance = 0.0;
  ImpedanceConfig impedance;
  PeerChannelParams channel;
  double grasp_tolerance_m = 0.0;
  double reach_tolerance_m = 0.0;
  double goal_tilt_deg = 0.0;
  double goal_target_m = 0.0;
};

ParamBinding<BoxCarryConfig> make_binding() {
  using C = BoxCarryConfig;
  const auto positive = ParamRange::positive();
  const ParamRange seconds{0.0, 60.0, true, false};
  ParamBinding<C> b;
  b.include(&C::world, world_binding(WorldConfig{1e-3, 10, 500.0}, true));
  b.integer("epochs", &C::epochs, 8, ParamRange::closed(1, 100),
            "episodes, the world rebuilt for each; ILC learns from one to the next");
  b.choice("object", &C::object, kObjects, CarriedObject::kBox,
           "what is carried: the box, or the salad bowl of the report's scenario 1 "
           "(meshes/bowl.obj), each hand on its rim");
  b.real("box.width_m", &C::box_width_m, 0.30, ParamRange::closed(0.1, 0.8), "m",
         "box size between the hands (along y of W)");
  b.real("box.depth_m", &C::box_depth_m, 0.20, ParamRange::closed(0.05, 0.5), "m",
         "box size along x of W");
  b.real("box.height_m", &C::box_height_m, 0.15, ParamRange::closed(0.05, 0.5), "m",
         "box size along z of W");
  b.real("box.mass_kg", &C::box_mass_kg, 2.0, {0.0, 20.0, true, true}, "kg", "box mass");
  b.real("bowl.diameter_m", &C::bowl_diameter_m, 0.18, ParamRange::closed(0.1, 0.5), "m",
         "bowl outer diameter (the mesh scaled uniformly; its height is half of it)");
  b.real("bowl.mass_kg", &C::bowl_mass_kg, 1.0, {0.0, 20.0, true, true}, "kg",
         "bowl mass with its salad");
  b.real("box.forward_m", &C::box_forward_m, 0.10, ParamRange::closed(-0.3, 0.6), "m",
         "object centre ahead (x of W) of the midpoint of the hands' start positions");
  b.real("box.side_m", &C::box_side_m, -0.05, ParamRange::closed(-0.6, 0.6), "m",
         "object centre this far along y of W from the midpoint of the hands' start positions");
  b.real("box.down_m", &C::box_down_m, 0.0, ParamRange::closed(-0.3, 0.4), "m",
         "grasp height below the midpoint of the hands' start positions");
  b.real("box.friction", &C::box_friction, 0.6, ParamRange::closed(0.0, 2.0), "",
         "friction of the object and the table");
  b.real("box.place_noise_m", &C::place_noise_m, 0.0, ParamRange::closed(0.0, 0.03), "m",
         "each epoch the object stands this far (at most; uniform per horizontal axis, seeded: "
         "the init stream) from where the demonstrations expect it, as placed again by hand; "
         "the robot is not told");
  b.real("hand.friction", &C::hand_friction, 1.0, ParamRange::closed(0.0, 2.0), "",
         "friction of the robot's links (the palms' rubber pads); Bullet multiplies it with the "
         "object's, so the default palm on the default box grips at 0.6");
  b.choice("grasp.mode", &C::grasp_mode, kGraspModes, GraspMode::kWeld,
           "weld: the object is welded to both hands at the contact pose; friction: the palms "
           "squeeze it and friction holds it");
  b.real("phase.reach_s", &C::reach_s, 1.2, seconds, "s",
         "demonstration: hands from their start to beside the object, `grasp.clearance_m` out, "
         "palms turning to face it");
  b.real("phase.close_s", &C::close_s, 0.6, seconds, "s",
         "demonstration: hands close in on the object's sides");
  b.real("phase.hold_s", &C::hold_s, 0.3, seconds, "s",
         "demonstration: hands still at the object's sides (the grasp is made then)");
  b.real("phase.lift_s", &C::lift_s, 1.0, seconds, "s", "demonstration: lift");
  b.real("phase.carry_s", &C::carry_s, 1.6, seconds, "s",
         "demonstration: carry, then held still as long as `phase.hold_s`");
  b.real("phase.lower_s", &C::lower_s, 1.0, seconds, "s", "demonstration: set the object down");
  b.real("phase.rest_s", &C::rest_s, 0.4, seconds, "s",
         "after the demonstration: the object is released and rests on the table");
  b.real("grasp.clearance_m", &C::clearance_m, 0.04, ParamRange::closed(0.0, 0.2), "m",
         "hands approach this far outside the object's sides before closing in");
  b.real("grasp.gap_m", &C::gap_m, 0.002, ParamRange::closed(-0.02, 0.05), "m",
         "weld: the palms stop this far from the object's sides (negative: they press in)");
  b.real("grasp.safety_factor", &C::grip_safety, 2.0, ParamRange::closed(1.0, 10.0), "",
         "friction: each palm presses the object with this many times the force that friction "
         "needs to hold its weight, safety m g / (2 mu), mu = hand.friction times box.friction; "
         "the hand's demonstration reaches that force over impedance.stiffness_xy_n_per_m inside "
         "the object's side");
  b.real("grasp.min_force_n", &C::grip_min_n, 30.0, ParamRange::closed(0.0, 500.0), "N",
         "friction: each palm presses at least this hard, whatever the weight (a light object "
         "still has to resist being turned in the palms)");
  b.real("grasp.tolerance_m", &C::grasp_tolerance_m, 0.03, positive, "m",
         "weld: a hand is at the object when its TCP is this close to its grasp point");
  b.real("reach.tolerance_m", &C::reach_tolerance_m, 0.005, positive, "m",
         "before the run each hand's waypoints are solved by inverse kinematics; a waypoint "
         "missed by more than this refuses the scenario, naming the parameter and its limit");
  b.real("demo.lift_m", &C::lift_m, 0.05, ParamRange::closed(0.0, 0.4), "m",
         "the first (right) arm's demonstration lifts the object this much");
  b.real("demo.height_offset_m", &C::height_offset_m, 0.16, ParamRange::closed(-0.2, 0.2), "m",
         "the second (left) arm's demonstration lifts this much higher (back to level when it "
         "sets the object down)");
  b.real("demo.distance_offset_m", &C::distance_offset_m, 0.02, ParamRange::closed(-0.1, 0.1), "m",
         "the second (left) arm's demonstration holds its hand this much further out during the "
         "lift and carry (back when it sets the object down)");
  b.real("carry.x_m", &C::carry_x_m, 0.0, ParamRange::closed(-0.8, 0.8), "m", "carry along x of W");
  b.real("carry.y_m", &C::carry_y_m, 0.2, ParamRange::closed(-0.8, 0.8), "m",
         "carry along y of W (sideways)");
  b.real("carry.hip_yaw_deg", &C::hip_yaw_deg, 0.0, ParamRange::closed(-60.0, 60.0), "deg",
         "the torso turns this much about its hip yaw during the carry (minimum jerk; its joint "
         "servo, not the arms, drives it), bringing the shoulders along; the hands' DMPs are in W");
  b.choice("dmp.source", &C::dmp_source, kDmpSources, DmpSource::kLibrary,
           "library: a Gaussian process over DMPs fitted for a library of widths (box 0.24, "
           "0.30, 0.40 m; bowl 0.15, 0.18, 0.24 m) gives the DMPs; fit: the DMPs are fitted to "
           "the scenario's own demonstration");
  b.integer("dmp.kernels", &C::kernels, 60, ParamRange::closed(2, 400),
            "Gaussian kernels per position DMP DOF");
  b.integer("dmp.orientation_kernels", &C::orientation_kernels, 20, ParamRange::closed(2, 400),
            "Gaussian kernels per rotation axis of the orientation DMP");
  b.real("spring.height_n_per_m", &C::height_spring_n_per_m, 1000.0, positive, "N/m",
         "virtual spring between the two hand heights, k of P2 eq 10 (rest: level)");
  b.real("spring.distance_n_per_m", &C::distance_spring_n_per_m, 1000.0, positive, "N/m",
         "virtual spring on the hands' horizontal distance, P2 eq 10 (rest: the grasp's)");
  b.real("coupling.gain_m_per_n", &C::coupling_gain_m_per_n, 0.01, ParamRange::closed(0.0, 10.0),
         "m/N", "velocity coupling C = gain F_spring on each DMP (P2 eq 7)");
  b.choice("coupling.distance_on", &C::coupling_point, kCouplingPoints, CouplingPoint::kMeasured,
           "the distance spring acts between the hands as sensed, or between the hand positions "
           "the two DMPs command (which shows the strain a rigid grasp hides from the sensed "
           "distance); the height spring always acts on the sensed TCPs");
  b.flag("coupling.predict", &C::predict_peer, true,
         "extrapolate the peer's hand over the message's age with the velocity it sent");
  b.integer("ilc.samples", &C::ilc_samples, 200, ParamRange::closed(2, 100000),
            "ILC grid points over the episode (P3 eq 9-10)");
  b.real("ilc.q", &C::ilc_q, 0.99, {0.0, 1.0, true, true}, "", "ILC robustness filter Q");
  b.real("ilc.learning_gain_m_per_n", &C::ilc_learning_gain, 0.01, ParamRange::closed(0.0, 10.0),
         "m/N", "ILC learning gain L on the spring force (P3 eq 9)");
  b.integer("ilc.delay_samples", &C::ilc_delay, 3, ParamRange::closed(0, 100),
            "ILC lead d in grid points of the error used for learning");
  b.real("rrilc.q", &C::rrilc_q, 0.998, {0.0, 1.0, true, false}, "", "RRILC robustness filter Q");
  b.real("rrilc.learning_gain_m_per_n", &C::rrilc_learning_gain, 0.003,
         ParamRange::closed(0.0, 10.0), "m/N", "RRILC learning gain L (P3 eq 14)");
  b.integer("rrilc.delay_samples", &C::rrilc_delay, 50, ParamRange::closed(0, 1000),
            "RRILC delay d in control ticks between a sample and its update (P3 eq 14)");
  b.real("rrilc.forgetting", &C::rrilc_forgetting, 1.0, {0.0, 1.0, true, false}, "",
         "RRILC forgetting factor lambda of the RLS (P3 eq 15)");
  b.real("rrilc.covariance_reset", &C::rrilc_covariance, 10.0, positive, "",
         "RRILC covariance reset to this times I each epoch (P3)");
  b.include(&C::impedance, impedance_binding("impedance", {1000.0, 1000.0, 100.0, 80.0, 2.0, 5.0}));
  b.include(&C::channel, channel_binding());
  b.real("goal.tilt_deg", &C::goal_tilt_deg, 1.0, positive, "deg",
         "goal: the object's tilt at the end of the carry, last epoch, is at most this");
  b.real("goal.target_m", &C::goal_target_m, 0.10, positive, "m",
         "the object counts as dropped when it ends further than this from its target (or "
         "below the table top)");
  return b;
}

// The timeline of the demonstrations and of an episode [s from the start].
struct Timeline {
  double closed_s = 0.0;   // hands at the box's sides
  double lift_at_s = 0.0;  // lift begins
  double carried_s = 0.0;  // carry done
  double settled_s = 0.0;  // carry hold done: tilt and height difference are measured here
  double lowered_s = 0.0;  // box set down: released
  double end_s = 0.0;

  explicit Timeline(const BoxCarryConfig& c) {
    closed_s = c.reach_s + c.close_s;
    lift_at_s = closed_s + c.hold_s;
    carried_s = lift_at_s + c.lift_s + c.carry_s;
    settled_s = carried_s + c.hold_s;
    lowered_s = settled_s + c.lower_s;
    end_s = lowered_s + c.rest_s;
  }
};

double minimum_jerk_blend(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

// What one arm's demonstration is made of: its start, where it holds the object, and how its
// demonstration differs from the first arm's (higher, further out).
struct ArmWaypoints {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_start = Eigen::Quaterniond::Identity();
  Eigen::Vector3d grasp = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_grasp = Eigen::Quaterniond::Identity();
  Eigen::Vector3d outward = Eigen::Vector3d::Zero();  // from the object's side to the hand
  double extra_lift_m = 0.0;
  double extra_out_m = 0.0;
};

// One arm's demonstration, sampled every dt_s from 0 to lowered_s.
struct ArmDemonstration {
  Eigen::MatrixXd positions;         // T x 3, TCP in W [m]
  Eigen::MatrixXd quaternions_wxyz;  // T x 4, TCP orientation in W
};

// The TCP waypoints of the demonstration: start -> pre-grasp -> grasp -> (hold) -> lifted ->
// carried -> (hold) -> set down, joined by minimum-jerk segments; the orientation turns from
// the start to the grasp's over the reach (minimum-jerk slerp) and is held after it.
ArmDemonstration demonstration(const BoxCarryConfig& c, const Timeline& tl, const ArmWaypoints& w,
                               double dt_s) {
  struct Via {
    double t_s;
    Eigen::Vector3d p;
  };
  const Eigen::Vector3d carry(c.carry_x_m, c.carry_y_m, 0.0);
  const Eigen::Vector3d lifted =
      w.grasp + Eigen::Vector3d(0.0, 0.0, c.lift_m + w.extra_lift_m) + w.extra_out_m * w.outward;
  const Via via[] = {{0.0, w.start},
                     {c.reach_s, w.grasp + c.clearance_m * w.outward},
                     {tl.closed_s, w.grasp},
                     {tl.lift_at_s, w.grasp},
                     {tl.lift_at_s + c.lift_s, lifted},
                     {tl.carried_s, lifted + carry},
                     {tl.settled_s, lifted + carry},
                     {tl.lowered_s, w.grasp + carry}};
  const int samples = static_cast<int>(std::lround(tl.lowered_s / dt_s)) + 1;
  ArmDemonstration demo{Eigen::MatrixXd(samples, 3), Eigen::MatrixXd(samples, 4)};
  std::size_t segment = 1;
  for (int i = 0; i < samples; ++i) {
    const double t = std::min(i * dt_s, tl.lowered_s);
    while (segment + 1 < std::size(via) && t > via[segment].t_s) ++segment;
    const Via& a = via[segment - 1];
    const Via& b = via[segment];
    const double span = b.t_s - a.t_s;
    const double blend = span > 0.0 ? minimum_jerk_blend((t - a.t_s) / span) : 1.0;
    demo.positions.row(i) = (a.p + blend * (b.p - a.p)).transpose();
    const Eigen::Quaterniond q = w.q_start.slerp(minimum_jerk_blend(t / c.reach_s), w.q_grasp);
    demo.quaternions_wxyz.row(i) << q.w(), q.x(), q.y(), q.z();
  }
  return demo;
}

// ARMAR-III's hand collider: a 0.08 x 0.04 x 0.14 m box (thin along the hand's y: the palm's
// normal) centred 0.06 m from the TCP along the hand's z.
const Eigen::Vector3d kHandHalfExtent(0.04, 0.02, 0.07);
const Eigen::Vector3d kHandCentreFromTcp_T(0.0, 0.0, 0.06);

// The hand's orientation with its palm facing the object's side: the start orientation R_WT0
// turned by the smallest rotation that brings the palm's normal (the hand's y axis, either sign)
// onto -outward.
Eigen::Quaterniond palm_facing(const Eigen::Matrix3d& R_WT0, const Eigen::Vector3d& outward) {
  Eigen::Vector3d normal = R_WT0.col(1);
  if (normal.dot(-outward) < 0.0) normal = -normal;
  const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(normal, -outward);
  return (turn * Eigen::Quaterniond(R_WT0)).normalized();
}

// Half the extent along `axis` (unit, in W) of the hand collider oriented as R_WT, measured from
// the TCP: the distance from the TCP to the hand's face towards +axis or -axis.
double hand_half_extent_m(const Eigen::Matrix3d& R_WT, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d axis_T = R_WT.transpose() * axis;
  return std::abs(axis_T.dot(kHandCentreFromTcp_T)) + axis_T.cwiseAbs().dot(kHandHalfExtent);
}

// The object's mass [kg]: the box's or the bowl's.
double object_mass_kg(const BoxCarryConfig& c) {
  return c.object == CarriedObject::kBox ? c.box_mass_kg : c.bowl_mass_kg;
}

// Friction grasp: the grip's friction coefficient (Bullet's is the product of the two
// colliders') and the normal force each palm presses with, `grasp.safety_factor` times what
// friction needs to carry the weight, N = s m g / (2 mu), and at least `grasp.min_force_n`.
double grip_friction(const BoxCarryConfig& c) { return c.hand_friction * c.box_friction; }
double grip_force_n(const BoxCarryConfig& c) {
  const double g = WorldParams().gravity_W.norm();
  return std::max(c.grip_min_n, c.grip_safety * object_mass_kg(c) * g / (2.0 * grip_friction(c)));
}

// How far inside the object's side each hand's demonstration reaches so that the impedance
// presses the palm with grip_force_n(). A 2 kg box at mu 0.6 and safety 2: 32.7 N, 3.3 cm at
// 1000 N/m.
double squeeze_depth_m(const BoxCarryConfig& c) {
  return grip_force_n(c) / c.impedance.stiffness_xy_n_per_m;
}

// Where the hands hold an object whose palm faces are `width_m` apart: arm 0 (the right arm,
// at -y) and arm 1 (the left). The grasp height is `middle`, the midpoint of the hands' start
// positions moved by box.forward_m, box.side_m and -box.down_m.
struct GraspPlan {
  Eigen::Vector3d middle = Eigen::Vector3d::Zero();
  std::array<ArmWaypoints, 2> arm;
};

GraspPlan plan_grasp(const BoxCarryConfig& c, const std::array<Eigen::Isometry3d, 2>& X_WTcp0,
                     double width_m) {
  GraspPlan plan;
  plan.middle = 0.5 * (X_WTcp0[0].translation() + X_WTcp0[1].translation()) +
                Eigen::Vector3d(c.box_forward_m, c.box_side_m, -c.box_down_m);
  // Welded, the palm stops the gap short of the side; squeezed, the demonstration reaches
  // inside it so that the impedance presses the palm on it.
  const double face_offset_m = c.grasp_mode == GraspMode::kWeld ? c.gap_m : -squeeze_depth_m(c);
  for (int a = 0; a < 2; ++a) {
    ArmWaypoints& w = plan.arm[static_cast<std::size_t>(a)];
    w.outward = Eigen::Vector3d(0.0, a == 0 ? -1.0 : 1.0, 0.0);
    w.start = X_WTcp0[static_cast<std::size_t>(a)].translation();
    w.q_start = Eigen::Quaterniond(X_WTcp0[static_cast<std::size_t>(a)].linear()).normalized();
    w.q_grasp = palm_facing(X_WTcp0[static_cast<std::size_t>(a)].linear(), w.outward);
    const double half_hand_m = hand_half_extent_m(w.q_grasp.toRotationMatrix(), w.outward);
    w.grasp = plan.middle + (0.5 * width_m + half_hand_m + face_offset_m) * w.outward;
    w.extra_lift_m = a == 1 ? c.height_offset_m : 0.0;
    w.extra_out_m = a == 1 ? c.distance_offset_m : 0.0;
  }
  return plan;
}

// The object's grasp width (between the palms' faces): the box's width or the bowl's diameter.
double object_width_m(const BoxCarryConfig& c) {
  return c.object == CarriedObject::kBox ? c.box_width_m : c.bowl_diameter_m;
}

// The object's frame and base relative to the grasp height: the box's frame is at its centre,
// the bowl's at its bottom, held 0.2 of its radius below the rim.
double object_base_below_grasp_m(const BoxCarryConfig& c) {
  return c.object == CarriedObject::kBox ? 0.5 * c.box_height_m : 0.4 * c.bowl_diameter_m;
}
Eigen::Vector3d object_frame_W(const BoxCarryConfig& c, const Eigen::Vector3d& middle) {
  if (c.object == CarriedObject::kBox) return middle;
  return middle - Eigen::Vector3d(0.0, 0.0, object_base_below_grasp_m(c));
}

// One arm's controller: a 3-DOF discrete DMP of its TCP position and a quaternion DMP of its
// TCP orientation, both in W, under Cartesian impedance. Coupled, the virtual spring between the
// hands (P2 eq 10) gives two forces from its own TCP p and the peer's p' (from the peer's last
// message): on the height, F_h = k_h (z' - z + h0), and on the horizontal distance
// d = |p' - p|_xy, F_d = k_d (d - d0) along u = (p' - p)_xy / d. While the hands hold the object
// by the task's timeline (from the end of the grasp's hold to setting down) the rest lengths h0
// and d0 are the height difference z - z' and the distance measured when the hold ends: the
// relative pose that the object fixes once they hold it; before, the height spring rests at
// level and the distance spring is off. The DMP's
// velocity coupling is C = (c_d u, c_h) with (c_h, c_d) = gain (F_h, F_d) for `fb`, the ILC's
// u = gain e + s(phase) for `ilc` (P3 eq 10) and the RRILC's u = gain e + sigma(x) over the
// DMP's kernels for `rrilc` (P3 eq 11-15), the spring forces as the errors.
class CarryController final : public ArmController {
 public:
  CarryController(const BoxCarryConfig& c, BoxController kind, DiscreteDmp dmp,
                  OrientationDmp orientation, const Timeline& timeline, double dt_s)
      : c_(c),
        kind_(kind),
        dt_s_(dt_s),
        hold_from_s_(timeline.lift_at_s),
        hold_until_s_(timeline.lowered_s),
        dmp_(std::move(dmp)),
        state_(dmp_.initial_state()),
        workspace_(dmp_.make_workspace()),
        orientation_(std::move(orientation)),
        orientation_state_(orientation_.initial_state()),
        orientation_workspace_(orientation_.make_workspace()),
        activation_(dmp_.kernels()),
        velocity_coupling_(Eigen::VectorXd::Zero(3)),
        no_acceleration_coupling_(Eigen::VectorXd::Zero(3)),
        error_(Eigen::VectorXd::Zero(2)),
        learned_(Eigen::VectorXd::Zero(2)),
        ilc_(2, ilc_params(c)),
        rrilc_(dmp_.kernels(), 2, rrilc_params(c)) {
    height_spring_.stiffness_n_per_m = c.height_spring_n_per_m;
    height_spring_.rest_distance_m = 0.0;
  }

  static IlcParams ilc_params(const BoxCarryConfig& c) {
    IlcParams p;
    p.samples = c.ilc_samples;
    p.q = c.ilc_q;
    p.learning_gain = c.ilc_learning_gain;
    p.feedback_gain = c.coupling_gain_m_per_n;
    p.delay_samples = c.ilc_delay;
    return p;
  }
  static RecursiveLearningParams rrilc_params(const BoxCarryConfig& c) {
    RecursiveLearningParams p;
    p.q = c.rrilc_q;
    p.learning_gain = c.rrilc_learning_gain;
    // The spring feedback is added outside the regression (u = gain e + sigma): the RLS learns
    // the feed-forward only, so that its leak Q does not multiply the feedback gain.
    p.feedback_gain = 0.0;
    p.delay_samples = c.rrilc_delay;
    p.forgetting = c.rrilc_forgetting;
    p.covariance_reset = c.rrilc_covariance;
    return p;
  }

  // A new epoch: the DMPs from their start; what was learned stays (RRILC's covariance is
  // reset, as P3 does each cycle).
  void begin_epoch() {
    // In place: a new state would allocate in the loop.
    state_.y = dmp_.start();
    state_.z.setZero();
    state_.x = 1.0;
    orientation_state_ = orientation_.initial_state();
    error_.setZero();
    learned_.setZero();
    if (kind_ == BoxController::kRrilc) rrilc_.start_cycle();
  }
  // The epoch ended: the learners learn from it.
  void end_epoch() {
    if (kind_ == BoxController::kIlc) ilc_.finish_trial();
    if (kind_ == BoxController::kRrilc) rrilc_.finish_trial();
  }

  // The peer also hears the hand position this arm's DMP commands.
  void make_message(const ArmObservation& o, PeerMessage& message) const override {
    ArmController::make_message(o, message);
    message.p_WD_W = state_.y;
  }

  void step(const ArmObservation& o, const PeerMessage* peer, ArmCommand& command) override {
    tcp_W_ = o.X_WTcp.translation();
    const bool desired_distance = c_.coupling_point == CouplingPoint::kDesired;
    F_env_W_ = o.F_env_W.head<3>();
    error_.setZero();
    const bool coupled = kind_ != BoxController::kUncoupled;
    // A message sent before this epoch began comes from the previous epoch's world.
    const double epoch_start_s = o.time_s - static_cast<double>(o.window_tick) * dt_s_;
    if (coupled && peer != nullptr && peer->sent_time_s >= epoch_start_s - 1e-9) {
      // The message is latency old: with prediction, the peer's hand now is extrapolated with
      // the velocity it sent.
      const double age_s = c_.predict_peer ? o.time_s - peer->sent_time_s : 0.0;
      const Eigen::Vector3d p_peer = peer->p_WC_W + age_s * peer->v_WC_W;
      // The distance spring's ends: the sensed TCPs (the peer's extrapolated), or the commanded
      // hand positions (the peer's as it sent it).
      const Eigen::Vector2d to_peer = desired_distance
                                          ? Eigen::Vector2d((peer->p_WD_W - state_.y).head<2>())
                                          : Eigen::Vector2d((p_peer - tcp_W_).head<2>());
      const double distance_m = to_peer.norm();
      const double epoch_time_s = static_cast<double>(o.window_tick) * dt_s_;
      const bool holding = epoch_time_s >= hold_from_s_ && epoch_time_s < hold_until_s_;
      if (!holding) {
        rest_distance_m_ = -1.0;
        height_spring_.rest_distance_m = 0.0;
      } else if (rest_distance_m_ < 0.0) {
        // The object fixes the hands' relative pose once they hold it: the springs' rest
        // lengths are what they are then.
        rest_distance_m_ = distance_m;
        height_spring_.rest_distance_m = tcp_W_.z() - p_peer.z();
      }
      error_[0] = peer_spring_force_n(height_spring_, tcp_W_.z(), p_peer.z());
      if (holding && distance_m > 1e-9) {
        to_peer_ = to_peer / distance_m;
        error_[1] = c_.distance_spring_n_per_m * (distance_m - rest_distance_m_);
      }
    }
    // The springs' forces are the errors of the coupling (their desired values are 0).
    switch (kind_) {
      case BoxController::kUncoupled:
        learned_.setZero();
        break;
      case BoxController::kFeedback:
        learned_ = c_.coupling_gain_m_per_n * error_;
        break;
      case BoxController::kIlc:
        ilc_.step(o.window_phase, error_, learned_);
        break;
      case BoxController::kRrilc:
        dmp_.basis().evaluate(state_.x, activation_);
        rrilc_.step(activation_, error_, learned_);
        learned_ += c_.coupling_gain_m_per_n * error_;
        break;
    }
    velocity_coupling_[0] = learned_[1] * to_peer_.x();
    velocity_coupling_[1] = learned_[1] * to_peer_.y();
    velocity_coupling_[2] = learned_[0];
    dmp_.step(state_, dt_s_, workspace_, velocity_coupling_, no_acceleration_coupling_);
    orientation_.step(orientation_state_, dt_s_, orientation_workspace_);
    command.mode = CommandMode::kImpedance;
    command.X_WT.linear() = orientation_state_.q_WB.toRotationMatrix();
    command.X_WT.translation() = state_.y;
    command.V_WT_W.head<3>() = (state_.z + velocity_coupling_) / dmp_.tau_s();
    command.V_WT_W.tail<3>() = orientation_.angular_velocity_W(orientation_state_);
    c_.impedance.apply(command);
  }

  const Eigen::Vector3d& tcp_W() const { return tcp_W_; }
  const Eigen::Vector3d& F_env_W() const { return F_env_W_; }
  const Eigen::VectorXd& desired_W() const { return state_.y; }
  double height_spring_n() const { return error_[0]; }
  double distance_spring_n() const { return error_[1]; }
  double height_coupling() const { return learned_[0]; }
  double distance_coupling() const { return learned_[1]; }

 private:
  const BoxCarryConfig& c_;
  BoxController kind_;
  double dt_s_;
  double rest_distance_m_ = -1.0;  // d0, measured when the hold begins; -1 before
  double hold_from_s_;
  double hold_until_s_;
  DiscreteDmp dmp_;
  DiscreteDmpState state_;
  DiscreteDmpWorkspace workspace_;
  OrientationDmp orientation_;
  OrientationDmpState orientation_state_;
  OrientationDmpWorkspace orientation_workspace_;
  BasisActivation activation_;
  Eigen::VectorXd velocity_coupling_;
  Eigen::VectorXd no_acceleration_coupling_;
  Eigen::VectorXd error_;    // (F_h, F_d) [N]
  Eigen::VectorXd learned_;  // (c_h, c_d) [m]
  Eigen::Vector2d to_peer_ = Eigen::Vector2d::Zero();
  Ilc ilc_;
  RecursiveLearning rrilc_;
  VirtualSpringParams height_spring_;
  Eigen::Vector3d tcp_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d F_env_W_ = Eigen::Vector3d::Zero();
};

double tilt_deg(const Eigen::Isometry3d& X_WBox) {
  const double cosine = std::clamp(X_WBox.linear()(2, 2), -1.0, 1.0);
  return std::acos(cosine) * 180.0 / std::numbers::pi;
}

// Each epoch world's two hand grasps of the object (0 right, 1 left), prepared before the loop
// so that grasping and releasing during the run allocate nothing.
using BoxWorlds = EpochWorlds<std::array<GraspHandle, 2>>;

// One epoch's grasp, trace and metrics. Welded, the grasp is made at the first tick after the
// hands closed in on the object at which both TCPs are within tolerance of their grasp points,
// and released when the object is set down. Squeezed, the object is held while both palms touch
// it, and the hands open when it is set down.
class BoxCarryHooks final : public EpisodeHooks {
 public:
  BoxCarryHooks(TraceRecorder& trace, const BoxCarryConfig& c, double dt_s, BoxWorlds& worlds,
                CarryController& right, CarryController& left, const GraspPlan& plan,
                const std::string& object, const Eigen::Vector3d& target, double table_top_z_m,
                DofIndex hip, double hip_start_rad)
      : trace_(trace),
        hip_(hip),
        hip_start_rad_(hip_start_rad),
        c_(c),
        timeline_(c),
        dt_s_(dt_s),
        worlds_(worlds),
        arm_{&right, &left},
        grasp_point_{plan.arm[0].grasp, plan.arm[1].grasp},
        object_(object),
        target_(target),
        table_top_z_m_(table_top_z_m),
        cycles_(worlds.epochs(),
                {"tilt_deg", "max_tilt_deg", "height_diff_m", "distance_error_m",
                 "internal_force_n", "box_target_error_m", "box_dropped", "grasped"}) {
    const char* names[2] = {"right", "left"};
    for (int a = 0; a < 2; ++a) {
      const std::string p = names[a];
      col_[a][0] = trace.add_column(p + "_tcp_x_m");
      col_[a][1] = trace.add_column(p + "_tcp_y_m");
      col_[a][2] = trace.add_column(p + "_tcp_z_m");
      col_[a][3] = trace.add_column(p + "_desired_x_m");
      col_[a][4] = trace.add_column(p + "_desired_y_m");
      col_[a][5] = trace.add_column(p + "_desired_z_m");
      col_[a][6] = trace.add_column(p + "_height_spring_n");
      col_[a][7] = trace.add_column(p + "_distance_spring_n");
      col_[a][8] = trace.add_column(p + "_height_coupling_m");
      col_[a][9] = trace.add_column(p + "_distance_coupling_m");
    }
    col_epoch_ = trace.add_column("epoch");
    col_hip_ = trace.add_column("hip_yaw_target_rad");
    col_tilt_ = trace.add_column("tilt_deg");
    col_box_x_ = trace.add_column("box_x_m");
    col_box_y_ = trace.add_column("box_y_m");
    col_box_z_ = trace.add_column("box_z_m");
    col_roll_ = trace.add_column("box_roll_deg");
    col_pitch_ = trace.add_column("box_pitch_deg");
    col_squeeze_ = trace.add_column("internal_force_n");
    col_held_ = trace.add_column("held");
  }

  // Before each epoch: its world and the controllers from the start.
  void begin_epoch() {
    epoch_ = worlds_.epoch();
    world_ = &worlds_.current();
    for (CarryController* arm : arm_) arm->begin_epoch();
    grasps_[0] = worlds_.extra()[0];
    grasps_[1] = worlds_.extra()[1];
    held_ = false;
    ever_held_ = false;
    lost_ = false;
    released_ = false;
    max_tilt_deg_ = 0.0;
    squeeze_.clear();
    tilt_at_settled_ = std::numeric_limits<double>::quiet_NaN();
    height_diff_at_settled_ = std::numeric_limits<double>::quiet_NaN();
    distance_error_at_settled_ = std::numeric_limits<double>::quiet_NaN();
    rest_distance_m_ = -1.0;
    robot_ = world_->scene().robot("armar");
    box_ = world_->scene().body(object_);
    const MultiBody& mb = world_->scene().world().multibody(robot_);
    hand_link_[0] = mb.link_index("right_hand");
    hand_link_[1] = mb.link_index("left_hand");
  }

  Status after_tick(const ArmObservation& first_arm, bool recording) override {
    World& w = world_->scene().world();
    const double t = static_cast<double>(first_arm.window_tick) * dt_s_;
    // The torso turns during the carry, held by its own joint servo.
    const double carry_from_s = timeline_.lift_at_s + c_.lift_s;
    const double hip_rad = hip_start_rad_ + c_.hip_yaw_deg * std::numbers::pi / 180.0 *
                                                minimum_jerk_blend((t - carry_from_s) / c_.carry_s);
    world_->set_hold_target(0, hip_, hip_rad);
    // The object's pose after the last physics step (grasps made or released below move nothing).
    const Eigen::Isometry3d X_WBox = w.body_pose(box_);
    if (c_.grasp_mode == GraspMode::kWeld) {
      if (!held_ && !released_ && t >= timeline_.closed_s && t < timeline_.lift_at_s + c_.lift_s) {
        bool at_box = true;
        for (int a = 0; a < 2; ++a) {
          at_box = at_box && (arm_[a]->tcp_W() - grasp_point_[a]).norm() <= c_.grasp_tolerance_m;
        }
        if (at_box) {
          for (int a = 0; a < 2; ++a) w.engage(grasps_[a]);
          held_ = true;
          ever_held_ = true;
        }
      }
      if (held_ && t >= timeline_.lowered_s) {
        for (int a = 0; a < 2; ++a) w.release(grasps_[a]);
        held_ = false;
        released_ = true;
      }
    } else if (!released_ && t >= timeline_.closed_s) {
      // Squeezed: held while both palms touch the object, until it is set down. From the end of
      // the lift to the end of the hold after the carry (before the lowering brings it back) the
      // object must be off the table (its bottom at least half the lift above the top):
      // one that slipped out is lost for the epoch, and palms that touch it again on the table
      // do not carry it.
      bool touching = true;
      for (int a = 0; a < 2; ++a) {
        touching =
            touching && w.contact_between(BodyRef(robot_, hand_link_[a]), box_).num_points > 0;
      }
      const bool on_table = object_bottom_z_m(X_WBox) < table_top_z_m_ + 0.5 * c_.lift_m;
      if (ever_held_ && c_.lift_m > 0.0 && t >= carry_from_s && t < timeline_.settled_s &&
          on_table) {
        lost_ = true;
      }
      held_ = touching && !lost_ && t < timeline_.lowered_s;
      ever_held_ = ever_held_ || held_;
      if (t >= timeline_.lowered_s) released_ = true;
    }
    const double tilt = tilt_deg(X_WBox);
    // The hands' distance when the hold ends, as the controllers' springs take it.
    if (rest_distance_m_ < 0.0 && t >= timeline_.lift_at_s) {
      rest_distance_m_ = (arm_[1]->tcp_W() - arm_[0]->tcp_W()).head<2>().norm();
    }
    // Squeeze along the hand-to-hand axis: each hand's push on the box towards the other.
    const Eigen::Vector3d axis = (arm_[1]->tcp_W() - arm_[0]->tcp_W()).normalized();
    const double squeeze = 0.5 * (arm_[0]->F_env_W().dot(axis) - arm_[1]->F_env_W().dot(axis));
    const bool carrying = held_ && t >= timeline_.lift_at_s && t < timeline_.settled_s;
    if (carrying) squeeze_.add(squeeze);
    if (held_ && t >= timeline_.lift_at_s && t <= timeline_.settled_s) {
      max_tilt_deg_ = std::max(max_tilt_deg_, tilt);
    }
    if (held_ && std::isnan(tilt_at_settled_) && t >= timeline_.settled_s) {
      tilt_at_settled_ = tilt;
      height_diff_at_settled_ = std::abs(arm_[1]->tcp_W().z() - arm_[0]->tcp_W().z());
      distance_error_at_settled_ =
          std::abs((arm_[1]->tcp_W() - arm_[0]->tcp_W()).head<2>().norm() - rest_distance_m_);
    }
    if (recording) {
      for (int a = 0; a < 2; ++a) {
        const CarryController& arm = *arm_[a];
        trace_.set(col_[a][0], arm.tcp_W().x());
        trace_.set(col_[a][1], arm.tcp_W().y());
        trace_.set(col_[a][2], arm.tcp_W().z());
        trace_.set(col_[a][3], arm.desired_W().x());
        trace_.set(col_[a][4], arm.desired_W().y());
        trace_.set(col_[a][5], arm.desired_W().z());
        trace_.set(col_[a][6], arm.height_spring_n());
        trace_.set(col_[a][7], arm.distance_spring_n());
        trace_.set(col_[a][8], arm.height_coupling());
        trace_.set(col_[a][9], arm.distance_coupling());
      }
      trace_.set(col_epoch_, epoch_);
      trace_.set(col_hip_, hip_rad);
      trace_.set(col_tilt_, tilt);
      const Eigen::Matrix3d& R = X_WBox.linear();
      trace_.set(col_box_x_, X_WBox.translation().x());
      trace_.set(col_box_y_, X_WBox.translation().y());
      trace_.set(col_box_z_, X_WBox.translation().z());
      trace_.set(col_roll_, std::atan2(R(2, 1), R(2, 2)) * 180.0 / std::numbers::pi);
      trace_.set(col_pitch_, -std::asin(std::clamp(R(2, 0), -1.0, 1.0)) * 180.0 / std::numbers::pi);
      trace_.set(col_squeeze_, squeeze);
      trace_.set(col_held_, held_ ? 1.0 : 0.0);
    }
    return Status::ok();
  }

  // The epoch ended: its metrics, ILC learns, the next epoch's world.
  void end_window(int window) override {
    fill(cycles_[window]);
    for (CarryController* arm : arm_) arm->end_epoch();
    if (worlds_.next()) begin_epoch();
  }

  std::vector<MetricSet> cycles(int windows) { return cycles_.take(windows); }

 private:
  // The height of the object's bottom in W: the box's centre less half its height, the bowl's
  // frame (at its foot).
  double object_bottom_z_m(const Eigen::Isometry3d& X_WBox) const {
    return X_WBox.translation().z() -
           (c_.object == CarriedObject::kBox ? 0.5 * c_.box_height_m : 0.0);
  }

  // This epoch's metrics: the box's centre should end at target_.
  void fill(MetricSet& m) {
    const Eigen::Vector3d& target = target_;
    const double table_top_z_m = table_top_z_m_;
    World& w = world_->scene().world();
    for (int a = 0; a < 2; ++a) {
      if (held_ && c_.grasp_mode == GraspMode::kWeld) w.release(grasps_[a]);
    }
    held_ = false;
    const Eigen::Isometry3d X_WBox = w.body_pose(box_);
    const double miss_m = (X_WBox.translation() - target).norm();
    const double bottom_z_m = object_bottom_z_m(X_WBox);
    const bool dropped = lost_ || miss_m > c_.goal_target_m || bottom_z_m < table_top_z_m - 0.02;
    m.set("tilt_deg", std::isnan(tilt_at_settled_) ? 90.0 : tilt_at_settled_);
    m.set("max_tilt_deg", max_tilt_deg_);
    m.set("height_diff_m", std::isnan(height_diff_at_settled_) ? 1.0 : height_diff_at_settled_);
    m.set("distance_error_m",
          std::isnan(distance_error_at_settled_) ? 1.0 : distance_error_at_settled_);
    m.set("internal_force_n", squeeze_.mean());
    m.set("box_target_error_m", miss_m);
    m.set("box_dropped", dropped ? 1.0 : 0.0);
    m.set("grasped", ever_held_ && released_ ? 1.0 : 0.0);
  }

  TraceRecorder& trace_;
  DofIndex hip_;
  double hip_start_rad_;
  const BoxCarryConfig& c_;
  Timeline timeline_;
  double dt_s_;
  BoxWorlds& worlds_;
  BulletArmsWorld* world_ = nullptr;
  CarryController* arm_[2];
  Eigen::Vector3d grasp_point_[2];
  double rest_distance_m_ = -1.0;
  std::string object_;
  Eigen::Vector3d target_;
  double table_top_z_m_;
  WindowMetrics cycles_;
  MultiBodyHandle robot_;
  BodyHandle box_;
  int hand_link_[2] = {0, 0};
  GraspHandle grasps_[2];
  bool held_ = false;
  bool ever_held_ = false;
  bool lost_ = false;  // friction grasp: the object slipped out after the lift
  bool released_ = false;
  int epoch_ = 0;
  int col_[2][10];
  int col_epoch_;
  int col_hip_;
  int col_tilt_;
  int col_box_x_;
  int col_box_y_;
  int col_box_z_;
  int col_roll_;
  int col_pitch_;
  int col_squeeze_;
  int col_held_;
  double max_tilt_deg_ = 0.0;
  WindowStats squeeze_;
  double tilt_at_settled_ = 0.0;
  double height_diff_at_settled_ = 0.0;
  double distance_error_at_settled_ = 0.0;
};

// ARMAR-III's start configuration: elbows bent, arms slightly out (as tests/tasks/bullet_arms).
Eigen::VectorXd start_configuration(const RobotModel& model) {
  return armar3_start_configuration(model);
}

// A length for messages, to the millimetre.
std::string metres(double value_m) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", value_m);
  return text;
}

// One arm's DMPs as one parameter vector (what the library's Gaussian process regresses):
// position weights (column-major), position goal, orientation weights, orientation goal (w, x,
// y, z). The start and tau are the same for every width.
Eigen::VectorXd dmp_parameters(const DiscreteDmp& position, const OrientationDmp& orientation) {
  const Eigen::Index np = position.weights().size();
  const Eigen::Index no = orientation.weights().size();
  Eigen::VectorXd v(np + 3 + no + 4);
  v.head(np) = position.weights().reshaped();
  v.segment(np, 3) = position.goal();
  v.segment(np + 3, no) = orientation.weights().reshaped();
  const Eigen::Quaterniond& g = orientation.goal();
  v.tail<4>() << g.w(), g.x(), g.y(), g.z();
  return v;
}

struct ArmDmps {
  DiscreteDmp position;
  OrientationDmp orientation;
};

ArmDmps dmps_from_parameters(const Eigen::Ref<const Eigen::VectorXd>& v, const ArmDmps& like) {
  const Eigen::Index np = like.position.weights().size();
  const Eigen::Index no = like.orientation.weights().size();
  const Eigen::MatrixXd pw = v.head(np).reshaped(like.position.kernels(), 3);
  const Eigen::MatrixXd ow = v.segment(np + 3, no).reshaped(like.orientation.params().kernels, 3);
  const Eigen::Quaterniond goal =
      Eigen::Quaterniond(v[np + 3 + no], v[np + 4 + no], v[np + 5 + no], v[np + 6 + no])
          .normalized();
  return {DiscreteDmp(like.position.params(), pw, like.position.start(), v.segment(np, 3),
                      like.position.tau_s()),
          OrientationDmp(like.orientation.params(), ow, like.orientation.start(), goal,
                         like.orientation.tau_s())};
}

// Both arms' DMPs fitted to their demonstrations for the grasp plan.
std::array<ArmDmps, 2> fit_arm_dmps(const BoxCarryConfig& c, const Timeline& tl,
                                    const GraspPlan& plan, double dt_s) {
  DiscreteDmpParams position_params;
  position_params.kernels = c.kernels;
  position_params.amplitude_scaling = false;
  OrientationDmpParams orientation_params;
  orientation_params.kernels = c.orientation_kernels;
  std::vector<ArmDmps> arms;
  for (const ArmWaypoints& w : plan.arm) {
    const ArmDemonstration demo = demonstration(c, tl, w, dt_s);
    arms.push_back({fit_discrete_dmp(position_params, demo.positions, dt_s).dmp,
                    fit_orientation_dmp(orientation_params, demo.quaternions_wxyz, dt_s).dmp});
  }
  return {std::move(arms[0]), std::move(arms[1])};
}

// The report's DMPstructure: the demonstrations for each width of the library are fitted, and a
// Gaussian process from the width to both arms' DMP parameters gives the DMPs for `width_m`.
std::array<ArmDmps, 2> library_dmps(const BoxCarryConfig& c, const Timeline& tl,
                                    const std::array<Eigen::Isometry3d, 2>& X_WTcp0, double width_m,
                                    double dt_s) {
  const auto& widths = c.object == CarriedObject::kBox ? kBoxLibraryWidths : kBowlLibraryDiameters;
  Eigen::MatrixXd inputs(static_cast<Eigen::Index>(widths.size()), 1);
  Eigen::MatrixXd outputs;
  std::vector<std::array<ArmDmps, 2>> fits;
  for (std::size_t i = 0; i < widths.size(); ++i) {
    fits.push_back(fit_arm_dmps(c, tl, plan_grasp(c, X_WTcp0, widths[i]), dt_s));
    const Eigen::VectorXd right = dmp_parameters(fits[i][0].position, fits[i][0].orientation);
    const Eigen::VectorXd left = dmp_parameters(fits[i][1].position, fits[i][1].orientation);
    if (outputs.size() == 0) {
      outputs.resize(inputs.rows(), right.size() + left.size());
    }
    inputs(static_cast<Eigen::Index>(i), 0) = widths[i];
    outputs.row(static_cast<Eigen::Index>(i)) << right.transpose(), left.transpose();
  }
  const GaussianProcessRegression gpr(inputs, outputs);
  const Eigen::VectorXd predicted = gpr.predict(Eigen::VectorXd::Constant(1, width_m));
  const Eigen::Index half = outputs.cols() / 2;
  return {dmps_from_parameters(predicted.head(half), fits[0][0]),
          dmps_from_parameters(predicted.tail(half), fits[0][1])};
}

// Whether both hands reach their waypoints (grasp, lifted, carried; at the grasp's orientation)
// by inverse kinematics from the start configuration; `miss` names the first one missed. The
// demonstrations' waypoints (with the second arm's offsets) are checked on position only: there
// the orientation is the impedance's to keep as well as the arm can. A friction grasp holds the
// object only while both palms lie flat on its sides, so with `grasp.mode=friction` the object's
// own level path (lifted and carried, without the offsets) is checked on the full pose as well:
// where no configuration keeps a palm facing the object, the object turns in the palms.
struct Reach {
  bool ok = true;
  std::string miss;
};

// How far from flat on the object's side a palm may be for a friction grasp [deg]: measured,
// the default box turned in the palms once one tilted by 0.3 degrees and lost two of its four
// contact points; the inverse kinematics reaches a reachable pose within 0.06 degrees (its
// tolerance, 1e-3 rad), so this only separates reachable from unreachable poses.
constexpr double kPalmFlatDeg = 0.25;

Reach check_reach(const BoxCarryConfig& c, const RobotModel& model, const Eigen::VectorXd& q0,
                  const GraspPlan& plan) {
  const DofIndex hip = model.dof_index("hip_yaw");
  const double hip_turn_rad = c.hip_yaw_deg * std::numbers::pi / 180.0;
  static constexpr const char* kArm[2] = {"right", "left"};
  static constexpr const char* kChain[2] = {"right_arm", "left_arm"};
  RobotData data(model);
  IkParams position_ik;
  position_ik.max_iterations = 300;
  position_ik.orientation = false;
  IkParams pose_ik = position_ik;
  pose_ik.orientation = true;
  const bool flat_palms = c.grasp_mode == GraspMode::kFriction;
  const Eigen::Vector3d carry(c.carry_x_m, c.carry_y_m, 0.0);
  const Eigen::Vector3d lift(0.0, 0.0, c.lift_m);
  for (int a = 0; a < 2; ++a) {
    const ArmWaypoints& w = plan.arm[static_cast<std::size_t>(a)];
    const Eigen::Vector3d lifted =
        w.grasp + lift + Eigen::Vector3d(0.0, 0.0, w.extra_lift_m) + w.extra_out_m * w.outward;
    struct Waypoint {
      const char* name;
      Eigen::Vector3d p;
      double hip_turn_rad;
      bool pose;
    };
    // Each path is solved in order, every waypoint from the previous one's configuration.
    const Waypoint demonstration[] = {{"grasp point", w.grasp, 0.0, flat_palms},
                                      {"lifted point", lifted, 0.0, false},
                                      {"carried point", lifted + carry, hip_turn_rad, false}};
    const Waypoint level[] = {
        {"lifted point with its palm flat on the object", w.grasp + lift, 0.0, true},
        {"carried point with its palm flat on the object", w.grasp + lift + carry, hip_turn_rad,
         true}};
    const std::span<const Waypoint> paths[] = {
        demonstration, flat_palms ? std::span<const Waypoint>(level) : std::span<const Waypoint>()};
    for (const std::span<const Waypoint> path : paths) {
      Eigen::VectorXd q = q0;
      for (const auto& [name, p, turn_rad, pose] : path) {
        q[hip.value] = q0[hip.value] + turn_rad;
        Eigen::Isometry3d X_WTarget = Eigen::Isometry3d::Identity();
        X_WTarget.linear() = w.q_grasp.toRotationMatrix();
        X_WTarget.translation() = p;
        const IkResult r = solve_ik(model, data, model.chain(kChain[a]), X_WTarget,
                                    pose ? pose_ik : position_ik, q);
        const double tilt_deg = r.orientation_error_rad * 180.0 / std::numbers::pi;
        if (r.position_error_m > c.reach_tolerance_m || (pose && tilt_deg > kPalmFlatDeg)) {
          return {
              false,
              std::string("the ") + kArm[a] + " hand cannot reach its " + name + " (" +
                  metres(p.x()) + ", " + metres(p.y()) + ", " + metres(p.z()) +
                  ") m in W: inverse kinematics stops " + metres(r.position_error_m) + " m" +
                  (pose ? " and " + format_double(std::round(tilt_deg * 100.0) / 100.0) + " degrees"
                        : "") +
                  " short"};
        }
      }
    }
  }
  return {};
}

// The largest value in [lo, hi] for which `reaches` holds, by bisection (reach shrinks
// monotonically with the value), or lo when even lo fails.
template <class Reaches>
double reach_limit(double lo, double hi, const Reaches& reaches) {
  if (!reaches(lo)) return lo;
  for (int i = 0; i < 14; ++i) {
    const double mid = 0.5 * (lo + hi);
    (reaches(mid) ? lo : hi) = mid;
  }
  return lo;
}

class BoxCarryTask final : public Task {
 public:
  BoxCarryTask() : binding_(make_binding()) {
    description_.name = "box-carry";
    description_.description =
        "ARMAR-III carries a box or a bowl with both hands, each arm under its own position "
        "and orientation DMPs from a library of demonstrations, coupled by a virtual spring on "
        "the hands' height and distance and learned over epochs with ILC or RRILC (report 2.1)";
    for (const auto& [name, value] : kControllers) description_.controllers.push_back(name);
    description_.params = binding_.specs();
  }

  const TaskDescription& describe() const override { return description_; }

  TaskResult run(const ParamSet& params, std::string_view controller,
                 TaskContext& context) const override {
    const BoxCarryConfig c = binding_.read(params);
    const Timeline timeline(c);
    EpisodeClock clock = c.world.clock();
    clock.ticks = clock.ticks_in(timeline.end_s);
    const double dt_s = clock.control_dt_s();
    if (timeline.lowered_s < 4.0 * dt_s) {
      throw InputError("the phases must span at least 4 control ticks, got " +
                       format_double(timeline.lowered_s) + " s at " +
                       format_double(c.world.control_rate_hz) + " Hz");
    }
    BoxController kind = BoxController::kIlc;
    for (const auto& [name, value] : kControllers) {
      if (name == controller) kind = value;
    }

    // The hands' start positions fix where the object stands (the same every epoch).
    std::array<Eigen::Isometry3d, 2> X_WTcp0;
    Eigen::VectorXd q0;
    std::shared_ptr<const RobotModel> model;
    {
      BulletArmsWorld probe(
          build_scene(scene_spec(c, Eigen::Vector3d::Zero(), 0.0, false), *context.assets),
          arm_specs());
      model = probe.scene().robot_model("armar");
      q0 = start_configuration(*model);
      refuse_hip_beyond_limits(c, *model, q0);
      for (int a = 0; a < 2; ++a) {
        probe.set_robot_configuration(a, q0);
        X_WTcp0[static_cast<std::size_t>(a)] = probe.tcp_pose(a);
      }
    }
    if (c.grasp_mode == GraspMode::kFriction) refuse_weak_grip(c);
    const double width_m = object_width_m(c);
    const GraspPlan plan = plan_grasp(c, X_WTcp0, width_m);
    refuse_out_of_reach(c, *model, q0, X_WTcp0, plan);
    if (c.dmp_source == DmpSource::kLibrary) refuse_outside_library(c);
    const Eigen::Vector3d object_W = object_frame_W(c, plan.middle);
    const double table_top_z_m = plan.middle.z() - object_base_below_grasp_m(c);
    const Eigen::Vector3d target = object_W + Eigen::Vector3d(c.carry_x_m, c.carry_y_m, 0.0);

    std::array<ArmDmps, 2> dmps = c.dmp_source == DmpSource::kLibrary
                                      ? library_dmps(c, timeline, X_WTcp0, width_m, dt_s)
                                      : fit_arm_dmps(c, timeline, plan, dt_s);
    std::vector<std::unique_ptr<CarryController>> arms;
    for (ArmDmps& arm : dmps) {
      arms.push_back(std::make_unique<CarryController>(c, kind, std::move(arm.position),
                                                       std::move(arm.orientation), timeline, dt_s));
    }
    std::vector<BoxWorlds::Epoch> epoch_worlds;
    std::mt19937_64& placing = context.streams[RngStream::kInit];
    for (int epoch = 0; epoch < c.epochs; ++epoch) {
      BoxWorlds::Epoch e;
      const double dx_m = uniform_symmetric(placing, c.place_noise_m);
      const double dy_m = uniform_symmetric(placing, c.place_noise_m);
      const Eigen::Vector3d placed_W = object_W + Eigen::Vector3d(dx_m, dy_m, 0.0);
      e.arms = std::make_unique<BulletArmsWorld>(
          build_scene(scene_spec(c, placed_W, table_top_z_m, true), *context.assets), arm_specs());
      for (int a = 0; a < 2; ++a) e.arms->set_robot_configuration(a, q0);
      World& w = e.arms->scene().world();
      const MultiBodyHandle robot = e.arms->scene().robot("armar");
      const BodyHandle object = e.arms->scene().body(object_name(c));
      const MultiBody& mb = w.multibody(robot);
      e.extra = {w.prepare_grasp(robot, mb.link_index("right_hand"), object),
                 w.prepare_grasp(robot, mb.link_index("left_hand"), object)};
      epoch_worlds.push_back(std::move(e));
    }
    BoxWorlds worlds(std::move(epoch_worlds));
    const DofIndex hip = model->dof_index("hip_yaw");
    BoxCarryHooks hooks(context.trace, c, dt_s, worlds, *arms[0], *arms[1], plan, object_name(c),
                        target, table_top_z_m, hip, q0[hip.value]);
    hooks.begin_epoch();
    ArmController* const controllers[] = {arms[0].get(), arms[1].get()};
    // One loop over all epochs, an epoch a window.
    clock.ticks_per_window = clock.ticks;
    clock.ticks *= c.epochs;

    TaskResult result;
    result.plant = Plant::kBullet;
    const EpisodeStats stats =
        run_episode(clock, worlds, controllers, c.channel, PeerTopology::pair(), hooks, context);
    result.take(stats);
    result.cycles = hooks.cycles(stats.windows);
    int converged_at = c.epochs + 1;
    bool ever_dropped = false;
    for (std::size_t e = 0; e < result.cycles.size(); ++e) {
      const MetricSet& m = result.cycles[e];
      if (converged_at > c.epochs && m.get("tilt_deg") <= c.goal_tilt_deg) {
        converged_at = static_cast<int>(e) + 1;
      }
      ever_dropped = ever_dropped || m.get("box_dropped") > 0.0;
    }
    if (!result.cycles.empty()) result.metrics = result.cycles.back();
    result.metrics.set("epochs_to_converge", static_cast<double>(converged_at));
    result.metrics.set("box_dropped_any_epoch", ever_dropped ? 1.0 : 0.0);
    if (result.status.is_ok()) {
      result.status = goal_at_most(result.metrics, "box_dropped", 0.0, "goal.target_m");
    }
    if (result.status.is_ok()) {
      result.status = goal_at_most(result.metrics, "tilt_deg", c.goal_tilt_deg, "goal.tilt_deg");
    }
    return result;
  }

 private:
  static std::vector<ArmSpec> arm_specs() {
    std::vector<ArmSpec> specs;
    // ARMAR's light wrist needs the rotational impedance damping low at a 1 ms step
    // (impedance.damping_nms_per_rad, 2 N m s/rad as tests/tasks/bullet_arms_test).
    specs.push_back({"armar", "right_arm", "right_wrist"});
    specs.push_back({"armar", "left_arm", "left_wrist"});
    return specs;
  }

  static std::string object_name(const BoxCarryConfig& c) {
    return choice_name(kObjects, c.object);
  }

  // Refuses, before the run, a scenario whose waypoints a hand cannot reach: an object wider
  // than the arms span (named with the widest they reach) or a carry further than they reach.
  static void refuse_out_of_reach(const BoxCarryConfig& c, const RobotModel& model,
                                  const Eigen::VectorXd& q0,
                                  const std::array<Eigen::Isometry3d, 2>& X_WTcp0,
                                  const GraspPlan& plan) {
    const Reach reach = check_reach(c, model, q0, plan);
    if (reach.ok) return;
    const std::string width_param =
        c.object == CarriedObject::kBox ? "box.width_m" : "bowl.diameter_m";
    const double width_m = object_width_m(c);
    // Without the carry, does the grasp and lift reach? Then the carry is what is too far.
    BoxCarryConfig still = c;
    still.carry_x_m = 0.0;
    still.carry_y_m = 0.0;
    if (check_reach(still, model, q0, plan).ok) {
      const double fraction = reach_limit(0.0, 1.0, [&](double f) {
        BoxCarryConfig shorter = c;
        shorter.carry_x_m = f * c.carry_x_m;
        shorter.carry_y_m = f * c.carry_y_m;
        return check_reach(shorter, model, q0, plan).ok;
      });
      throw InputError("carry.x_m = " + format_double(c.carry_x_m) + ", carry.y_m = " +
                       format_double(c.carry_y_m) + " is out of reach: " + reach.miss +
                       "; along this direction the hands reach a carry of at most " +
                       metres(fraction * std::hypot(c.carry_x_m, c.carry_y_m)) + " m");
    }
    // Narrower objects bring the hands together (the left hand cannot cross far to the right):
    // the search starts from the library's narrowest width.
    const double narrow_m =
        c.object == CarriedObject::kBox ? kBoxLibraryWidths.front() : kBowlLibraryDiameters.front();
    const double limit_m = reach_limit(narrow_m, std::max(width_m, narrow_m), [&](double w) {
      return check_reach(still, model, q0, plan_grasp(still, X_WTcp0, w)).ok;
    });
    if (limit_m > narrow_m && width_m > limit_m) {
      throw InputError(width_param + " = " + format_double(width_m) +
                       " is out of reach: " + reach.miss +
                       "; at this place the hands span objects up to " + metres(limit_m) + " m");
    }
    throw InputError("box.forward_m, box.side_m, box.down_m put the object out of reach: " +
                     reach.miss);
  }

  // A friction grasp whose palms would have to reach deeper into the object than its own
  // half width (or that has no friction at all) cannot press hard enough to hold it.
  static void refuse_weak_grip(const BoxCarryConfig& c) {
    const double mu = grip_friction(c);
    const double limit_m = 0.5 * object_width_m(c);
    if (mu > 0.0 && squeeze_depth_m(c) <= limit_m) return;
    if (mu <= 0.0) {
      throw InputError(
          "grasp.mode = friction cannot hold the object: hand.friction * "
          "box.friction = 0, and without friction the palms hold nothing");
    }
    const double needed_n = grip_force_n(c);
    throw InputError(
        "grasp.mode = friction cannot hold the object: hand.friction * box.friction = " +
        format_double(mu) + " needs " + format_double(std::round(needed_n)) +
        " N per palm (grasp.safety_factor = " + format_double(c.grip_safety) +
        ", grasp.min_force_n = " + format_double(c.grip_min_n) +
        "), more than impedance.stiffness_xy_n_per_m = " +
        format_double(c.impedance.stiffness_xy_n_per_m) +
        " N/m presses with the palm at most half the object's width (" + metres(limit_m) +
        " m) inside its side");
  }

  // The torso's turn must end within the hip's joint limits (its servo would stop there).
  static void refuse_hip_beyond_limits(const BoxCarryConfig& c, const RobotModel& model,
                                       const Eigen::VectorXd& q0) {
    const DofIndex hip = model.dof_index("hip_yaw");
    const double to_rad = q0[hip.value] + c.hip_yaw_deg * std::numbers::pi / 180.0;
    const double lower = model.lower_limits()[hip.value];
    const double upper = model.upper_limits()[hip.value];
    if (to_rad >= lower - 1e-9 && to_rad <= upper + 1e-9) return;
    const auto deg = [](double rad) {
      return format_double(std::round(rad * 180.0 / std::numbers::pi));
    };
    throw InputError("carry.hip_yaw_deg = " + format_double(c.hip_yaw_deg) +
                     " turns the hip beyond its joint limits: from its start at " +
                     deg(q0[hip.value]) + " degrees it can turn by " + deg(lower - q0[hip.value]) +
                     " to " + deg(upper - q0[hip.value]) + " degrees");
  }

  // The library's Gaussian process interpolates between its widths; beyond them it falls back
  // to the library's mean, which is no DMP for the scenario's width.
  static void refuse_outside_library(const BoxCarryConfig& c) {
    const bool box = c.object == CarriedObject::kBox;
    const auto& widths = box ? kBoxLibraryWidths : kBowlLibraryDiameters;
    const double width_m = object_width_m(c);
    if (width_m >= widths.front() - 1e-9 && width_m <= widths.back() + 1e-9) return;
    throw InputError(std::string(box ? "box.width_m" : "bowl.diameter_m") + " = " +
                     format_double(width_m) + " is outside the demonstration library (" +
                     metres(widths.front()) + " to " + metres(widths.back()) +
                     " m), where the Gaussian process does not generalize; set dmp.source=fit "
                     "to fit this width's own demonstration");
  }

  static SceneSpec scene_spec(const BoxCarryConfig& c, const Eigen::Vector3d& object_W,
                              double table_top_z_m, bool with_object) {
    SceneSpec spec;
    spec.world.step_s = c.world.physics_dt_s;
    spec.world.solver_iterations = c.world.solver_iterations;
    ContactMaterial hands;
    hands.friction = c.hand_friction;
    spec.robots.push_back(
        {"armar", "robots/armar3/armar3.urdf", Eigen::Isometry3d::Identity(), true, hands});
    spec.sensors.push_back({"right_wrist", "armar", "right_hand"});
    spec.sensors.push_back({"left_wrist", "armar", "left_hand"});
    if (with_object) {
      ContactMaterial material;
      material.friction = c.box_friction;
      const bool box = c.object == CarriedObject::kBox;
      const Eigen::Vector2d footprint = box ? Eigen::Vector2d(c.box_depth_m, c.box_width_m)
                                            : Eigen::Vector2d::Constant(c.bowl_diameter_m);
      // The table top covers the object's start and its target, in front of the robot: a static
      // slab clear of the robot's platform (0.35 m in radius, 0.4 m high), which a solid block
      // from the floor would cut into.
      const Eigen::Vector3d carry(c.carry_x_m, c.carry_y_m, 0.0);
      const Eigen::Vector3d lo = object_W.cwiseMin(object_W + carry);
      const Eigen::Vector3d hi = object_W.cwiseMax(object_W + carry);
      BodySpec table;
      table.name = "table";
      const double thickness_m = std::min(kTableTopThickness, table_top_z_m);
      table.size_m = Eigen::Vector3d(hi.x() - lo.x() + footprint.x(),
                                     hi.y() - lo.y() + footprint.y() + 0.1, thickness_m);
      table.mass_kg = 0.0;
      table.X_WB.translation() = Eigen::Vector3d(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()),
                                                 table_top_z_m - 0.5 * thickness_m);
      table.material = material;
      spec.bodies.push_back(table);
      BodySpec object;
      object.name = object_name(c);
      if (box) {
        object.size_m = Eigen::Vector3d(c.box_depth_m, c.box_width_m, c.box_height_m);
        object.mass_kg = c.box_mass_kg;
      } else {
        object.shape = BodyShape::kMesh;
        object.mesh = "meshes/bowl.obj";
        object.mesh_scale = Eigen::Vector3d::Constant(0.5 * c.bowl_diameter_m / kBowlMeshRadius);
        object.mass_kg = c.bowl_mass_kg;
      }
      object.X_WB.translation() = object_W;
      object.material = material;
      spec.bodies.push_back(object);
    }
    return spec;
  }

  ParamBinding<BoxCarryConfig> binding_;
  TaskDescription description_;
};

}  // namespace

std::unique_ptr<Task> make_box_carry_task() { return std::make_unique<BoxCarryTask>(); }

}  // namespace tandem
