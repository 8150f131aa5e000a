// `table-wipe`: a KUKA LWR 4+ wipes a table in Bullet (P1, report 2.1). The wiping path is learned:
// the task makes a noisy, human-like periodic demonstration of unknown frequency (a base
// oscillation along x with two harmonics and noise, `demo.*`), the primitives' adaptive
// frequency oscillators find its base frequency (`freq.method`), one period is cut out of it and a
// periodic DMP of the TCP's x and z is fitted. The robot then approaches the table from above
// until its wrist reads contact (it is never told the table's height), and wipes under Cartesian
// impedance while one of the three force adaptation laws of P1 (eq 10-16: `velocity-resolved`,
// `direct`, `diff`) shapes the DMP's height from the force the wrist sensor reads, towards the
// reference force (constant, or a sine for P1 Fig 5). The pad on the flange is the sponge: its
// contact with the table is compliant (`sponge.stiffness_n_per_m`). Tables: `flat`, `tilted`
// about y by `surface.slope_deg`, `curved` (`surface.radius_m`) or `wavy` (`surface.amplitude_m`,
// `surface.wavelength_m`), the last two generated meshes.
//
// Metrics per wiping period (`cycles`, counted from the first contact): `force_rms_n` and
// `force_max_abs_error_n` (reference against the wrist's reading), `contact_fraction` (ticks at
// which the pad touches the table); overall the last period's, `frequency_hz` (extracted),
// `frequency_error` (relative to `demo.frequency_hz`), `contact_time_s` (when contact was found)
// and `wiped_area_m2`, the area of the table the pad's footprint swept while touching it (5 mm
// cells).
//
// Coaching (P1 V, `coach.mode`): over a few periods a tutor pushes the arm along x over a window
// of phases (an external force on the tool link or on the forearm, `coach.push_link`, sensed by
// the wrist sensor or through the joint-torque residual, `coach.sensing`) or moves a marker body
// beside the hand there (seen by the arm); the x weights learn it (P1 eq 17-19) while the
// height adapts. `path_change_inside_m` / `path_change_outside_m`: how far the learned path moved
// inside the window and outside it beyond a guard of at most one kernel spacing
// (`tcp_path_change_*` for the TCP).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "tandem/core/format.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/engine/atomic_file.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/engine/triangle_mesh.hpp"
#include "tandem/primitives/basis.hpp"
#include "tandem/primitives/coaching.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/primitives/force_adaptation.hpp"
#include "tandem/primitives/frequency.hpp"
#include "tandem/primitives/periodic_dmp.hpp"
#include "tandem/tasks/assets.hpp"
#include "tandem/tasks/bullet_arms.hpp"
#include "tandem/tasks/dmp_file.hpp"
#include "tandem/tasks/param_binding.hpp"
#include "tandem/tasks/schema_pieces.hpp"
#include "tandem/tasks/task.hpp"

namespace tandem {

namespace {

enum class RobotKind { kLwr, kArmar3 };
enum class SurfaceShape { kFlat, kTilted, kCurved, kWavy };
enum class ReferenceShape { kConstant, kSine };
enum class CoachMode { kNone, kForce, kGesture };
enum class CoachSensing { kWrist, kTorque };
enum class CoachPushLink { kTool, kForearm };

const ChoiceTable<RobotKind> kRobots{{"lwr", RobotKind::kLwr}, {"armar3", RobotKind::kArmar3}};
const ChoiceTable<SurfaceShape> kSurfaces{{"flat", SurfaceShape::kFlat},
                                          {"tilted", SurfaceShape::kTilted},
                                          {"curved", SurfaceShape::kCurved},
                                          {"wavy", SurfaceShape::kWavy}};
const ChoiceTable<ReferenceShape> kReferences{{"constant", ReferenceShape::kConstant},
                                              {"sine", ReferenceShape::kSine}};
const ChoiceTable<CoachMode> kCoachModes{
    {"none", CoachMode::kNone}, {"force", CoachMode::kForce}, {"gesture", CoachMode::kGesture}};
const ChoiceTable<CoachSensing> kCoachSensings{{"wrist", CoachSensing::kWrist},
                                               {"torque", CoachSensing::kTorque}};
const ChoiceTable<CoachPushLink> kCoachPushLinks{{"tool", CoachPushLink::kTool},
                                                 {"forearm", CoachPushLink::kForearm}};
const ChoiceTable<ForceAdaptationMethod> kMethods{
    {"velocity-resolved", ForceAdaptationMethod::kVelocityResolved},
    {"direct", ForceAdaptationMethod::kDirect},
    {"diff", ForceAdaptationMethod::kDiff}};
const ChoiceTable<FrequencyMethod> kFrequencyMethods{{"afo-pool", FrequencyMethod::kAfoPool},
                                                     {"afo-fourier", FrequencyMethod::kAfoFourier}};

// The wiping arm of a robot: its scene name, URDF, chain, the tool link that carries the wrist
// sensor and touches the table, with half its face in that link's x and y [m], and the forearm
// link a tutor may push on (coach.push_link = forearm), proximal to the wrist sensor.
struct WipeRobot {
  const char* name;
  const char* urdf;
  const char* chain;
  const char* tool_link;
  Eigen::Vector2d tool_half_m;
  const char* forearm_link;
};

// The LWR's pad on its flange is 40 x 40 mm, its face the TCP (robots/lwr/lwr.urdf); ARMAR-III's
// right hand is an 80 x 40 x 140 mm box whose end is 10 mm beyond its TCP
// (robots/armar3/armar3.urdf). ARMAR's hand cannot face the table (its wrist bends 51 degrees at
// most while its elbow does not overextend): it wipes tilted, with its end's lower edge.
WipeRobot wipe_robot(RobotKind kind) {
  if (kind == RobotKind::kArmar3) {
    return {"armar",      "robots/armar3/armar3.urdf", "right_arm", "right_hand",
            {0.04, 0.02}, "right_underarm_link"};
  }
  return {"lwr", "robots/lwr/lwr.urdf", "arm", "lwr_pad", {0.02, 0.02}, "lwr_link_4"};
}

// The sponge (meshes/sponge.stl, 100 x 70 x 30 mm, its frame at the centre of its bottom face),
// held level under the tool with its long side along x: its top 15 mm below the TCP, so that its
// face is also below ARMAR's tilted hand.
constexpr double kSpongeBelowTcpM = 0.045;
// The sponge's mass: the arm's load data, compensated in the wrist's reading like the tool's [kg].
constexpr double kSpongeMassKg = 0.05;
const Eigen::Vector2d kSpongeHalfM(0.05, 0.035);
// The approach stops when the TCP lags this far above its descending target [m]: the arm cannot
// go lower there.
constexpr double kLostTrackM = 0.05;
// The approach ends when the wrist has read half the reference force over this many ticks.
constexpr int kContactTicks = 3;
// Joint servo gains of ARMAR's idle left arm [N m/rad, N m s/rad] (arm_specs()).
constexpr double kIdleArmStiffness = 50.0;
constexpr double kIdleArmDamping = 1.0;
// The control rate adapt.k_diff is given for [Hz]: Diff's ILWR updates once per control tick, so
// the gain is scaled by this over the control rate (the adaptation per second stays the same).
constexpr double kDiffGainRateHz = 100.0;
// Cells of the wiped-area grid [m].
constexpr double kCellM = 0.005;
// The gesture's marker is held this far to the side (+y of W) of the path, clear of the arm [m].
constexpr double kMarkerAsideM = 0.15;

struct TableWipeConfig {
  WorldConfig world;
  RobotKind robot = RobotKind::kLwr;
  bool sponge_mesh = false;
  std::filesystem::path dmp_from;
  std::filesystem::path dmp_save;
  int periods = 0;
  double demo_frequency_hz = 0.0;
  double demo_amplitude_m = 0.0;
  double demo_harmonics = 0.0;
  double demo_noise_m = 0.0;
  int demo_periods = 0;
  double demo_height_m = 0.0;
  FrequencyMethod freq_method = FrequencyMethod::kAfoFourier;
  SurfaceShape surface = SurfaceShape::kFlat;
  double slope_deg = 0.0;
  double radius_m = 0.0;
  double surface_amplitude_m = 0.0;
  double wavelength_m = 0.0;
  double table_x_m = 0.0;
  double table_below_m = 0.0;
  ReferenceShape reference = ReferenceShape::kConstant;
  double force_n = 0.0;
  double force_amplitude_n = 0.0;
  double sponge_stiffness = 0.0;
  double sponge_damping = 0.0;
  double friction = 0.0;
  double approach_speed = 0.0;
  double approach_max_s = 0.0;
  int kernels = 0;
  double kernel_overlap = 0.0;
  double k_p = 0.0;
  double k_d = 0.0;
  double k_direct = 0.0;
  double k_diff = 0.0;
  double p_floor = 0.0;
  ImpedanceConfig impedance;
  double goal_force_rms_n = 0.0;
  double goal_contact = 0.0;
  CoachMode coach_mode = CoachMode::kNone;
  CoachSensing coach_sensing = CoachSensing::kWrist;
  CoachPushLink coach_push_link = CoachPushLink::kTool;
  int coach_first_period = 0;
  int coach_periods = 0;
  double coach_center_deg = 0.0;
  double coach_width_deg = 0.0;
  double coach_force_n = 0.0;
  double coach_dead_zone_n = 0.0;
  double coach_gain_per_n = 0.0;
  double coach_marker_offset_m = 0.0;
  double coach_gesture_scale = 0.0;
  double guard_kernels = 0.0;

