#include "tandem/tasks/coaching.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/primitives/basis.hpp"
#include "tandem/primitives/coaching.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/primitives/force_adaptation.hpp"
#include "tandem/primitives/periodic_dmp.hpp"
#include "tandem/tasks/param_binding.hpp"
#include "tandem/tasks/schema_pieces.hpp"

namespace tandem {

namespace {

enum class CoachMode { kForce, kGesture };

const ChoiceTable<CoachMode> kCoachModes{{"force", CoachMode::kForce},
                                         {"gesture", CoachMode::kGesture}};

struct CoachingConfig {
  WorldConfig world;
  int periods = 0;
  double amplitude_m = 0.0;
  double frequency_hz = 0.0;
  double force_n = 0.0;
  double stiffness_n_per_m = 0.0;
  double start_gap_m = 0.0;
  int kernels = 0;
  double k_direct = 0.0;
  CoachMode mode = CoachMode::kForce;
  double center_rad = 0.0;
  double width_rad = 0.0;
  double push_n = 0.0;
  double dead_zone_n = 0.0;
  double gain_per_n = 0.0;
  double marker_offset_m = 0.0;
  double gesture_scale = 0.0;
  int first_period = 0;
  int coach_periods = 0;
  double guard_rad = 0.0;

  double center_deg = 0.0;
  double width_deg = 0.0;
  double guard_deg = 0.0;
  double goal_force_rms_n = 0.0;
  double goal_change_inside_m = 0.0;
  double goal_change_outside_m = 0.0;
};

// Signed angular distance of phi from centre, in (-pi, pi].
double phase_offset(double phi, double centre) {
  double d = std::fmod(phi - centre, 2.0 * std::numbers::pi);
  if (d > std::numbers::pi) d -= 2.0 * std::numbers::pi;
  if (d <= -std::numbers::pi) d += 2.0 * std::numbers::pi;
  return d;
}

ParamBinding<CoachingConfig> make_binding() {
  using C = CoachingConfig;
  const auto positive = ParamRange::positive();
  const auto non_negative = ParamRange::non_negative();
  ParamBinding<C> b;
  b.integer("periods", &C::periods, 9, ParamRange::closed(3, 10000), "wiping periods to run");
  b.include(&C::world, world_binding(WorldConfig{}, false));
  b.real("wipe.amplitude_m", &C::amplitude_m, 0.1, {0.0, 1.0, true, false}, "m",
         "amplitude of the initial wiping path along x");
  b.real("wipe.frequency_hz", &C::frequency_hz, 0.5, {0.0, 10.0, true, false}, "Hz",
         "wiping frequency");
  b.real("reference.force_n", &C::force_n, 6.0, ParamRange::closed(0.0, 1e4), "N",
         "desired contact force (P1 wipes at 6 N)");
  b.real("env.stiffness_n_per_m", &C::stiffness_n_per_m, 1000.0, {0.0, 1e7, true, false}, "N/m",
         "surface stiffness k_env");
  b.real("start.gap_m", &C::start_gap_m, 0.002, ParamRange::closed(-0.05, 0.05), "m",
         "initial height error of the path (positive: too shallow)");
  b.integer("dmp.kernels", &C::kernels, 50, ParamRange::closed(2, 500),
            "von Mises kernels of both DMPs");
  b.real("adapt.k_direct", &C::k_direct, 0.3, positive, "1/N",
         "Direct force-adaptation gain k_l of the height (eq 14)");
  b.choice("coach.mode", &C::mode, kCoachModes, CoachMode::kForce,
           "coaching input: tutor's push or marker gesture field");
  b.real("coach.center_deg", &C::center_deg, 90.0, ParamRange::closed(0.0, 360.0), "deg",
         "phase at the centre of the coached window");
  b.real("coach.width_deg", &C::width_deg, 60.0, {0.0, 180.0, true, false}, "deg",
         "width of the pushed phase window (force mode)");
  b.real("coach.force_n", &C::push_n, 15.0, ParamRange::closed(-1e3, 1e3), "N",
         "peak push of the tutor along x (force mode)");
  b.real("coach.dead_zone_n", &C::dead_zone_n, 2.0, non_negative, "N",
         "dead zone of the push (eq 18)");
  b.real("coach.gain_per_n", &C::gain_per_n, 0.1, positive, "1/N",
         "k_F of eq 18, forcing-term units per N");
  b.real("coach.marker_offset_m", &C::marker_offset_m, 0.03, ParamRange::closed(0.0, 0.1), "m",
         "marker distance beyond the path at the window centre (gesture)");
  b.real("coach.gesture_scale", &C::gesture_scale, 0.5, positive, "",
         "overall scale of the eq 19 field (the paper's is 1/40)");
  b.integer("coach.first_period", &C::first_period, 2, ParamRange::closed(1, 10000),
            "first coached period; the one before is the reference");
  b.integer("coach.periods", &C::coach_periods, 3, ParamRange::closed(1, 10000),
            "number of coached periods");
  b.real("metric.guard_deg", &C::guard_deg, 20.0, ParamRange::closed(0.0, 90.0), "deg",
         "phases this close outside the window count for neither metric");
  b.real("goal.force_rms_n", &C::goal_force_rms_n, 0.5, positive, "N",
         "goal: RMS force error of the last period at most this");
  b.real("goal.change_inside_m", &C::goal_change_inside_m, 0.002, non_negative, "m",
         "goal: the coached part of the path moves at least this");
  b.real("goal.change_outside_m", &C::goal_change_outside_m, 0.001, non_negative, "m",
         "goal: the rest of the path moves at most this");
  return b;
}

// The marker of the gesture field: beyond the path at the window centre.
double marker_x_m(const CoachingConfig& c) {
  return c.amplitude_m * std::sin(c.center_rad) +
         std::copysign(c.marker_offset_m,
                       std::sin(c.center_rad) == 0.0 ? 1.0 : std::sin(c.center_rad));
}

// P1 V's plant: a perfectly tracking tool wiping on an elastic surface at z = 0,
// F = k_env max(0, -z), with a tutor who coaches periods [first, first + n): pushes along x at
// the window of wiping phases (force mode, felt by the wrist sensor), or holds a marker near the
// path (gesture mode, seen by the arm's vision).
class CoachingPlant final : public TrackingPlant {
 public:
  CoachingPlant(const CoachingConfig& c, double start_x_m, double start_z_m)
      : TrackingPlant(Eigen::Vector3d(start_x_m, 0.0, start_z_m)),
        c_(c),
        omega_(2.0 * std::numbers::pi * c.frequency_hz),
        marker_x_m_(marker_x_m(c)) {}

