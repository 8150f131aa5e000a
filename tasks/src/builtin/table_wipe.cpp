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

const ChoiceTable<RobotKind> kRobots{{"lwr", RobotKind::kLwr}, {"armar3", RobotKind::kArmar3}};
const ChoiceTable<SurfaceShape> kSurfaces{{"flat", SurfaceShape::kFlat},
                                          {"tilted", SurfaceShape::kTilted},
                                          {"curved", SurfaceShape::kCurved},
                                          {"wavy", SurfaceShape::kWavy}};
const ChoiceTable<ReferenceShape> kReferences{{"constant", ReferenceShape::kConstant},
                                              {"sine", ReferenceShape::kSine}};
const ChoiceTable<ForceAdaptationMethod> kMethods{
    {"velocity-resolved", ForceAdaptationMethod::kVelocityResolved},
    {"direct", ForceAdaptationMethod::kDirect},
    {"diff", ForceAdaptationMethod::kDiff}};
const ChoiceTable<FrequencyMethod> kFrequencyMethods{{"afo-pool", FrequencyMethod::kAfoPool},
                                                     {"afo-fourier", FrequencyMethod::kAfoFourier}};

// The wiping arm of a robot: its scene name, URDF, chain, and the tool link that carries the
// wrist sensor and touches the table, with half its face in that link's x and y [m].
struct WipeRobot {
  const char* name;
  const char* urdf;
  const char* chain;
  const char* tool_link;
  Eigen::Vector2d tool_half_m;
};

// The LWR's pad on its flange is 40 x 40 mm, its face the TCP (robots/lwr/lwr.urdf); ARMAR-III's
// right hand is an 80 x 40 x 140 mm box whose end is 10 mm beyond its TCP
// (robots/armar3/armar3.urdf). ARMAR's hand cannot face the table (its wrist bends 51 degrees at
// most while its elbow does not overextend): it wipes tilted, with its end's lower edge.
WipeRobot wipe_robot(RobotKind kind) {
  if (kind == RobotKind::kArmar3) {
    return {"armar", "robots/armar3/armar3.urdf", "right_arm", "right_hand", {0.04, 0.02}};
  }
  return {"lwr", "robots/lwr/lwr.urdf", "arm", "lwr_pad", {0.02, 0.02}};
}

// The sponge (meshes/sponge.stl, 100 x 70 x 30 mm, its frame at the centre of its bottom face),
// held level under the tool with its long side along x: its top 15 mm below the TCP, so that its
// face is also below ARMAR's tilted hand.
constexpr double kSpongeBelowTcpM = 0.045;
const Eigen::Vector2d kSpongeHalfM(0.05, 0.035);
// The approach stops when the TCP lags this far above its descending target [m]: the arm cannot
// go lower there.
constexpr double kLostTrackM = 0.05;
// The approach ends when the wrist has read half the reference force over this many ticks.
constexpr int kContactTicks = 3;
// Cells of the wiped-area grid [m].
constexpr double kCellM = 0.005;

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
  double k_p = 0.0;
  double k_d = 0.0;
  double k_direct = 0.0;
  double k_diff = 0.0;
  double p_floor = 0.0;
  ImpedanceConfig impedance;
  double goal_force_rms_n = 0.0;
  double goal_contact = 0.0;
};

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
         "Diff gain k_l (P1 eq 16), path displacement per N");
  b.real("adapt.p_floor", &C::p_floor, 0.1, positive, "",
         "lower bound on the ILWR P_i (keeps Direct and Diff adapting)");
  b.include(&C::impedance, impedance_binding("impedance", {1000.0, 500.0, 100.0, 60.0, 1.0}));
  b.real("goal.force_rms_n", &C::goal_force_rms_n, 2.0, positive, "N",
         "goal: RMS force error over the last period at most this");
  b.real("goal.contact_fraction", &C::goal_contact, 0.95, ParamRange::closed(0.0, 1.0), "",
         "goal: the pad touches the table over at least this fraction of the last period");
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
                 const PeriodicDmpState& initial, const Eigen::Isometry3d& X_WT0, double dt_s,
                 bool tare)
      : c_(c),
        dt_s_(dt_s),
        tare_(tare),
        dmp_(std::move(dmp)),
        state_(initial),
        start_state_(initial),
        workspace_(dmp_.make_workspace()),
        activation_(dmp_.kernels()),
        adaptation_(dmp_, adaptation_params(c, method)),
        no_velocity_coupling_(Eigen::VectorXd::Zero(2)),
        acceleration_coupling_(Eigen::VectorXd::Zero(2)),
        goal_(dmp_.goal()),
        X_WT0_(X_WT0),
        z_(X_WT0.translation().z()) {}

  double desired_n(double t) const {
    if (c_.reference == ReferenceShape::kConstant) return c_.force_n;
    return c_.force_n + c_.force_amplitude_n * std::sin(dmp_.omega_rad_per_s() * t);
  }

  void step(const ArmObservation& o, const PeerMessage* /*peer*/, ArmCommand& command) override {
    // The pad presses down on the table. A held sponge's weight is not the robot's: the wrist is
    // tared once, at rest after the first physics step.
    if (tare_ && o.tick == 1) bias_n_ = -o.F_env_W[2];
    measured_n_ = -o.F_env_W[2] - bias_n_;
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
    dmp_.basis().evaluate(state_.phase_rad, activation_);
    adaptation_.step(dmp_, state_, activation_, desired_now_n_, measured_n_, dt_s_);
    acceleration_coupling_[1] = adaptation_.acceleration_feedback(desired_now_n_, measured_n_);
    dmp_.step(state_, dt_s_, workspace_, activation_, no_velocity_coupling_,
              acceleration_coupling_);
    command.X_WT.translation() << state_.y[0], X_WT0_.translation().y(), state_.y[1];
    command.V_WT_W[0] = dmp_.omega_rad_per_s() * state_.z[0];
    command.V_WT_W[2] = dmp_.omega_rad_per_s() * state_.z[1];
    c_.impedance.apply(command);
  }

  bool in_contact() const { return in_contact_; }
  bool out_of_reach() const { return out_of_reach_; }
  double lowest_z_m() const { return z_; }
  // A new wiping period began at this tick (the DMP's phase wrapped through 2 pi).
  bool period_wrapped() const { return in_contact_ && state_.phase_rad < previous_phase_; }
  double contact_time_s() const { return contact_time_s_; }
  double measured_n() const { return measured_n_; }
  double desired_now_n() const { return desired_now_n_; }
  const Eigen::Vector3d& tcp_W() const { return tcp_W_; }
  double desired_x() const { return state_.y[0]; }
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
    adapt.diff_gain_m_per_n = c.k_diff;
    adapt.p_floor = c.p_floor;
    return adapt;
  }

  const TableWipeConfig& c_;
  double dt_s_;
  bool tare_;
  double bias_n_ = 0.0;
  PeriodicDmp dmp_;
  PeriodicDmpState state_;
  PeriodicDmpState start_state_;
  PeriodicDmpWorkspace workspace_;
  BasisActivation activation_;
  ForceAdaptation adaptation_;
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
  double measured_n_ = 0.0;
  double desired_now_n_ = 0.0;
  Eigen::Vector3d tcp_W_ = Eigen::Vector3d::Zero();
};