  bool coached(int period) const {
    return coach_mode != CoachMode::kNone && period >= coach_first_period &&
           period < coach_first_period + coach_periods;
  }
};

constexpr double kDeg = std::numbers::pi / 180.0;

// Signed angular distance of phi from centre, in (-pi, pi].
double phase_offset(double phi, double centre) {
  double d = std::fmod(phi - centre, 2.0 * std::numbers::pi);
  if (d > std::numbers::pi) d -= 2.0 * std::numbers::pi;
  if (d <= -std::numbers::pi) d += 2.0 * std::numbers::pi;
  return d;
}

// Whether DMP phase phi is in the coached window, and the tutor's push profile there (a cos^2 bump
// from 0 at the window's edges to 1 at its centre).
double coach_window_bump(const TableWipeConfig& c, double phi) {
  const double width_rad = c.coach_width_deg * kDeg;
  const double d = phase_offset(phi, c.coach_center_deg * kDeg);
  if (std::abs(d) > 0.5 * width_rad) return 0.0;
  const double b = std::cos(std::numbers::pi * d / width_rad);
  return b * b;
}
bool in_coach_window(const TableWipeConfig& c, double phi) {
  return std::abs(phase_offset(phi, c.coach_center_deg * kDeg)) <= 0.5 * c.coach_width_deg * kDeg;
}

ParamBinding<TableWipeConfig> make_binding() {
  using C = TableWipeConfig;
  const auto positive = ParamRange::positive();
  const auto non_negative = ParamRange::non_negative();
  ParamBinding<C> b;
  b.include(&C::world, world_binding(WorldConfig{1e-3, 10, 100.0}, true));
  b.choice("robot", &C::robot, kRobots, RobotKind::kLwr,
           "the wiping arm: a KUKA LWR 4+ (its pad wipes) or ARMAR-III's right arm (robots/; its "
           "hand, 47 degrees below the horizontal, wipes with its lower edge; its light wrist "
           "needs control.rate_hz = 500: at 100 Hz it chatters at 50 Hz in contact)");
  b.integer("periods", &C::periods, 6, ParamRange::closed(1, 1000),
            "wiping periods after the first contact");
  b.real("demo.frequency_hz", &C::demo_frequency_hz, 0.25, ParamRange::closed(0.1, 3.0), "Hz",
         "base frequency of the generated demonstration (the robot extracts it)");
  b.real("demo.amplitude_m", &C::demo_amplitude_m, 0.08, ParamRange::closed(0.01, 0.3), "m",
         "amplitude of the demonstration's base oscillation along x");
  b.real("demo.harmonics", &C::demo_harmonics, 0.25, ParamRange::closed(0.0, 0.5), "",
         "amplitudes of the 2nd and 3rd harmonics relative to the base (0.6 and 0.4 of it)");
  b.real("demo.noise_m", &C::demo_noise_m, 0.002, ParamRange::closed(0.0, 0.05), "m",
         "standard deviation of the demonstration's white noise, per sample");
  b.integer("demo.periods", &C::demo_periods, 12, ParamRange::closed(10, 100),
            "length of the demonstration in base periods (the oscillators need 10 to settle)");
  b.real("demo.height_m", &C::demo_height_m, 0.04, ParamRange::closed(0.0, 0.3), "m",
         "the demonstration wipes this far above the table (the robot finds the table itself)");
  b.choice("freq.method", &C::freq_method, kFrequencyMethods, FrequencyMethod::kAfoFourier,
           "frequency extraction: a pool of adaptive oscillators, or one with an adaptive "
           "Fourier series (primitives/frequency.hpp)");
  b.choice("surface.shape", &C::surface, kSurfaces, SurfaceShape::kFlat,
           "the table top: flat, tilted about y, curved (a cylinder about y, highest at the "
           "table's centre) or wavy (a sine along x); curved and wavy are generated meshes");
  b.real("surface.slope_deg", &C::slope_deg, 10.0, ParamRange::closed(-30.0, 30.0), "deg",
         "tilt of the tilted table along x (rising towards +x for a positive slope)");
  b.real("surface.radius_m", &C::radius_m, 0.5, ParamRange::closed(0.2, 100.0), "m",
         "radius of the curved table top (more than half the table's length)");
  b.real("surface.amplitude_m", &C::surface_amplitude_m, 0.01, ParamRange::closed(0.0, 0.05), "m",
         "amplitude of the wavy table top");
  b.real("surface.wavelength_m", &C::wavelength_m, 0.2, ParamRange::closed(0.05, 2.0), "m",
         "wavelength of the wavy table top along x");
  b.real("table.x_m", &C::table_x_m, 0.0, ParamRange::closed(-0.3, 0.3), "m",
         "table centre along x from the TCP's start");
  b.real("table.below_m", &C::table_below_m, 0.08, ParamRange::closed(0.0, 0.5), "m",
         "table top under the TCP's start, at the table's centre");
  b.choice("reference.shape", &C::reference, kReferences, ReferenceShape::kConstant,
           "desired force: constant, or a sine at the wiping frequency (P1 Fig 5)");
  b.real("reference.force_n", &C::force_n, 6.0, ParamRange::closed(0.5, 100.0), "N",
         "desired (mean) pressing force F0");
  b.real("reference.amplitude_n", &C::force_amplitude_n, 2.0, ParamRange::closed(0.0, 50.0), "N",
         "amplitude of the sinusoidal reference");
  b.flag("sponge.mesh", &C::sponge_mesh, false,
         "the tool holds the sponge of meshes/sponge.stl (welded under it, face down) and wipes "
         "with it instead of with the LWR's pad or ARMAR's hand");
  b.real("sponge.stiffness_n_per_m", &C::sponge_stiffness, 3000.0, positive, "N/m",
         "contact stiffness of the sponge (the pad) on the table, per contact point");
  b.real("sponge.damping_n_s_per_m", &C::sponge_damping, 60.0, non_negative, "N s/m",
         "contact damping of the sponge, per contact point");
  b.real("sponge.friction", &C::friction, 0.3, ParamRange::closed(0.0, 2.0), "",
         "friction between the sponge and the table");
  b.real("approach.speed_m_per_s", &C::approach_speed, 0.04, ParamRange::closed(0.001, 0.5), "m/s",
         "the TCP descends this fast until the wrist reads half the reference force");
  b.real("approach.max_s", &C::approach_max_s, 5.0, positive, "s",
         "time allowed to find the table; then the run fails");
  b.integer("dmp.kernels", &C::kernels, 25, ParamRange::closed(2, 500),
            "von Mises kernels of the periodic DMP");
  b.real("dmp.overlap", &C::kernel_overlap, 0.6, ParamRange{0.0, 1.0, true, true}, "",
         "value at which neighbouring kernels of the periodic DMP cross (wider kernels: a "
         "smoother path, less ripple at dmp.kernels times the wiping frequency)");
  b.optional_file("dmp.from", &C::dmp_from,
                  "start from this periodic DMP of x and z (the `tandem dmp` JSON format, as "
                  "dmp.save writes it; relative to the working folder) instead of learning one "
                  "from the demonstration; \"\": learn");
  b.optional_file("dmp.save", &C::dmp_save,
                  "write the run's adapted periodic DMP here at its end (the `tandem dmp` JSON "
                  "format, x and z relative to the table's centre); \"\": do not");
  b.real("adapt.k_p", &C::k_p, 0.015, positive, "m/(N s)",
         "velocity-resolved force gain k_p (P1 eq 10)");
  b.real("adapt.k_d", &C::k_d, 0.0, non_negative, "m/N",
         "velocity-resolved derivative gain k_d (P1 eq 12-13)");
  b.real("adapt.k_direct", &C::k_direct, 1.0, positive, "1/N",
         "Direct gain k_l (P1 eq 14), forcing-term units per N");
  b.real("adapt.k_diff", &C::k_diff, 1.5e-3, positive, "m/N",
         "Diff gain k_l (P1 eq 16), path displacement per N, given for a 100 Hz control: the "
         "learner updates once per tick, so the task scales it by 100 Hz / control.rate_hz (at "
         "ARMAR's 500 Hz, 3e-4; unscaled it presses ARMAR's hand at about 45 N)");
  b.real("adapt.p_floor", &C::p_floor, 0.1, positive, "",
         "lower bound on the ILWR P_i (keeps Direct and Diff adapting)");
  b.include(&C::impedance, impedance_binding("impedance", {1000.0, 500.0, 100.0, 60.0, 1.0}));
  b.real("goal.force_rms_n", &C::goal_force_rms_n, 2.0, positive, "N",
         "goal: RMS force error over the last period at most this");
  b.real("goal.contact_fraction", &C::goal_contact, 0.95, ParamRange::closed(0.0, 1.0), "",
         "goal: the pad touches the table over at least this fraction of the last period");
  b.choice("coach.mode", &C::coach_mode, kCoachModes, CoachMode::kNone,
           "coaching (P1 V) of the path along x: none; force, a tutor pushes the arm along x over "
           "the coached window (coach.push_link; the arm feels it through coach.sensing); "
           "gesture, a marker held beside the path beyond the hand over the window repels the "
           "path (P1 eq 19)");
  b.choice("coach.sensing", &C::coach_sensing, kCoachSensings, CoachSensing::kWrist,
           "force mode: how the arm feels the tutor's push along x: wrist, its wrist F/T sensor "
           "(blind to a push on the forearm); torque, the TCP force that best explains its "
           "joint-torque residual (J^T least squares; feels a forearm push too, in part)");
  b.choice("coach.push_link", &C::coach_push_link, kCoachPushLinks, CoachPushLink::kTool,
           "force mode: where the tutor pushes: tool, the tool link at its origin (the wrist "
           "sensor's side); forearm, the forearm link at its centre of mass (lwr_link_4, ARMAR's "
           "right_underarm_link), where the wrist sensor cannot feel it");
  b.integer("coach.first_period", &C::coach_first_period, 2, ParamRange::closed(1, 1000),
            "first coached wiping period (counted from 0 at the first contact); the one before is "
            "the reference of path_change_*");
  b.integer("coach.periods", &C::coach_periods, 2, ParamRange::closed(1, 1000),
            "coached periods; the last period of the run must be uncoached");
  b.real("coach.center_deg", &C::coach_center_deg, 90.0, ParamRange::closed(0.0, 360.0), "deg",
         "DMP phase at the centre of the coached window");
  b.real("coach.width_deg", &C::coach_width_deg, 60.0, {0.0, 180.0, true, false}, "deg",
         "width of the coached window of phases");
  b.real("coach.force_n", &C::coach_force_n, 15.0, ParamRange::closed(-100.0, 100.0), "N",
         "peak push of the tutor along x of W (force mode; a cos^2 bump over the window)");
  b.real("coach.dead_zone_n", &C::coach_dead_zone_n, 3.0, non_negative, "N",
         "dead zone of the wrist's x force (P1 eq 18): separates the push from the table's "
         "friction (0.3 x 6 N) and the tool's inertia");
  b.real("coach.gain_per_n", &C::coach_gain_per_n, 0.15, positive, "1/N",
         "k_F of P1 eq 18, forcing-term units per N beyond the dead zone");
  b.real("coach.marker_offset_m", &C::coach_marker_offset_m, 0.03, {0.01, 0.1, false, true}, "m",
         "gesture: the tutor brings the marker this close to the hand along x at the window's "
         "centre (from the field's 0.1 m radius at its edges)");
  b.real("coach.gesture_scale", &C::coach_gesture_scale, 2.0, positive, "",
         "overall scale of the P1 eq 19 field (the paper's is 1/40)");
  b.real("metric.guard_kernels", &C::guard_kernels, 1.0, ParamRange::closed(0.0, 1.0), "",
         "path_change_outside_m leaves out phases this many kernel spacings (2 pi / dmp.kernels) "
         "beyond either edge of the window");
  return b;
}

// The generated demonstration: x(t) = A (sin w t + 0.6 h sin(2 w t + 0.7) + 0.4 h sin(3 w t +
// 1.9)) + noise, z(t) = height + noise, sampled at the control rate for `demo.periods` periods.
Eigen::MatrixXd demonstration(const TableWipeConfig& c, const Eigen::Vector3d& start, double dt_s,
                              std::mt19937_64& rng) {
  const double w = 2.0 * std::numbers::pi * c.demo_frequency_hz;
  const int samples =
      static_cast<int>(std::lround(c.demo_periods / c.demo_frequency_hz / dt_s)) + 1;
  std::normal_distribution<double> noise(0.0, 1.0);
  Eigen::MatrixXd demo(samples, 2);
  for (int i = 0; i < samples; ++i) {
    const double t = i * dt_s;
    const double x = std::sin(w * t) + 0.6 * c.demo_harmonics * std::sin(2.0 * w * t + 0.7) +
                     0.4 * c.demo_harmonics * std::sin(3.0 * w * t + 1.9);
    demo(i, 0) = start.x() + c.demo_amplitude_m * x + c.demo_noise_m * noise(rng);
    demo(i, 1) = start.z() + c.demo_noise_m * noise(rng);
  }
  return demo;
}

// The table's length along x: the wiping path (half extent `path_half_m`) and some [m].
double table_length(double path_half_m) { return 2.0 * path_half_m + 0.3; }

// Height of a curved or wavy table top above its centre at x along the table [m].
double surface_height_m(const TableWipeConfig& c, double x_m) {
  if (c.surface == SurfaceShape::kCurved) {
    return std::sqrt(c.radius_m * c.radius_m - x_m * x_m) - c.radius_m;
  }
  return c.surface_amplitude_m * std::sin(2.0 * std::numbers::pi * x_m / c.wavelength_m);
}

// A curved or wavy table top as a sheet of triangles in its frame (the origin on the top at the
// table's centre, z up), 2 mm apart along x, counter-clockwise seen from above.
std::shared_ptr<const TriangleMesh> surface_mesh(const TableWipeConfig& c, double length_m,
                                                 double width_m) {
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->source = std::string("table-wipe's ") + choice_name(kSurfaces, c.surface) + " table";
  const int cells = static_cast<int>(std::ceil(length_m / 0.002));
  for (int i = 0; i <= cells; ++i) {
    const double x = -0.5 * length_m + length_m * i / cells;
    const double z = surface_height_m(c, x);
    mesh->vertices_m.emplace_back(x, -0.5 * width_m, z);
    mesh->vertices_m.emplace_back(x, 0.5 * width_m, z);
  }
  for (int i = 0; i < cells; ++i) {
    const int a = 2 * i;
    mesh->triangles.push_back({a, a + 2, a + 3});
    mesh->triangles.push_back({a, a + 3, a + 1});
  }
  return mesh;
}

// The arm: first down until the wrist reads contact, then the periodic DMP of (x, z) with the
// height adapted by one of P1's laws (ForceAdaptation) from the wrist's force.
class WipeController final : public ArmController {
 public:
  WipeController(const TableWipeConfig& c, ForceAdaptationMethod method, PeriodicDmp dmp,
                 const PeriodicDmpState& initial, const Eigen::Isometry3d& X_WT0, double dt_s)
      : c_(c),
        dt_s_(dt_s),
        dmp_(std::move(dmp)),
        state_(initial),
        start_state_(initial),
        workspace_(dmp_.make_workspace()),
        activation_(dmp_.kernels()),
        adaptation_(dmp_, adaptation_params(c, method)),
        coaching_(dmp_),
        coach_error_(Eigen::VectorXd::Zero(2)),
        no_velocity_coupling_(Eigen::VectorXd::Zero(2)),
        acceleration_coupling_(Eigen::VectorXd::Zero(2)),
        goal_(dmp_.goal()),
        X_WT0_(X_WT0),
        z_(X_WT0.translation().z()) {
    push_params_.gain_per_n = c.coach_gain_per_n;
    push_params_.dead_zone_n = Eigen::Vector3d::Constant(c.coach_dead_zone_n);
    push_params_.enabled = Eigen::Matrix<bool, 3, 1>(true, false, false);  // coach x only
    push_params_.validate();
    field_.scale = c.coach_gesture_scale;
    field_.validate();
  }