  void observe(int /*arm*/, ArmObservation& o) override {
    const int period = o.window;  // the episode's windows are the wiping periods
    const bool coached = period >= c_.first_period && period < c_.first_period + c_.coach_periods;
    force_n_ = c_.stiffness_n_per_m * std::max(0.0, -z_m());  // surface at z = 0
    push_n_ = 0.0;
    if (coached && c_.mode == CoachMode::kForce) {
      // The tutor pushes at the window of wiping phases, read off the motion's clock.
      const double phase = std::fmod(omega_ * o.time_s, 2.0 * std::numbers::pi);
      const double d = phase_offset(phase, c_.center_rad);
      if (std::abs(d) < 0.5 * c_.width_rad) {
        const double bump = std::cos(std::numbers::pi * d / c_.width_rad);
        push_n_ = c_.push_n * bump * bump;
      }
    }
    o.X_WTcp.translation().x() = x_m();
    o.X_WTcp.translation().z() = z_m();
    o.F_env_W[0] = -push_n_;   // the tutor pushes the tool along +x
    o.F_env_W[2] = -force_n_;  // the tool presses down on the surface
    o.coaching = coached;
    o.marker_seen = coached && c_.mode == CoachMode::kGesture;
    o.p_WMarker_W.x() = marker_x_m_;
  }
  double x_m() const { return tool_W().x(); }
  double z_m() const { return tool_W().z(); }
  double force_n() const { return force_n_; }
  double push_n() const { return push_n_; }

