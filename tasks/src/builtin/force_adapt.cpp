#include "tandem/tasks/force_adapt.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/primitives/basis.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/primitives/force_adaptation.hpp"
#include "tandem/primitives/periodic_dmp.hpp"
#include "tandem/tasks/param_binding.hpp"
#include "tandem/tasks/schema_pieces.hpp"

namespace tandem {

namespace {

enum class SurfaceShape { kFlat, kTilted, kSine };
enum class ReferenceShape { kConstant, kSine };

const ChoiceTable<SurfaceShape> kSurfaces{{"flat", SurfaceShape::kFlat},
                                          {"tilted", SurfaceShape::kTilted},
                                          {"sine", SurfaceShape::kSine}};
const ChoiceTable<ReferenceShape> kReferences{{"constant", ReferenceShape::kConstant},
                                              {"sine", ReferenceShape::kSine}};
const ChoiceTable<ForceAdaptationMethod> kMethods{
    {"velocity-resolved", ForceAdaptationMethod::kVelocityResolved},
    {"direct", ForceAdaptationMethod::kDirect},
    {"diff", ForceAdaptationMethod::kDiff}};

struct ForceAdaptConfig {
  WorldConfig world;
  int periods = 0;
  double wipe_amplitude_m = 0.0;
  double frequency_hz = 0.0;
  SurfaceShape surface = SurfaceShape::kFlat;
  double slope_deg = 0.0;
  double surface_amplitude_m = 0.0;
  double surface_wavelength_m = 0.0;
  ReferenceShape reference = ReferenceShape::kConstant;
  double force_n = 0.0;
  double force_amplitude_n = 0.0;
  double stiffness_n_per_m = 0.0;
  int kernels = 0;
  double k_p = 0.0;
  double k_d = 0.0;
  double k_direct = 0.0;
  double k_diff = 0.0;
  double k_fb = 0.0;
  double p_floor = 0.0;
  double noise_n = 0.0;
  double goal_force_rms_n = 0.0;
  double goal_contact_lost = 0.0;
  double slope = 0.0;  // tan(slope_deg), set once after reading