  double desired_n(double t) const {
    if (c_.reference == ReferenceShape::kConstant) return c_.force_n;
    return c_.force_n + c_.force_amplitude_n * std::sin(dmp_.omega_rad_per_s() * t);
  }

  void step(const ArmObservation& o, const PeerMessage* /*peer*/, ArmCommand& command) override {
    // The pad presses down on the table (a held sponge's weight is compensated with the tool's).
    measured_n_ = -o.F_env_W[2];
    // The forces on the tool from outside as coaching senses them: the wrist's, or the joints'.
    tutor_force_n_ =
        -(c_.coach_sensing == CoachSensing::kTorque ? o.F_env_joint_W : o.F_env_W).head<3>();
    tcp_W_ = o.X_WTcp.translation();
    command.mode = CommandMode::kImpedance;
    command.X_WT = X_WT0_;
    command.V_WT_W.setZero();
    if (!in_contact_) {
      // Approach: straight down at the DMP's first x until half the reference force is read.
      // Contact is a reading held over kContactTicks ticks: the wrist reads the tool's inertia
      // too while the arm swings to the path's first point.
      pressing_ticks_ = measured_n_ >= 0.5 * c_.force_n ? pressing_ticks_ + 1 : 0;
      if (!out_of_reach_ && pressing_ticks_ >= kContactTicks) {
        in_contact_ = true;
        contact_time_s_ = o.time_s;
        // The wiping path starts where the table was found.
        goal_[1] += tcp_W_.z() - state_.y[1];
        dmp_.set_goal(goal_);
        state_.y[1] = tcp_W_.z();
        start_state_ = state_;
        wipe_start_tick_ = o.tick;
      } else if (tcp_W_.z() - z_ > kLostTrackM) {
        // The TCP no longer follows the descent: the arm's reach ends above the table. Hold.
        out_of_reach_ = true;
        command.X_WT.translation() << state_.y[0], X_WT0_.translation().y(), z_;
        c_.impedance.apply(command);
        return;
      } else {
        z_ -= c_.approach_speed * dt_s_;
        command.X_WT.translation() << state_.y[0], X_WT0_.translation().y(), z_;
        command.V_WT_W[2] = -c_.approach_speed;
        c_.impedance.apply(command);
        return;
      }
    }
    const double t = static_cast<double>(o.tick - wipe_start_tick_) * dt_s_;
    desired_now_n_ = desired_n(t);
    previous_phase_ = state_.phase_rad;
    previous_x_m_ = state_.y[0];
    dmp_.basis().evaluate(state_.phase_rad, activation_);
    adaptation_.step(dmp_, state_, activation_, desired_now_n_, measured_n_, dt_s_);
    coach(o);
    acceleration_coupling_[1] = adaptation_.acceleration_feedback(desired_now_n_, measured_n_);
    dmp_.step(state_, dt_s_, workspace_, activation_, no_velocity_coupling_,
              acceleration_coupling_);
    if (state_.phase_rad < previous_phase_) ++period_;
    command.X_WT.translation() << state_.y[0], X_WT0_.translation().y(), state_.y[1];
    command.V_WT_W[0] = dmp_.omega_rad_per_s() * state_.z[0];
    command.V_WT_W[2] = dmp_.omega_rad_per_s() * state_.z[1];
    c_.impedance.apply(command);
  }