 private:
  const CoachingConfig& c_;
  double omega_;
  double marker_x_m_;  // fixed: computed once
  double force_n_ = 0.0;
  double push_n_ = 0.0;
};

// The arm: a path DMP along x changed by coaching (P1 eq 17-19) and a height DMP adapted by the
// Direct method (eq 14); both share one basis and phase.
class CoachingController final : public ArmController {
 public:
  CoachingController(const CoachingConfig& c, PeriodicDmpFit x_fit, PeriodicDmpFit z_fit,
                     double dt_s)
      : c_(c),
        dt_s_(dt_s),
        x_dmp_(std::move(x_fit.dmp)),
        z_dmp_(std::move(z_fit.dmp)),
        x_state_(x_fit.initial_state),
        z_state_(z_fit.initial_state),
        x_ws_(x_dmp_.make_workspace()),
        z_ws_(z_dmp_.make_workspace()),
        activation_(x_dmp_.kernels()),
        coaching_(x_dmp_),
        adaptation_(z_dmp_, adaptation_params(c)),
        zero_(Eigen::VectorXd::Zero(1)),
        coach_error_(Eigen::VectorXd::Zero(1)) {
    push_params_.gain_per_n = c.gain_per_n;
    push_params_.dead_zone_n = Eigen::Vector3d::Constant(c.dead_zone_n);
    push_params_.enabled = Eigen::Matrix<bool, 3, 1>(true, false, false);  // coach x only
    push_params_.validate();
    field_.scale = c.gesture_scale;
    field_.validate();
  }

  double x_m() const { return x_state_.y[0]; }
  double z_m() const { return z_state_.y[0]; }
  double coach_error() const { return coach_error_[0]; }

  void step(const ArmObservation& o, const PeerMessage* /*peer*/, ArmCommand& command) override {
    const double x_m = x_state_.y[0];
    coach_error_[0] = 0.0;
    if (o.coaching && !o.marker_seen) {
      tutor_force_n_.setZero();
      tutor_force_n_.x() = -o.F_env_W[0];
      force_coaching_error(push_params_, tutor_force_n_, push_error_);
      coach_error_[0] = push_error_.x();
    } else if (o.coaching) {
      const double distance_m = std::abs(x_m - o.p_WMarker_W.x());
      const double away = x_m >= o.p_WMarker_W.x() ? 1.0 : -1.0;
      coach_error_[0] = away * gesture_field_error(field_, distance_m, true);
    }
    const double measured_n = -o.F_env_W[2];
    x_dmp_.basis().evaluate(x_state_.phase_rad, activation_);
    if (o.coaching) coaching_.step(x_dmp_, activation_, coach_error_);
    adaptation_.step(z_dmp_, z_state_, activation_, c_.force_n, measured_n, dt_s_);
    x_dmp_.step(x_state_, dt_s_, x_ws_, activation_, zero_, zero_);
    z_dmp_.step(z_state_, dt_s_, z_ws_, activation_, zero_, zero_);
    command.mode = CommandMode::kPosition;
    command.X_WT.translation().x() = x_state_.y[0];
    command.X_WT.translation().z() = z_state_.y[0];
  }

 private:
  static ForceAdaptationParams adaptation_params(const CoachingConfig& c) {
    ForceAdaptationParams adapt;
    adapt.method = ForceAdaptationMethod::kDirect;
    adapt.pressing_sign = -1.0;
    adapt.direct_gain_per_n = c.k_direct;
    return adapt;
  }