  double surface_height_m(double x_m) const {
    switch (surface) {
      case SurfaceShape::kFlat:
        return 0.0;
      case SurfaceShape::kTilted:
        return slope * x_m;
      case SurfaceShape::kSine:
        return surface_amplitude_m * std::sin(2.0 * std::numbers::pi * x_m / surface_wavelength_m);
    }
    return 0.0;
  }
};

ParamBinding<ForceAdaptConfig> make_binding() {
  using C = ForceAdaptConfig;
  const auto positive = ParamRange::positive();
  const auto non_negative = ParamRange::non_negative();
  ParamBinding<C> b;
  b.integer("periods", &C::periods, 10, ParamRange::closed(1, 10000), "wiping periods to run");
  b.include(&C::world, world_binding(WorldConfig{}, false));
  b.real("wipe.amplitude_m", &C::wipe_amplitude_m, 0.1, ParamRange::closed(0.0, 1.0), "m",
         "amplitude of the wiping motion along x");
  b.real("wipe.frequency_hz", &C::frequency_hz, 0.5, {0.0, 10.0, true, false}, "Hz",
         "wiping frequency");
  b.choice("surface.shape", &C::surface, kSurfaces, SurfaceShape::kTilted,
           "surface under the wiping path");
  b.real("surface.slope_deg", &C::slope_deg, 10.0, ParamRange::closed(-60.0, 60.0), "deg",
         "inclination of the tilted surface along x");
  b.real("surface.amplitude_m", &C::surface_amplitude_m, 0.01, ParamRange::closed(0.0, 0.2), "m",
         "amplitude of the sine surface");
  b.real("surface.wavelength_m", &C::surface_wavelength_m, 0.2, {0.0, 10.0, true, false}, "m",
         "wavelength of the sine surface");
  b.choice("reference.shape", &C::reference, kReferences, ReferenceShape::kConstant,
           "desired force: constant, or a sine at the wiping frequency");
  b.real("reference.force_n", &C::force_n, 10.0, ParamRange::closed(0.0, 1e4), "N",
         "desired (mean) pressing force F0");
  b.real("reference.amplitude_n", &C::force_amplitude_n, 3.0, ParamRange::closed(0.0, 1e4), "N",
         "amplitude of the sinusoidal reference force");
  b.real("env.stiffness_n_per_m", &C::stiffness_n_per_m, 1000.0, {0.0, 1e7, true, false}, "N/m",
         "surface stiffness k_env");
  b.real("noise.force_n", &C::noise_n, 0.0, ParamRange::closed(0.0, 1e3), "N",
         "half width of the uniform noise on the measured force");
  b.integer("dmp.kernels", &C::kernels, 25, ParamRange::closed(2, 500),
            "von Mises kernels of the DMP");
  b.real("adapt.k_p", &C::k_p, 0.01, positive, "m/(N s)",
         "velocity-resolved force gain k_p (eq 10)");
  b.real("adapt.k_d", &C::k_d, 0.0, non_negative, "m/N",
         "velocity-resolved derivative gain k_d (eq 12-13)");
  b.real("adapt.k_direct", &C::k_direct, 1.0, positive, "1/N",
         "Direct gain k_l (eq 14), forcing-term units per N");
  b.real("adapt.k_diff", &C::k_diff, 5e-4, positive, "m/N",
         "Diff gain k_l (eq 16), path displacement per N");
  b.real("adapt.k_fb", &C::k_fb, 0.0, non_negative, "1/N",
         "acceleration-level feedback gain k_fb (eq 15)");
  b.real("adapt.p_floor", &C::p_floor, 0.1, positive, "",
         "lower bound on the ILWR P_i (keeps Direct and Diff adapting)");
  b.real("goal.force_rms_n", &C::goal_force_rms_n, 1.0, positive, "N",
         "goal: RMS force error over the last period at most this");
  b.real("goal.contact_lost_fraction", &C::goal_contact_lost, 0.05, ParamRange::closed(0.0, 1.0),
         "", "goal: fraction of the last period without contact at most this");
  return b;
}

constexpr double kDivergenceForceN = 1e6;

// P1's simulated plant: a perfectly tracking tool pressing down on an elastic surface of height
// s(x), F = k_env max(0, s(x) - y); the measured force carries uniform noise.
class WipePlant final : public TrackingPlant {
 public:
  WipePlant(const ForceAdaptConfig& c, double start_y_m, std::mt19937_64& noise)
      : TrackingPlant(Eigen::Vector3d(0.0, 0.0, start_y_m)), c_(c), noise_(noise) {}

  void observe(int /*arm*/, ArmObservation& o) override {
    surface_m_ = c_.surface_height_m(x_m());
    force_n_ = c_.stiffness_n_per_m * std::max(0.0, surface_m_ - y_m());
    double measured_n = force_n_;
    if (c_.noise_n > 0.0) {
      measured_n += c_.noise_n * (2.0 * std::generate_canonical<double, 53>(noise_) - 1.0);
    }
    o.X_WTcp.translation().x() = x_m();
    o.X_WTcp.translation().z() = y_m();
    o.F_env_W[2] = -measured_n;  // the tool pushes down
  }

  double x_m() const { return tool_W().x(); }
  double y_m() const { return tool_W().z(); }
  double surface_m() const { return surface_m_; }
  double force_n() const { return force_n_; }

 private:
  const ForceAdaptConfig& c_;
  double surface_m_ = 0.0;
  double force_n_ = 0.0;
  std::mt19937_64& noise_;
};

// The arm: the wiping path along x and one periodic DMP for the height, adapted by one of the
// three laws of ForceAdaptation (P1 eq 10-16) from the measured force.
class WipeController final : public ArmController {
 public:
  WipeController(const ForceAdaptConfig& c, ForceAdaptationMethod method, PeriodicDmpFit fit,
                 double dt_s)
      : c_(c),
        dt_s_(dt_s),
        omega_(2.0 * std::numbers::pi * c.frequency_hz),
        dmp_(std::move(fit.dmp)),
        state_(fit.initial_state),
        workspace_(dmp_.make_workspace()),
        activation_(dmp_.kernels()),
        adaptation_(dmp_, adaptation_params(c, method)),
        no_velocity_coupling_(Eigen::VectorXd::Zero(1)),
        acceleration_coupling_(Eigen::VectorXd::Zero(1)) {}