  bool in_contact() const { return in_contact_; }
  // The wiping period (0 from the first contact) and the DMP's phase of the last command.
  int period() const { return period_; }
  double phase_rad() const { return state_.phase_rad; }
  // The phase of the command the observed TCP followed (the one before this tick's).
  double observed_phase_rad() const { return previous_phase_; }
  // The coaching error of this tick along x (P1 eq 17), forcing-term units.
  double coach_error() const { return coach_error_[0]; }
  // The force from outside on the tool along x of W as coaching senses it (coach.sensing) [N].
  double sensed_push_n() const { return tutor_force_n_.x(); }
  bool out_of_reach() const { return out_of_reach_; }
  double lowest_z_m() const { return z_; }
  // A new wiping period began at this tick (the DMP's phase wrapped through 2 pi).
  bool period_wrapped() const { return in_contact_ && state_.phase_rad < previous_phase_; }
  double contact_time_s() const { return contact_time_s_; }
  double measured_n() const { return measured_n_; }
  double desired_now_n() const { return desired_now_n_; }
  const Eigen::Vector3d& tcp_W() const { return tcp_W_; }
  double desired_x() const { return state_.y[0]; }
  // The x of the command the observed TCP followed.
  double observed_desired_x() const { return previous_x_m_; }
  double desired_z() const { return state_.y[1]; }
  // The DMP as adapted so far, and its state when the wiping began (at the table's height).
  const PeriodicDmp& dmp() const { return dmp_; }
  const PeriodicDmpState& start_state() const { return start_state_; }

 private:
  static ForceAdaptationParams adaptation_params(const TableWipeConfig& c,
                                                 ForceAdaptationMethod method) {
    ForceAdaptationParams adapt;
    adapt.method = method;
    adapt.dof = 1;               // z
    adapt.pressing_sign = -1.0;  // moving towards -z presses harder
    adapt.force_gain_m_per_n_s = c.k_p;
    adapt.derivative_gain_m_per_n = c.k_d;
    adapt.direct_gain_per_n = c.k_direct;
    adapt.diff_gain_m_per_n = c.k_diff * kDiffGainRateHz / c.world.control_rate_hz;
    adapt.p_floor = c.p_floor;
    return adapt;
  }

  // P1 V: the tutor's push as the arm senses it (the force on the tool along x beyond the dead
  // zone, eq 18, read by the wrist sensor or from the joint torques) or the marker's repulsive
  // field (eq 19, along x, away from the marker) is the learning error of the x weights (eq 17);
  // the height weights stay the force adaptation's (always from the wrist).
  void coach(const ArmObservation& o) {
    coach_error_[0] = 0.0;
    if (c_.coach_mode == CoachMode::kForce && o.coaching) {
      force_coaching_error(push_params_, tutor_force_n_, push_error_);
      coach_error_[0] = push_error_.x();
    } else if (c_.coach_mode == CoachMode::kGesture && o.marker_seen) {
      const double x_m = o.X_WTcp.translation().x();
      const double away = x_m >= o.p_WMarker_W.x() ? 1.0 : -1.0;
      coach_error_[0] = away * gesture_field_error(field_, std::abs(x_m - o.p_WMarker_W.x()), true);
    }
    if (coach_error_[0] != 0.0) coaching_.step(dmp_, activation_, coach_error_);
  }

  const TableWipeConfig& c_;
  double dt_s_;
  PeriodicDmp dmp_;
  PeriodicDmpState state_;
  PeriodicDmpState start_state_;
  PeriodicDmpWorkspace workspace_;
  BasisActivation activation_;
  ForceAdaptation adaptation_;
  Coaching coaching_;
  ForceCoachingParams push_params_;
  GestureFieldParams field_;
  Eigen::VectorXd coach_error_;
  Eigen::Vector3d tutor_force_n_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d push_error_ = Eigen::Vector3d::Zero();
  int period_ = 0;
  Eigen::VectorXd no_velocity_coupling_;
  Eigen::VectorXd acceleration_coupling_;
  Eigen::VectorXd goal_;
  Eigen::Isometry3d X_WT0_;
  double z_;
  bool in_contact_ = false;
  int pressing_ticks_ = 0;
  bool out_of_reach_ = false;
  double contact_time_s_ = -1.0;
  std::int64_t wipe_start_tick_ = 0;
  double previous_phase_ = 0.0;
  double previous_x_m_ = 0.0;
  double measured_n_ = 0.0;
  double desired_now_n_ = 0.0;
  Eigen::Vector3d tcp_W_ = Eigen::Vector3d::Zero();
};

// The Bullet world with the tutor of P1 V in it. Over the coached periods the tutor watches the
// arm's rhythm (its DMP phase) and, over the window of phases, pushes the arm along x
// (World::add_link_force: on the tool link at its origin, which the wrist sensor reads, or on the
// forearm link at its centre of mass, which only the joint torques feel) or moves
// the marker body along with the hand, beside it (+y, clear of the arm) and beyond it along x
// (away from the path's centre): from the field's radius at the window's edges in to
// coach.marker_offset_m at its centre (the push's cos^2 profile), so that the repulsion of P1 eq 19
// fades to zero at the edges. Otherwise the marker is parked out of sight. The arm also observes
// that a tutor is coaching (P1's button).
class TutorWorld final : public EpisodeWorld {
 public:
  TutorWorld(const TableWipeConfig& c, BulletArmsWorld& world, const WipeController& arm,
             MultiBodyHandle robot, int push_link, bool push_at_com, BodyHandle marker,
             double path_centre_x_m)
      : c_(c),
        world_(world),
        arm_(arm),
        robot_(robot),
        push_link_(push_link),
        push_at_com_(push_at_com),
        marker_(marker),
        path_centre_x_m_(path_centre_x_m) {
    if (marker_.index >= 0) X_WMarkerParked_ = world_.scene().world().body_pose(marker_);
    X_WMarker_ = X_WMarkerParked_;
  }