  const CoachingConfig& c_;
  double dt_s_;
  PeriodicDmp x_dmp_;
  PeriodicDmp z_dmp_;
  PeriodicDmpState x_state_;
  PeriodicDmpState z_state_;
  PeriodicDmpWorkspace x_ws_;
  PeriodicDmpWorkspace z_ws_;
  BasisActivation activation_;
  Coaching coaching_;
  ForceAdaptation adaptation_;
  ForceCoachingParams push_params_;
  GestureFieldParams field_;
  Eigen::VectorXd zero_;
  Eigen::VectorXd coach_error_;
  Eigen::Vector3d tutor_force_n_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d push_error_ = Eigen::Vector3d::Zero();
};

// Per period the force error and the tutor's peak push; the path of the reference period (the one
// before coaching) and of the last period, to measure where the path changed.
class CoachingHooks final : public EpisodeHooks {
 public:
  CoachingHooks(const CoachingConfig& c, int ticks_per_period, TraceRecorder& trace,
                const CoachingPlant& plant, const CoachingController& arm)
      : c_(c),
        trace_(trace),
        plant_(plant),
        arm_(arm),
        reference_x_(static_cast<std::size_t>(ticks_per_period), 0.0),
        last_x_(static_cast<std::size_t>(ticks_per_period), 0.0),
        cycles_(c.periods, {"force_rms_n", "tutor_force_max_n"}) {
    col_x_ = trace.add_column("tool_x_m");
    col_z_ = trace.add_column("tool_z_m");
    col_force_ = trace.add_column("force_n");
    col_error_ = trace.add_column("force_error_n");
    col_push_ = trace.add_column("tutor_force_x_n");
    col_coach_ = trace.add_column("coach_error");
  }

  Status after_tick(const ArmObservation& o, bool recording) override {
    const double x_m = plant_.x_m();
    const double error_n = c_.force_n - plant_.force_n();
    if (recording) {
      trace_.set(col_x_, x_m);
      trace_.set(col_z_, plant_.z_m());
      trace_.set(col_force_, plant_.force_n());
      trace_.set(col_error_, error_n);
      trace_.set(col_push_, plant_.push_n());
      trace_.set(col_coach_, arm_.coach_error());
    }
    if (!std::isfinite(arm_.x_m()) || !std::isfinite(arm_.z_m())) {
      return Status::diverged("tool position at t=" + format_double(o.time_s) + " s");
    }
    error_.add(error_n);
    push_.add(plant_.push_n());
    const auto i = static_cast<std::size_t>(o.window_tick);  // windows are periods
    if (o.window == c_.first_period - 1) reference_x_[i] = x_m;
    if (o.window == c_.periods - 1) last_x_[i] = x_m;
    return Status::ok();
  }

  void end_window(int window) override {
    cycles_[window].set("force_rms_n", error_.rms());
    cycles_[window].set("tutor_force_max_n", push_.max_abs);
    error_.clear();
    push_.clear();
  }

  std::vector<MetricSet> cycles(int windows) { return cycles_.take(windows); }

  // Largest path change between the last and the reference period, inside the coached window and
  // outside it (phases within the guard of the window count for neither).
  std::pair<double, double> path_change(double omega, double dt_s) const {
    double inside = 0.0;
    double outside = 0.0;
    GestureFieldParams field;
    field.scale = c_.gesture_scale;
    const double marker_m = marker_x_m(c_);
    for (std::size_t i = 0; i < last_x_.size(); ++i) {
      const double phi = omega * static_cast<double>(i) * dt_s;
      const double change = std::abs(last_x_[i] - reference_x_[i]);
      bool in_window = false;
      bool near_window = false;
      if (c_.mode == CoachMode::kForce) {
        const double d = std::abs(phase_offset(phi, c_.center_rad));
        in_window = d <= 0.5 * c_.width_rad;
        near_window = d <= 0.5 * c_.width_rad + c_.guard_rad;
      } else {
        in_window = std::abs(reference_x_[i] - marker_m) <= field.radius_m;
        // Guard: phases within guard_rad of a phase inside the field.
        for (int k = -1; k <= 1; k += 2) {
          const double shifted = c_.amplitude_m * std::sin(phi + k * c_.guard_rad);
          if (std::abs(shifted - marker_m) <= field.radius_m) near_window = true;
        }
        near_window = near_window || in_window;
      }
      if (in_window) {
        inside = std::max(inside, change);
      } else if (!near_window) {
        outside = std::max(outside, change);
      }
    }
    return {inside, outside};
  }