  double start_y_m() const { return state_.y[0]; }
  double desired_n(double t) const {
    return c_.reference == ReferenceShape::kSine
               ? c_.force_n + c_.force_amplitude_n * std::sin(omega_ * t)
               : c_.force_n;
  }

  void step(const ArmObservation& o, const PeerMessage* /*peer*/, ArmCommand& command) override {
    const double desired = desired_n(o.time_s);
    const double measured = -o.F_env_W[2];
    dmp_.basis().evaluate(state_.phase_rad, activation_);
    adaptation_.step(dmp_, state_, activation_, desired, measured, dt_s_);
    acceleration_coupling_[0] = adaptation_.acceleration_feedback(desired, measured);
    dmp_.step(state_, dt_s_, workspace_, activation_, no_velocity_coupling_,
              acceleration_coupling_);
    command.mode = CommandMode::kPosition;
    const double next_t = static_cast<double>(o.tick + 1) * dt_s_;
    command.X_WT.translation().x() = c_.wipe_amplitude_m * std::sin(omega_ * next_t);
    command.X_WT.translation().z() = state_.y[0];
  }

 private:
  static ForceAdaptationParams adaptation_params(const ForceAdaptConfig& c,
                                                 ForceAdaptationMethod method) {
    ForceAdaptationParams adapt;
    adapt.method = method;
    adapt.pressing_sign = -1.0;  // the tool presses down: moving towards -y presses harder
    adapt.force_gain_m_per_n_s = c.k_p;
    adapt.derivative_gain_m_per_n = c.k_d;
    adapt.direct_gain_per_n = c.k_direct;
    adapt.diff_gain_m_per_n = c.k_diff;
    adapt.feedback_gain = c.k_fb;
    adapt.p_floor = c.p_floor;
    return adapt;
  }

  const ForceAdaptConfig& c_;
  double dt_s_;
  double omega_;
  PeriodicDmp dmp_;
  PeriodicDmpState state_;
  PeriodicDmpWorkspace workspace_;
  BasisActivation activation_;
  ForceAdaptation adaptation_;
  Eigen::VectorXd no_velocity_coupling_;
  Eigen::VectorXd acceleration_coupling_;
};

// Per period: the RMS force error, the up-slope/down-slope hysteresis and the time without
// contact.
class WipeHooks final : public EpisodeHooks {
 public:
  WipeHooks(const ForceAdaptConfig& c, TraceRecorder& trace, const WipePlant& plant,
            const WipeController& arm)
      : c_(c),
        omega_(2.0 * std::numbers::pi * c.frequency_hz),
        trace_(trace),
        plant_(plant),
        arm_(arm),
        cycles_(c.periods, {"force_rms_n", "hysteresis_n", "contact_lost_fraction"}) {
    col_x_ = trace.add_column("tool_x_m");
    col_y_ = trace.add_column("tool_y_m");
    col_surface_ = trace.add_column("surface_y_m");
    col_force_ = trace.add_column("force_n");
    col_desired_ = trace.add_column("force_desired_n");
    col_error_ = trace.add_column("force_error_n");
    col_up_ = trace.add_column("moving_up");
  }

  Status after_tick(const ArmObservation& o, bool recording) override {
    const double t = o.time_s;
    const double x_m = plant_.x_m();
    const double x_rate = c_.wipe_amplitude_m * omega_ * std::cos(omega_ * t);
    const double force_n = plant_.force_n();
    const double desired_n = arm_.desired_n(t);
    // Moving up the slope: the surface under the tool rises along the motion.
    const double rise = c_.surface_height_m(x_m + 1e-6) - c_.surface_height_m(x_m - 1e-6);
    const double moving_up = rise * x_rate > 0.0 ? 1.0 : (rise * x_rate < 0.0 ? -1.0 : 0.0);
    if (recording) {
      trace_.set(col_x_, x_m);
      trace_.set(col_y_, plant_.y_m());
      trace_.set(col_surface_, plant_.surface_m());
      trace_.set(col_force_, force_n);
      trace_.set(col_desired_, desired_n);
      trace_.set(col_error_, desired_n - force_n);
      trace_.set(col_up_, moving_up);
    }
    if (!std::isfinite(plant_.y_m()) || force_n > kDivergenceForceN) {
      return Status::diverged("tool height at t=" + format_double(t) + " s");
    }
    error_.add(desired_n - force_n);
    if (moving_up > 0.0) {
      up_sum_ += force_n;
      ++up_;
    } else if (moving_up < 0.0) {
      down_sum_ += force_n;
      ++down_;
    }
    if (force_n <= 0.0) ++no_contact_;
    ++ticks_;
    return Status::ok();
  }