  Plant plant() const override { return world_.plant(); }
  int arms() const override { return world_.arms(); }
  void observe(int arm, ArmObservation& o) override {
    world_.observe(arm, o);
    o.coaching = coaching();
    o.marker_seen = marker_shown_;
    if (marker_shown_) o.p_WMarker_W = X_WMarker_.translation();
  }
  void command(int arm, const ArmCommand& command) override { world_.command(arm, command); }
  void step() override {
    World& world = world_.scene().world();
    push_n_ = 0.0;
    const bool now = coaching();
    if (now && c_.coach_mode == CoachMode::kForce) {
      push_n_ = c_.coach_force_n * coach_window_bump(c_, arm_.phase_rad());
      if (push_n_ != 0.0) {
        const MultiBody& body = world.multibody(robot_);
        world.add_link_force(robot_, push_link_, Eigen::Vector3d(push_n_, 0.0, 0.0),
                             push_at_com_ ? body.com_pose(push_link_).translation()
                                          : body.link_pose(push_link_).translation());
      }
    }
    const bool show =
        now && c_.coach_mode == CoachMode::kGesture && in_coach_window(c_, arm_.phase_rad());
    if (show) {
      const Eigen::Vector3d& hand_W = arm_.tcp_W();
      const double radius_m = GestureFieldParams{}.radius_m;
      const double distance_m = radius_m - (radius_m - c_.coach_marker_offset_m) *
                                               coach_window_bump(c_, arm_.phase_rad());
      X_WMarker_.translation() << hand_W.x() +
                                      std::copysign(distance_m, hand_W.x() - path_centre_x_m_),
          hand_W.y() + kMarkerAsideM, hand_W.z();
      world.set_body_pose(marker_, X_WMarker_);
    } else if (marker_shown_) {
      X_WMarker_ = X_WMarkerParked_;
      world.set_body_pose(marker_, X_WMarker_);
    }
    marker_shown_ = show;
    world_.step();
  }
  const Status& status() const override { return world_.status(); }
  const World* bullet_world() const override { return world_.bullet_world(); }

  // The tutor's push along x of W in the last physics step [N].
  double push_n() const { return push_n_; }
  bool marker_shown() const { return marker_shown_; }

 private:
  bool coaching() const { return arm_.in_contact() && c_.coached(arm_.period()); }

  const TableWipeConfig& c_;
  BulletArmsWorld& world_;
  const WipeController& arm_;
  MultiBodyHandle robot_;
  int push_link_;
  bool push_at_com_;
  BodyHandle marker_;
  double path_centre_x_m_;
  Eigen::Isometry3d X_WMarkerParked_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_WMarker_ = Eigen::Isometry3d::Identity();
  bool marker_shown_ = false;
  double push_n_ = 0.0;
};

// Per wiping period: the force error and whether the pad touches the table; the wiped area.
class WipeHooks final : public EpisodeHooks {
 public:
  WipeHooks(const TableWipeConfig& c, const WipeRobot& robot, TraceRecorder& trace,
            BulletArmsWorld& world, const WipeController& arm, const TutorWorld& tutor,
            const Eigen::Vector3d& table_centre_W, double path_half_m,
            const Eigen::Vector2d& footprint_half_W, bool holds_sponge, int phase_bins)
      : c_(c),
        trace_(trace),
        world_(world),
        arm_(arm),
        tutor_(tutor),
        holds_sponge_(holds_sponge),
        pad_(holds_sponge ? BodyRef(world.scene().body("sponge"))
                          : BodyRef(world.scene().robot(robot.name),
                                    world.scene()
                                        .world()
                                        .multibody(world.scene().robot(robot.name))
                                        .link_index(robot.tool_link))),
        table_(world.scene().body("table")),
        footprint_half_(footprint_half_W),
        cycles_(c.periods, {"force_rms_n", "force_max_abs_error_n", "contact_fraction"}),
        reference_path_(static_cast<std::size_t>(phase_bins)),
        last_path_(static_cast<std::size_t>(phase_bins)) {
    col_x_ = trace.add_column("tcp_x_m");
    col_z_ = trace.add_column("tcp_z_m");
    col_desired_x_ = trace.add_column("desired_x_m");
    col_desired_z_ = trace.add_column("desired_z_m");
    col_force_ = trace.add_column("force_n");
    col_reference_ = trace.add_column("force_desired_n");
    col_contact_ = trace.add_column("contact");
    if (c.coach_mode != CoachMode::kNone) {
      col_push_ = trace.add_column("tutor_force_x_n");
      col_sensed_ = trace.add_column("sensed_force_x_n");
      col_coach_ = trace.add_column("coach_error");
      col_phase_ = trace.add_column("phase_rad");
    }
    // The wiped-area grid over the table around the wiping path.
    const Eigen::Vector2d half(path_half_m + 2.0 * footprint_half_.x(), 2.0 * footprint_half_.y());
    grid_origin_ = table_centre_W.head<2>() - half;
    grid_nx_ = static_cast<int>(std::ceil(2.0 * half.x() / kCellM));
    grid_ny_ = static_cast<int>(std::ceil(2.0 * half.y() / kCellM));
    wiped_.assign(static_cast<std::size_t>(grid_nx_ * grid_ny_), 0);
  }

  Status after_tick(const ArmObservation& /*o*/, bool recording) override {
    const bool touching = world_.scene().world().contact_between(pad_, table_).num_points > 0;
    if (recording) {
      trace_.set(col_x_, arm_.tcp_W().x());
      trace_.set(col_z_, arm_.tcp_W().z());
      trace_.set(col_desired_x_, arm_.desired_x());
      trace_.set(col_desired_z_, arm_.desired_z());
      trace_.set(col_force_, arm_.measured_n());
      trace_.set(col_reference_, arm_.in_contact() ? arm_.desired_now_n() : 0.0);
      trace_.set(col_contact_, touching ? 1.0 : 0.0);
      if (col_push_ >= 0) {
        trace_.set(col_push_, tutor_.push_n());
        trace_.set(col_sensed_, arm_.sensed_push_n());
        trace_.set(col_coach_, arm_.coach_error());
        trace_.set(col_phase_, arm_.observed_phase_rad());
      }
    }
    if (!arm_.in_contact()) return Status::ok();
    if (arm_.period_wrapped() && ticks_ > 0) close_period();
    // The TCP followed the command of the tick before: at a wrap, the end of the last period.
    const int observed_period = arm_.period_wrapped() ? period_ - 1 : period_;
    sample_path(observed_period + arm_.observed_phase_rad() / (2.0 * std::numbers::pi),
                arm_.tcp_W().x(), arm_.observed_desired_x());
    if (period_ < c_.periods) {
      const double error = arm_.desired_now_n() - arm_.measured_n();
      error_.add(error);
      if (touching) ++touching_;
      ++ticks_;
    }
    if (touching) {
      mark_wiped(holds_sponge_
                     ? Eigen::Vector3d(world_.scene().world().body_pose(pad_body()).translation())
                     : arm_.tcp_W());
    }
    return Status::ok();
  }

  // The last period may be cut short by the episode's end.
  void finish() {
    if (ticks_ > 0) close_period();
  }
  int periods_done() const { return period_; }
  std::vector<MetricSet> cycles() { return cycles_.take(period_); }
  double wiped_area_m2() const {
    return static_cast<double>(std::count(wiped_.begin(), wiped_.end(), 1)) * kCellM * kCellM;
  }