// Per wiping period: the force error and whether the pad touches the table; the wiped area.
class WipeHooks final : public EpisodeHooks {
 public:
  WipeHooks(const TableWipeConfig& c, const WipeRobot& robot, TraceRecorder& trace,
            BulletArmsWorld& world, const WipeController& arm,
            const Eigen::Vector3d& table_centre_W, double path_half_m,
            const Eigen::Vector2d& footprint_half_W, bool holds_sponge)
      : c_(c),
        trace_(trace),
        world_(world),
        arm_(arm),
        holds_sponge_(holds_sponge),
        pad_(holds_sponge ? BodyRef(world.scene().body("sponge"))
                          : BodyRef(world.scene().robot(robot.name),
                                    world.scene()
                                        .world()
                                        .multibody(world.scene().robot(robot.name))
                                        .link_index(robot.tool_link))),
        table_(world.scene().body("table")),
        footprint_half_(footprint_half_W),
        cycles_(c.periods, {"force_rms_n", "force_max_abs_error_n", "contact_fraction"}) {
    col_x_ = trace.add_column("tcp_x_m");
    col_z_ = trace.add_column("tcp_z_m");
    col_desired_x_ = trace.add_column("desired_x_m");
    col_desired_z_ = trace.add_column("desired_z_m");
    col_force_ = trace.add_column("force_n");
    col_reference_ = trace.add_column("force_desired_n");
    col_contact_ = trace.add_column("contact");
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
    }
    if (!arm_.in_contact()) return Status::ok();
    if (arm_.period_wrapped() && ticks_ > 0) close_period();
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

  const TableWipeConfig& c_;
  TraceRecorder& trace_;
  BulletArmsWorld& world_;
  const WipeController& arm_;
  BodyHandle pad_body() const { return BodyHandle{pad_.index}; }

  bool holds_sponge_;
  BodyRef pad_;  // the held sponge, or the tool link
  BodyHandle table_;
  Eigen::Vector2d footprint_half_;
  WindowMetrics cycles_;
  int col_x_, col_z_, col_desired_x_, col_desired_z_, col_force_, col_reference_, col_contact_;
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
                            arm_specs(robot));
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
      const Eigen::Index rows = estimate.period_end - estimate.period_begin;
      PeriodicDmpFit fit =
          fit_periodic_dmp(dmp_params, demo.middleRows(estimate.period_begin, rows), dt_s,
                           estimate.frequency_rad_per_s);
      return {std::move(fit.dmp), fit.initial_state};
    }();
    // The approach starts above the path's first point.
    Eigen::Isometry3d X_WStart = X_WT0;
    X_WStart.translation().x() = initial.y[0];
    WipeController arm(c, method, std::move(dmp), initial, X_WStart, dt_s, holds_sponge(c));

    BulletArmsWorld world(
        build_scene(scene_spec(c, robot, table_centre, table_length_m, true, p_WSponge),
                    *context.assets),
        arm_specs(robot));
    world.set_robot_configuration(0, q0);
    if (holds_sponge(c)) {
      // The hand holds the sponge where it was placed (a weld, felt by the wrist sensor).
      Scene& scene = world.scene();
      const MultiBodyHandle handle = scene.robot(robot.name);
      scene.world().make_grasp(handle, scene.world().multibody(handle).link_index(robot.tool_link),
                               scene.body("sponge"));
    }
    WipeHooks hooks(c, robot, context.trace, world, arm, table_centre, path_half_m,
                    footprint_half_W, holds_sponge(c));
    ArmController* const arms[] = {&arm};
    clock.ticks = clock.ticks_in(c.approach_max_s + c.periods * period_s + 2.0 * dt_s);

    TaskResult result;
    result.plant = Plant::kBullet;
    const EpisodeStats stats =
        run_episode(clock, world, arms, PeerChannelParams{}, PeerTopology::none(1), hooks, context);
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

  static std::vector<ArmSpec> arm_specs(const WipeRobot& robot) {
    return {{robot.name, robot.chain, "wrist"}};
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
      sponge.mass_kg = 0.05;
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