  void end_window(int window) override {
    MetricSet& m = cycles_[window];
    m.set("force_rms_n", error_.rms());
    m.set("hysteresis_n", up_ > 0 && down_ > 0 ? std::abs(up_sum_ / up_ - down_sum_ / down_) : 0.0);
    m.set("contact_lost_fraction", static_cast<double>(no_contact_) / static_cast<double>(ticks_));
    error_.clear();
    up_sum_ = down_sum_ = 0.0;
    up_ = down_ = 0;
    no_contact_ = ticks_ = 0;
  }

  std::vector<MetricSet> cycles(int windows) { return cycles_.take(windows); }

 private:
  const ForceAdaptConfig& c_;
  double omega_;
  TraceRecorder& trace_;
  const WipePlant& plant_;
  const WipeController& arm_;
  int col_x_, col_y_, col_surface_, col_force_, col_desired_, col_error_, col_up_;
  WindowStats error_;
  double up_sum_ = 0.0;
  double down_sum_ = 0.0;
  int up_ = 0;
  int down_ = 0;
  std::int64_t no_contact_ = 0;
  std::int64_t ticks_ = 0;
  WindowMetrics cycles_;
};

class ForceAdaptTask final : public BoundTask<ForceAdaptConfig> {
 public:
  ForceAdaptTask()
      : BoundTask("force-adapt",
                  "A periodic wiping motion adapts its height to a surface: velocity-resolved, "
                  "Direct and "
                  "Diff adaptation (P1 III-IV)",
                  choice_names(kMethods), make_binding()) {}

  TaskResult run_config(const ForceAdaptConfig& config, std::string_view controller,
                        TaskContext& context) const override {
    ForceAdaptConfig c = config;
    c.slope = std::tan(c.slope_deg * std::numbers::pi / 180.0);
    const EpisodeClock clock = c.world.periodic_clock(c.frequency_hz, c.periods, "wiping period");
    const double dt_s = clock.control_dt_s();
    const double omega = 2.0 * std::numbers::pi * c.frequency_hz;
    const auto samples_per_period = static_cast<int>(clock.ticks_per_window);

    // A flat initial path that touches the surface at x = 0 with the desired force.
    const double start_m = c.surface_height_m(0.0) - c.force_n / c.stiffness_n_per_m;
    PeriodicDmpParams dmp_params;
    dmp_params.kernels = c.kernels;
    const Eigen::MatrixXd demo = Eigen::MatrixXd::Constant(samples_per_period, 1, start_m);
    const ForceAdaptationMethod method = choice_value(kMethods, controller);
    WipeController arm(c, method, fit_periodic_dmp(dmp_params, demo, dt_s, omega), dt_s);
    WipePlant plant(c, arm.start_y_m(), context.streams[RngStream::kNoise]);
    WipeHooks hooks(c, context.trace, plant, arm);
    ArmController* const arms[] = {&arm};

    TaskResult result;
    result.plant = Plant::kAnalytic;
    const EpisodeStats stats =
        run_episode(clock, plant, arms, PeerChannelParams{}, PeerTopology::none(1), hooks, context);
    result.take(stats);
    result.cycles = hooks.cycles(stats.windows);
    result.metrics_from_last_cycle();
    if (result.status.is_ok()) {
      result.status =
          check_goals(result.metrics,
                      {{"contact_lost_fraction", c.goal_contact_lost, "goal.contact_lost_fraction"},
                       {"force_rms_n", c.goal_force_rms_n, "goal.force_rms_n"}});
    }
    return result;
  }
};

}  // namespace

std::unique_ptr<Task> make_force_adapt_task() { return std::make_unique<ForceAdaptTask>(); }

}  // namespace tandem