  // The largest change of the path along x between the last period and the reference period
  // (the one before coaching) over the phase bins seen in both: inside the coached window, and
  // outside it beyond the guard (metric.guard_kernels kernel spacings past either edge); the bins
  // in the guard count for neither. Of the TCP (tcp = true) or of the DMP's command.
  struct PathChange {
    double inside_m = 0.0;
    double outside_m = 0.0;
  };
  PathChange path_change(bool tcp) const {
    PathChange change;
    const double half_rad = 0.5 * c_.coach_width_deg * kDeg;
    const double guard_rad = c_.guard_kernels * 2.0 * std::numbers::pi / c_.kernels;
    const auto bins = static_cast<double>(last_path_.size());
    for (std::size_t i = 0; i < last_path_.size(); ++i) {
      const PathSample& a = reference_path_[i];
      const PathSample& b = last_path_[i];
      if (!a.seen || !b.seen) continue;
      const double phi = 2.0 * std::numbers::pi * (static_cast<double>(i) + 0.5) / bins;
      const double d = std::abs(phase_offset(phi, c_.coach_center_deg * kDeg));
      const double moved = tcp ? std::abs(b.tcp_x_m - a.tcp_x_m) : std::abs(b.dmp_x_m - a.dmp_x_m);
      if (d <= half_rad) {
        change.inside_m = std::max(change.inside_m, moved);
      } else if (d > half_rad + guard_rad) {
        change.outside_m = std::max(change.outside_m, moved);
      }
    }
    return change;
  }

 private:
  void close_period() {
    if (period_ < c_.periods) {
      MetricSet& m = cycles_[period_];
      m.set("force_rms_n", error_.rms());
      m.set("force_max_abs_error_n", error_.max_abs);
      m.set("contact_fraction", static_cast<double>(touching_) /
                                    static_cast<double>(std::max<std::int64_t>(ticks_, 1)));
      ++period_;
    }
    error_.clear();
    touching_ = 0;
    ticks_ = 0;
  }

  // The path at the centres of the phase bins of the reference and the last period, linearly
  // interpolated between this tick's sample and the last one (at `turns`, periods and fraction of
  // a period since the first contact).
  void sample_path(double turns, double tcp_x_m, double dmp_x_m) {
    const auto bins = static_cast<double>(last_path_.size());
    if (has_previous_ && turns > previous_turns_) {
      // Bin centres in (previous_turns_, turns]: u_k = (k + 0.5) / bins.
      const double first = std::floor(previous_turns_ * bins - 0.5) + 1.0;
      for (double k = first; (k + 0.5) / bins <= turns; k += 1.0) {
        const double u = (k + 0.5) / bins;
        const int period = static_cast<int>(std::floor(u));
        if (period != c_.coach_first_period - 1 && period != c_.periods - 1) continue;
        const double a = (u - previous_turns_) / (turns - previous_turns_);
        const auto bin = static_cast<std::size_t>(
            std::clamp(k - static_cast<double>(period) * bins, 0.0, bins - 1.0));
        PathSample& sample = (period == c_.periods - 1 ? last_path_ : reference_path_)[bin];
        sample.tcp_x_m = previous_tcp_x_m_ + a * (tcp_x_m - previous_tcp_x_m_);
        sample.dmp_x_m = previous_dmp_x_m_ + a * (dmp_x_m - previous_dmp_x_m_);
        sample.seen = true;
      }
    }
    has_previous_ = true;
    previous_turns_ = turns;
    previous_tcp_x_m_ = tcp_x_m;
    previous_dmp_x_m_ = dmp_x_m;
  }

  // The cells under the tool's footprint, centred on the TCP, count as wiped.
  void mark_wiped(const Eigen::Vector3d& tcp_W) {
    const Eigen::Vector2d lo = tcp_W.head<2>() - footprint_half_;
    const int i0 = static_cast<int>(std::floor((lo.x() - grid_origin_.x()) / kCellM));
    const int j0 = static_cast<int>(std::floor((lo.y() - grid_origin_.y()) / kCellM));
    const int nx = static_cast<int>(std::lround(2.0 * footprint_half_.x() / kCellM));
    const int ny = static_cast<int>(std::lround(2.0 * footprint_half_.y() / kCellM));
    for (int i = std::max(i0, 0); i < std::min(i0 + nx, grid_nx_); ++i) {
      for (int j = std::max(j0, 0); j < std::min(j0 + ny, grid_ny_); ++j) {
        wiped_[static_cast<std::size_t>(i * grid_ny_ + j)] = 1;
      }
    }
  }

  struct PathSample {
    double tcp_x_m = 0.0;
    double dmp_x_m = 0.0;
    bool seen = false;
  };

  const TableWipeConfig& c_;
  TraceRecorder& trace_;
  BulletArmsWorld& world_;
  const WipeController& arm_;
  const TutorWorld& tutor_;
  BodyHandle pad_body() const { return BodyHandle{pad_.index}; }

  bool holds_sponge_;
  BodyRef pad_;  // the held sponge, or the tool link
  BodyHandle table_;
  Eigen::Vector2d footprint_half_;
  WindowMetrics cycles_;
  int col_x_, col_z_, col_desired_x_, col_desired_z_, col_force_, col_reference_, col_contact_;
  int col_push_ = -1;
  int col_sensed_ = -1;
  int col_coach_ = -1;
  int col_phase_ = -1;
  std::vector<PathSample> reference_path_;
  std::vector<PathSample> last_path_;
  bool has_previous_ = false;
  double previous_turns_ = 0.0;
  double previous_tcp_x_m_ = 0.0;
  double previous_dmp_x_m_ = 0.0;
  WindowStats error_;
  std::int64_t touching_ = 0;
  std::int64_t ticks_ = 0;
  int period_ = 0;
  Eigen::Vector2d grid_origin_ = Eigen::Vector2d::Zero();
  int grid_nx_ = 0;
  int grid_ny_ = 0;
  std::vector<char> wiped_;
};

class TableWipeTask final : public BoundTask<TableWipeConfig> {
 public:
  TableWipeTask()
      : BoundTask("table-wipe",
                  "A KUKA LWR in Bullet wipes a table with a learned periodic DMP under force "
                  "adaptation from its wrist sensor: velocity-resolved, Direct and Diff (P1)",
                  choice_names(kMethods), make_binding()) {}