 private:
  const CoachingConfig& c_;
  TraceRecorder& trace_;
  const CoachingPlant& plant_;
  const CoachingController& arm_;
  std::vector<double> reference_x_;
  std::vector<double> last_x_;
  int col_x_, col_z_, col_force_, col_error_, col_push_, col_coach_;
  WindowStats error_;
  WindowStats push_;
  WindowMetrics cycles_;
};

class CoachingTask final : public BoundTask<CoachingConfig> {
 public:
  CoachingTask()
      : BoundTask(
            "coaching",
            "A tutor changes part of a wiping path by pushes or by a gesture field; the rest stays "
            "(P1 V)",
            std::vector<std::string>{"coaching"}, make_binding()) {}

  TaskResult run_config(const CoachingConfig& config, std::string_view /*controller*/,
                        TaskContext& context) const override {
    constexpr double kDeg = std::numbers::pi / 180.0;
    CoachingConfig c = config;
    c.center_rad = c.center_deg * kDeg;
    c.width_rad = c.width_deg * kDeg;
    c.guard_rad = c.guard_deg * kDeg;
    if (c.first_period + c.coach_periods >= c.periods) {
      throw InputError(
          "'coach.first_period' and 'coach.periods' must leave the last period "
          "uncoached (periods = " +
          std::to_string(c.periods) + "), got first period " + std::to_string(c.first_period) +
          " and " + std::to_string(c.coach_periods) + " periods");
    }
    const EpisodeClock clock = c.world.periodic_clock(c.frequency_hz, c.periods, "wiping period");
    const double dt_s = clock.control_dt_s();
    const double omega = 2.0 * std::numbers::pi * c.frequency_hz;
    const auto samples_per_period = static_cast<int>(clock.ticks_per_window);

    PeriodicDmpParams dmp_params;
    dmp_params.kernels = c.kernels;
    Eigen::MatrixXd path(samples_per_period, 1);
    for (int i = 0; i < samples_per_period; ++i) {
      path(i, 0) = c.amplitude_m * std::sin(omega * i * dt_s);
    }
    const double depth_m = -c.force_n / c.stiffness_n_per_m + c.start_gap_m;
    CoachingController arm(
        c, fit_periodic_dmp(dmp_params, path, dt_s, omega),
        fit_periodic_dmp(dmp_params, Eigen::MatrixXd::Constant(samples_per_period, 1, depth_m),
                         dt_s, omega),
        dt_s);
    CoachingPlant plant(c, arm.x_m(), arm.z_m());
    CoachingHooks hooks(c, samples_per_period, context.trace, plant, arm);
    ArmController* const arms[] = {&arm};

    TaskResult result;
    result.plant = Plant::kAnalytic;
    const EpisodeStats stats =
        run_episode(clock, plant, arms, PeerChannelParams{}, PeerTopology::none(1), hooks, context);
    result.take(stats);
    result.cycles = hooks.cycles(stats.windows);
    const auto [inside, outside] = hooks.path_change(omega, dt_s);
    result.metrics.set("change_inside_m", inside);
    result.metrics.set("change_outside_m", outside);
    result.metrics.set("force_rms_n",
                       result.cycles.empty() ? 0.0 : result.cycles.back().get("force_rms_n"));
    if (result.status.is_ok() && static_cast<int>(result.cycles.size()) < c.periods) {
      result.status = Status::failed("ran " + std::to_string(result.cycles.size()) + " of " +
                                     std::to_string(c.periods) + " periods");
    }
    if (result.status.is_ok()) {
      result.status =
          check_goals(result.metrics,
                      {{"change_inside_m", c.goal_change_inside_m, "goal.change_inside_m", false},
                       {"change_outside_m", c.goal_change_outside_m, "goal.change_outside_m"},
                       {"force_rms_n", c.goal_force_rms_n, "goal.force_rms_n"}});
    }
    return result;
  }
};

}  // namespace

std::unique_ptr<Task> make_coaching_task() { return std::make_unique<CoachingTask>(); }

}  // namespace tandem