  TaskResult run_config(const TableWipeConfig& c, std::string_view controller,
                        TaskContext& context) const override {
    EpisodeClock clock = c.world.clock();
    const double dt_s = clock.control_dt_s();
    const ForceAdaptationMethod method = choice_value(kMethods, controller);
    const WipeRobot robot = wipe_robot(c.robot);
    refuse_unproducible_reference(c);
    refuse_coaching_without_reference(c);
    refuse_force_settings_without_force_coaching(c);
    std::optional<DmpFile> loaded;
    if (!c.dmp_from.empty()) loaded = read_start_dmp(c.dmp_from);
    const double frequency_hz =
        loaded ? std::get<PeriodicDmp>(loaded->dmp).omega_rad_per_s() / (2.0 * std::numbers::pi)
               : c.demo_frequency_hz;
    const double period_s = 1.0 / frequency_hz;
    if (period_s < 8.0 * dt_s) {
      throw InputError((loaded ? "dmp.from = " + c.dmp_from.string() + ": its frequency "
                               : "demo.frequency_hz = ") +
                       format_double(frequency_hz) + " Hz leaves fewer than 8 control ticks per " +
                       "period at " + format_double(c.world.control_rate_hz) + " Hz");
    }
    // Half the wiping path's extent along x: the demonstration's base oscillation and its
    // harmonics stay within 2 amplitudes; a loaded path is measured, one period rolled out.
    const double path_half_m =
        loaded ? std::max(2.0 * c.demo_amplitude_m, 1.1 * path_half_extent_m(*loaded, dt_s))
               : 2.0 * c.demo_amplitude_m;
    const double table_length_m = table_length(path_half_m);
    if (c.surface == SurfaceShape::kCurved && c.radius_m <= 0.5 * table_length_m) {
      throw InputError("surface.radius_m = " + format_double(c.radius_m) +
                       " must exceed half the table's length, " +
                       format_double(0.5 * table_length_m) + " m (twice the path's half extent " +
                       format_double(path_half_m) + " m + 0.15)");
    }

    // The arm's start above the table (start_configuration()).
    Eigen::VectorXd q0;
    Eigen::Isometry3d X_WT0;
    {
      BulletArmsWorld probe(build_scene(scene_spec(c, robot, Eigen::Vector3d::Zero(), 0.0, false,
                                                   Eigen::Vector3d(0.0, 0.0, -1.0)),
                                        *context.assets),
                            arm_specs(c, robot));
      const RobotModel& model = *probe.scene().robot_model(robot.name);
      q0 = start_configuration(c.robot, model);
      probe.set_robot_configuration(0, q0);
      X_WT0 = probe.tcp_pose(0);
    }
    // The table's centre under the TCP's start (its top there `table.below_m` down).
    const Eigen::Vector3d table_centre =
        X_WT0.translation() + Eigen::Vector3d(c.table_x_m, 0.0, -c.table_below_m);
    // The tool's footprint on the table, half its extent along x and y of W: the held sponge's,
    // or the tool link's face.
    const Eigen::Vector3d p_WSponge = X_WT0.translation() - Eigen::Vector3d(0, 0, kSpongeBelowTcpM);
    const Eigen::Matrix3d R = X_WT0.linear().cwiseAbs();
    const Eigen::Vector2d footprint_half_W =
        holds_sponge(c)
            ? kSpongeHalfM
            : Eigen::Vector2d(R(0, 0) * robot.tool_half_m.x() + R(0, 1) * robot.tool_half_m.y(),
                              R(1, 0) * robot.tool_half_m.x() + R(1, 1) * robot.tool_half_m.y());

    FrequencyEstimate estimate;
    auto [dmp, initial] = [&]() -> std::pair<PeriodicDmp, PeriodicDmpState> {
      if (loaded) {
        // The saved path is relative to the table's centre: move it there, and start above the
        // table as the demonstrated path would.
        const Eigen::Vector2d centre_xz(table_centre.x(), table_centre.z());
        PeriodicDmp saved = std::get<PeriodicDmp>(loaded->dmp);
        saved.set_goal(saved.goal() + centre_xz);
        PeriodicDmpState start = *loaded->periodic_initial;
        start.y += centre_xz;
        start.y[1] = table_centre.z() + c.demo_height_m;
        return {std::move(saved), start};
      }
      // Learn the wiping path: the demonstration's base frequency, one period cut out of it, a
      // periodic DMP fitted to it. The demonstration is made `demo.height_m` above the table's
      // centre height (the robot does not use that height: it finds the table by touch).
      const Eigen::Vector3d demo_start(X_WT0.translation().x(), 0.0,
                                       table_centre.z() + c.demo_height_m);
      const Eigen::MatrixXd demo =
          demonstration(c, demo_start, dt_s, context.streams[RngStream::kInit]);
      estimate = extract_frequency(demo.col(0), dt_s, c.freq_method);
      PeriodicDmpParams dmp_params;
      dmp_params.kernels = c.kernels;
      dmp_params.kernel_overlap = c.kernel_overlap;
      const Eigen::Index rows = estimate.period_end - estimate.period_begin;
      PeriodicDmpFit fit =
          fit_periodic_dmp(dmp_params, demo.middleRows(estimate.period_begin, rows), dt_s,
                           estimate.frequency_rad_per_s);
      return {std::move(fit.dmp), fit.initial_state};
    }();
    // Gesture: the marker is parked far above the table until the tutor brings it to the hand.
    Eigen::Isometry3d X_WMarkerParked = Eigen::Isometry3d::Identity();
    X_WMarkerParked.translation() = X_WT0.translation() + Eigen::Vector3d(0.0, kMarkerAsideM, 1.0);
    // The approach starts above the path's first point.
    Eigen::Isometry3d X_WStart = X_WT0;
    X_WStart.translation().x() = initial.y[0];
    WipeController arm(c, method, std::move(dmp), initial, X_WStart, dt_s);

    SceneSpec spec = scene_spec(c, robot, table_centre, table_length_m, true, p_WSponge);
    if (c.coach_mode == CoachMode::kGesture) {
      BodySpec marker;
      marker.name = "marker";
      marker.shape = BodyShape::kSphere;
      marker.radius_m = 0.01;
      marker.mass_kg = 0.0;  // held by the tutor: moved, never pushed
      marker.X_WB = X_WMarkerParked;
      spec.bodies.push_back(marker);
    }
    BulletArmsWorld world(build_scene(spec, *context.assets), arm_specs(c, robot));
    world.set_robot_configuration(0, q0);
    if (holds_sponge(c)) {
      // The hand holds the sponge where it was placed (a weld, felt by the wrist sensor); its
      // mass is the arm's load data.
      Scene& scene = world.scene();
      const MultiBodyHandle handle = scene.robot(robot.name);
      scene.world().make_grasp(handle, scene.world().multibody(handle).link_index(robot.tool_link),
                               scene.body("sponge"));
      world.set_tool_load(0, scene.body("sponge"), kSpongeMassKg);
    }
    const MultiBodyHandle robot_handle = world.scene().robot(robot.name);
    const bool on_forearm = c.coach_push_link == CoachPushLink::kForearm;
    TutorWorld tutor(
        c, world, arm, robot_handle,
        world.scene()
            .world()
            .multibody(robot_handle)
            .link_index(on_forearm ? robot.forearm_link : robot.tool_link),
        on_forearm,
        c.coach_mode == CoachMode::kGesture ? world.scene().body("marker") : BodyHandle{},
        arm.dmp().goal()[0]);
    WipeHooks hooks(c, robot, context.trace, world, arm, tutor, table_centre, path_half_m,
                    footprint_half_W, holds_sponge(c),
                    std::max(1, static_cast<int>(std::floor(period_s / dt_s))));
    ArmController* const arms[] = {&arm};
    clock.ticks = clock.ticks_in(c.approach_max_s + c.periods * period_s + 2.0 * dt_s);

    TaskResult result;
    result.plant = Plant::kBullet;
    const EpisodeStats stats =
        run_episode(clock, tutor, arms, PeerChannelParams{}, PeerTopology::none(1), hooks, context);
    hooks.finish();
    result.take(stats);
    result.cycles = hooks.cycles();
    result.metrics_from_last_cycle();
    result.metrics.set("frequency_hz", loaded ? frequency_hz : estimate.frequency_hz);
    if (!loaded) {
      result.metrics.set("frequency_error", std::abs(estimate.frequency_hz - c.demo_frequency_hz) /
                                                c.demo_frequency_hz);
    }
    result.metrics.set("contact_time_s", arm.contact_time_s());
    result.metrics.set("periods_wiped", static_cast<double>(hooks.periods_done()));
    result.metrics.set("wiped_area_m2", hooks.wiped_area_m2());
    if (c.coach_first_period < c.periods - 1 && hooks.periods_done() >= c.periods) {
      const auto commanded = hooks.path_change(false);
      const auto tcp = hooks.path_change(true);
      result.metrics.set("path_change_inside_m", commanded.inside_m);
      result.metrics.set("path_change_outside_m", commanded.outside_m);
      result.metrics.set("tcp_path_change_inside_m", tcp.inside_m);
      result.metrics.set("tcp_path_change_outside_m", tcp.outside_m);
    }
    result.labels.emplace_back("dmp", loaded ? c.dmp_from.string() : "demonstration");
    if (!c.dmp_save.empty()) save_dmp(c, arm, table_centre, loaded ? &*loaded : nullptr, dt_s);
    if (result.status.is_ok() && arm.out_of_reach()) {
      result.status = Status::failed(
          "table_out_of_reach: the TCP stopped following the approach "
          "at z = " +
          format_double(arm.lowest_z_m()) + " m in W without touching the table");
    } else if (result.status.is_ok() && !arm.in_contact()) {
      result.status = Status::failed(
          "contact_not_found within approach.max_s = " + format_double(c.approach_max_s) + " s");
    }
    if (result.status.is_ok()) {
      result.status = goal_at_least(result.metrics, "contact_fraction", c.goal_contact,
                                    "goal.contact_fraction");
    }
    if (result.status.is_ok()) {
      result.status =
          check_goals(result.metrics, {{"force_rms_n", c.goal_force_rms_n, "goal.force_rms_n"}});
    }
    return result;
  }

 private:
  static bool holds_sponge(const TableWipeConfig& c) { return c.sponge_mesh; }

  // ARMAR's idle left arm is held where it was set by the robot's joint servo, with gains of its
  // own: the servo's default damping (100 N m s/rad, for the platform and the hip) is far past the
  // explicit step's stability bound c < 2 M_ii / dt of its light forearm and wrist (M_ii of a few
  // 1e-3 kg m^2: the bound is a few N m s/rad at 1 ms). There it chattered at half the physics
  // rate against its velocity limit and shook the robot: the right wrist read its own hand's
  // shaking, +-1.7 N per axis sampled at one phase by a 500 Hz control, as a steady force.
  // With coach.sensing = torque the arm also senses through its joint-torque residual.
  static std::vector<ArmSpec> arm_specs(const TableWipeConfig& c, const WipeRobot& robot) {
    ArmSpec arm{robot.name, robot.chain, "wrist"};
    arm.joint_torque_wrench =
        c.coach_mode == CoachMode::kForce && c.coach_sensing == CoachSensing::kTorque;
    if (std::string_view(robot.name) == "armar") {
      for (const char* joint : {"left_shoulder1", "left_shoulder2", "left_upperarm", "left_elbow",
                                "left_underarm", "left_wrist1", "left_wrist2"}) {
        arm.servo_dofs.push_back({joint, kIdleArmStiffness, kIdleArmDamping});
      }
    }
    return {arm};
  }

  // The start configuration: the LWR's pad face down (its normal within 2.4 degrees of -z) 0.62 m
  // from its base; ARMAR's upper arm
  // hanging, its elbow bent 75 degrees and its wrist 49 degrees down, the hand 47 degrees below
  // the horizontal ahead of it (its TCP 0.53 m ahead of the platform, 0.99 m high; the table 8 cm
  // lower clears the torso's underside at 0.94 m).
  static Eigen::VectorXd start_configuration(RobotKind kind, const RobotModel& model) {
    if (kind == RobotKind::kLwr) {
      Eigen::VectorXd q0(7);
      q0 << 0.0, 0.7, 0.0, -1.3, 0.0, 1.1, 0.0;
      return q0;
    }
    Eigen::VectorXd q = model.neutral_configuration();
    q[model.dof_index("right_shoulder1").value] = -0.15;
    q[model.dof_index("right_elbow").value] = -1.3;
    q[model.dof_index("right_wrist2").value] = 0.85;
    return q;
  }

  // A reference the impedance cannot produce is refused before the run: a contact cannot pull,
  // so a sine whose trough is at or below zero force is out.
  static void refuse_unproducible_reference(const TableWipeConfig& c) {
    if (c.reference == ReferenceShape::kSine && c.force_amplitude_n >= c.force_n) {
      throw InputError("reference.amplitude_n = " + format_double(c.force_amplitude_n) +
                       " must be below reference.force_n = " + format_double(c.force_n) +
                       ": the sine would ask the tool to pull on the table");
    }
  }

  // Coaching needs a reference period before it and an uncoached last period after it.
  static void refuse_coaching_without_reference(const TableWipeConfig& c) {
    if (c.coach_mode != CoachMode::kNone &&
        c.coach_first_period + c.coach_periods > c.periods - 1) {
      throw InputError("coach.first_period = " + std::to_string(c.coach_first_period) +
                       " and coach.periods = " + std::to_string(c.coach_periods) +
                       " must leave the last of periods = " + std::to_string(c.periods) +
                       " uncoached (the path's change is measured there)");
    }
  }

  // coach.sensing and coach.push_link are of the tutor's push: set away from their defaults without
  // it they would do nothing.
  static void refuse_force_settings_without_force_coaching(const TableWipeConfig& c) {
    if (c.coach_mode == CoachMode::kForce) return;
    const std::string mode = choice_name(kCoachModes, c.coach_mode);
    if (c.coach_sensing != CoachSensing::kWrist) {
      throw InputError("coach.sensing = " + choice_name(kCoachSensings, c.coach_sensing) +
                       " senses the tutor's push of coach.mode = force; got coach.mode = " + mode);
    }
    if (c.coach_push_link != CoachPushLink::kTool) {
      throw InputError("coach.push_link = " + choice_name(kCoachPushLinks, c.coach_push_link) +
                       " places the tutor's push of coach.mode = force; got coach.mode = " + mode);
    }
  }

  // dmp.from: a periodic DMP of two columns (x and z) with its initial state.
  static DmpFile read_start_dmp(const std::filesystem::path& path) {
    const std::string expected =
        "expected a periodic DMP of x and z in the `tandem dmp` JSON format, as dmp.save writes";
    DmpFile file = [&] {
      try {
        return read_dmp_file(path);
      } catch (const InputError& e) {
        throw InputError("dmp.from: " + std::string(e.what()) + " (" + expected + ")");
      }
    }();
    const auto* dmp = std::get_if<PeriodicDmp>(&file.dmp);
    if (dmp == nullptr || dmp->dofs() != 2 || !file.periodic_initial) {
      throw InputError("dmp.from: " + path.string() + ": " + expected + "; got a " +
                       (dmp == nullptr
                            ? "discrete DMP"
                            : std::to_string(dmp->dofs()) + "-column periodic DMP" +
                                  (file.periodic_initial ? "" : " without initial_state")));
    }
    return file;
  }

  // Half the extent along x of one period of a loaded path about its goal [m].
  static double path_half_extent_m(const DmpFile& file, double dt_s) {
    const auto& dmp = std::get<PeriodicDmp>(file.dmp);
    PeriodicDmpState state = *file.periodic_initial;
    PeriodicDmpWorkspace ws = dmp.make_workspace();
    const double period_s = 2.0 * std::numbers::pi / dmp.omega_rad_per_s();
    const auto ticks = static_cast<int>(std::ceil(2.0 * period_s / dt_s));
    double half = 0.0;
    for (int i = 0; i < ticks; ++i) {
      dmp.step(state, dt_s, ws);
      half = std::max(half, std::abs(state.y[0] - dmp.goal()[0]));
    }
    return half;
  }

  // dmp.save: the adapted DMP with x and z relative to the table's centre, its initial state the
  // one the wiping began with.
  static void save_dmp(const TableWipeConfig& c, const WipeController& arm,
                       const Eigen::Vector3d& table_centre, const DmpFile* loaded, double dt_s) {
    const Eigen::Vector2d centre_xz(table_centre.x(), table_centre.z());
    PeriodicDmp dmp = arm.dmp();
    dmp.set_goal(dmp.goal() - centre_xz);
    PeriodicDmpState initial = arm.start_state();
    initial.y -= centre_xz;
    DmpFile file{{"x_table_m", "z_table_m"}, std::move(dmp), initial, {}};
    file.provenance.demo = loaded ? loaded->provenance.demo + ", adapted by table-wipe"
                                  : "table-wipe's generated demonstration, adapted by table-wipe";
    file.provenance.dt_s = dt_s;
    file.provenance.rms_error = Eigen::VectorXd::Zero(2);
    file.provenance.range = Eigen::VectorXd::Zero(2);
    write_file_atomically(c.dmp_save, dmp_file_to_json(file));
  }

  static SceneSpec scene_spec(const TableWipeConfig& c, const WipeRobot& robot,
                              const Eigen::Vector3d& table_centre, double table_length_m,
                              bool with_table, const Eigen::Vector3d& X_WSponge) {
    SceneSpec spec;
    spec.world.step_s = c.world.physics_dt_s;
    spec.world.solver_iterations = c.world.solver_iterations;
    spec.robots.push_back({robot.name, robot.urdf, Eigen::Isometry3d::Identity(), true, {}});
    spec.sensors.push_back({"wrist", robot.name, robot.tool_link});
    if (holds_sponge(c)) {
      BodySpec sponge;
      sponge.name = "sponge";
      sponge.shape = BodyShape::kMesh;
      sponge.mesh = "meshes/sponge.stl";
      sponge.mass_kg = kSpongeMassKg;
      sponge.X_WB.translation() = X_WSponge;
      sponge.material.friction = 1.0;  // friction coefficients multiply: the table's is the pair's
      spec.bodies.push_back(sponge);
    }
    if (with_table) {
      BodySpec table;
      table.name = "table";
      const double thickness_m = 0.04;
      table.size_m = Eigen::Vector3d(table_length_m, 0.4, thickness_m);
      table.mass_kg = 0.0;
      table.material.friction = c.friction;
      table.material.contact_stiffness_n_per_m = c.sponge_stiffness;
      table.material.contact_damping_n_s_per_m = c.sponge_damping;
      if (c.surface == SurfaceShape::kCurved || c.surface == SurfaceShape::kWavy) {
        table.shape = BodyShape::kMesh;
        table.mesh_data = surface_mesh(c, table.size_m.x(), table.size_m.y());
        table.X_WB.translation() = table_centre;
        spec.bodies.push_back(table);
        return spec;
      }
      const double slope_rad =
          c.surface == SurfaceShape::kTilted ? c.slope_deg * std::numbers::pi / 180.0 : 0.0;
      // Rising towards +x: a rotation about -y. The top face passes through table_centre.
      const Eigen::Matrix3d R(Eigen::AngleAxisd(-slope_rad, Eigen::Vector3d::UnitY()));
      table.X_WB.linear() = R;
      table.X_WB.translation() = table_centre - R * Eigen::Vector3d(0.0, 0.0, 0.5 * thickness_m);
      spec.bodies.push_back(table);
    }
    return spec;
  }
};

}  // namespace

std::unique_ptr<Task> make_table_wipe_task() { return std::make_unique<TableWipeTask>(); }

}  // namespace tandem
