#include "tandem/tasks/coaching.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "tandem/engine/trace_recorder.hpp"
#include "tandem/primitives/basis.hpp"
#include "tandem/primitives/coaching.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/primitives/force_adaptation.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/primitives/periodic_dmp.hpp"
#include "tandem/tasks/trace_metrics.hpp"

namespace tandem {

namespace {

enum class CoachMode { kForce, kGesture };

struct CoachingConfig {
  int periods = 0;
  double dt_s = 0.0;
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

  static CoachingConfig from(const ParamSet& p) {
    constexpr double kDeg = std::numbers::pi / 180.0;
    CoachingConfig c;
    c.periods = static_cast<int>(p.integer("periods"));
    c.dt_s = p.real("control.dt_s");
    c.amplitude_m = p.real("wipe.amplitude_m");
    c.frequency_hz = p.real("wipe.frequency_hz");
    c.force_n = p.real("reference.force_n");
    c.stiffness_n_per_m = p.real("env.stiffness_n_per_m");
    c.start_gap_m = p.real("start.gap_m");
    c.kernels = static_cast<int>(p.integer("dmp.kernels"));
    c.k_direct = p.real("adapt.k_direct");
    c.mode = p.choice("coach.mode") == "gesture" ? CoachMode::kGesture : CoachMode::kForce;
    c.center_rad = p.real("coach.center_deg") * kDeg;
    c.width_rad = p.real("coach.width_deg") * kDeg;
    c.push_n = p.real("coach.force_n");
    c.dead_zone_n = p.real("coach.dead_zone_n");
    c.gain_per_n = p.real("coach.gain_per_n");
    c.marker_offset_m = p.real("coach.marker_offset_m");
    c.gesture_scale = p.real("coach.gesture_scale");
    c.first_period = static_cast<int>(p.integer("coach.first_period"));
    c.coach_periods = static_cast<int>(p.integer("coach.periods"));
    c.guard_rad = p.real("metric.guard_deg") * kDeg;
    return c;
  }
};

// Signed angular distance of phi from centre, in (-pi, pi].
double phase_offset(double phi, double centre) {
  double d = std::fmod(phi - centre, 2.0 * std::numbers::pi);
  if (d > std::numbers::pi) d -= 2.0 * std::numbers::pi;
  if (d <= -std::numbers::pi) d += 2.0 * std::numbers::pi;
  return d;
}

class CoachingTask final : public Task {
 public:
  CoachingTask() {
    description_.name = "coaching";
    description_.description =
        "A tutor changes part of a wiping path by pushes or by a gesture field; the rest stays "
        "(P1 V)";
    description_.controllers = {"coaching"};
    const auto positive = ParamRange::positive();
    const auto non_negative = ParamRange::non_negative();
    auto& s = description_.params;
    s.push_back(
        ParamSpec::integer("periods", 9, ParamRange::closed(3, 10000), "wiping periods to run"));
    s.push_back(ParamSpec::real("control.dt_s", 1e-3, {0.0, 0.1, true, false}, "s",
                                "control and plant period"));
    s.push_back(ParamSpec::real("wipe.amplitude_m", 0.1, {0.0, 1.0, true, false}, "m",
                                "amplitude of the initial wiping path along x"));
    s.push_back(ParamSpec::real("wipe.frequency_hz", 0.5, {0.0, 10.0, true, false}, "Hz",
                                "wiping frequency"));
    s.push_back(ParamSpec::real("reference.force_n", 6.0, ParamRange::closed(0.0, 1e4), "N",
                                "desired contact force (P1 wipes at 6 N)"));
    s.push_back(ParamSpec::real("env.stiffness_n_per_m", 1000.0, {0.0, 1e7, true, false}, "N/m",
                                "surface stiffness k_env"));
    s.push_back(ParamSpec::real("start.gap_m", 0.002, ParamRange::closed(-0.05, 0.05), "m",
                                "initial height error of the path (positive: too shallow)"));
    s.push_back(ParamSpec::integer("dmp.kernels", 50, ParamRange::closed(2, 500),
                                   "von Mises kernels of both DMPs"));
    s.push_back(ParamSpec::real("adapt.k_direct", 0.3, positive, "1/N",
                                "Direct force-adaptation gain k_l of the height (eq 14)"));
    s.push_back(ParamSpec::choice("coach.mode", "force", {"force", "gesture"},
                                  "coaching input: tutor's push or marker gesture field"));
    s.push_back(ParamSpec::real("coach.center_deg", 90.0, ParamRange::closed(0.0, 360.0), "deg",
                                "phase at the centre of the coached window"));
    s.push_back(ParamSpec::real("coach.width_deg", 60.0, {0.0, 180.0, true, false}, "deg",
                                "width of the pushed phase window (force mode)"));
    s.push_back(ParamSpec::real("coach.force_n", 15.0, ParamRange::closed(-1e3, 1e3), "N",
                                "peak push of the tutor along x (force mode)"));
    s.push_back(ParamSpec::real("coach.dead_zone_n", 2.0, non_negative, "N",
                                "dead zone of the push (eq 18)"));
    s.push_back(ParamSpec::real("coach.gain_per_n", 0.1, positive, "1/N",
                                "k_F of eq 18, forcing-term units per N"));
    s.push_back(ParamSpec::real("coach.marker_offset_m", 0.03, ParamRange::closed(0.0, 0.1), "m",
                                "marker distance beyond the path at the window centre (gesture)"));
    s.push_back(ParamSpec::real("coach.gesture_scale", 0.5, positive, "",
                                "overall scale of the eq 19 field (the paper's is 1/40)"));
    s.push_back(ParamSpec::integer("coach.first_period", 2, ParamRange::closed(1, 10000),
                                   "first coached period; the one before is the reference"));
    s.push_back(ParamSpec::integer("coach.periods", 3, ParamRange::closed(1, 10000),
                                   "number of coached periods"));
    s.push_back(ParamSpec::real("metric.guard_deg", 20.0, ParamRange::closed(0.0, 90.0), "deg",
                                "phases this close outside the window count for neither metric"));
  }

  const TaskDescription& describe() const override { return description_; }

  TaskResult run(const ParamSet& params, std::string_view /*controller*/,
                 TaskContext& context) const override {
    const CoachingConfig c = CoachingConfig::from(params);
    if (c.first_period + c.coach_periods >= c.periods) {
      throw InputError(
          "'coach.first_period' and 'coach.periods' must leave the last period "
          "uncoached (periods = " +
          std::to_string(c.periods) + "), got first period " + std::to_string(c.first_period) +
          " and " + std::to_string(c.coach_periods) + " periods");
    }
    const double period_s = 1.0 / c.frequency_hz;
    const double omega = 2.0 * std::numbers::pi * c.frequency_hz;
    const int samples_per_period = static_cast<int>(std::lround(period_s / c.dt_s));

    PeriodicDmpParams dmp_params;
    dmp_params.kernels = c.kernels;
    Eigen::MatrixXd path(samples_per_period, 1);
    for (int i = 0; i < samples_per_period; ++i) {
      path(i, 0) = c.amplitude_m * std::sin(omega * i * c.dt_s);
    }
    PeriodicDmpFit x_fit = fit_periodic_dmp(dmp_params, path, c.dt_s, omega);
    const double depth_m = -c.force_n / c.stiffness_n_per_m + c.start_gap_m;
    PeriodicDmpFit z_fit = fit_periodic_dmp(
        dmp_params, Eigen::MatrixXd::Constant(samples_per_period, 1, depth_m), c.dt_s, omega);
    PeriodicDmp& x_dmp = x_fit.dmp;
    PeriodicDmp& z_dmp = z_fit.dmp;
    PeriodicDmpState x_state = x_fit.initial_state;
    PeriodicDmpState z_state = z_fit.initial_state;
    PeriodicDmpWorkspace x_ws = x_dmp.make_workspace();
    PeriodicDmpWorkspace z_ws = z_dmp.make_workspace();
    BasisActivation activation(x_dmp.kernels());  // both DMPs share basis and phase

    Coaching coaching(x_dmp);
    ForceCoachingParams push_params;
    push_params.gain_per_n = c.gain_per_n;
    push_params.dead_zone_n = Eigen::Vector3d::Constant(c.dead_zone_n);
    push_params.enabled = Eigen::Matrix<bool, 3, 1>(true, false, false);  // coach x only
    push_params.validate();
    GestureFieldParams field;
    field.scale = c.gesture_scale;
    field.validate();
    const double marker_x_m =
        c.amplitude_m * std::sin(c.center_rad) +
        std::copysign(c.marker_offset_m,
                      std::sin(c.center_rad) == 0.0 ? 1.0 : std::sin(c.center_rad));

    ForceAdaptationParams adapt;
    adapt.method = ForceAdaptationMethod::kDirect;
    adapt.pressing_sign = -1.0;
    adapt.direct_gain_per_n = c.k_direct;
    ForceAdaptation adaptation(z_dmp, adapt);

    TraceRecorder& trace = context.trace;
    const int col_x = trace.add_column("tool_x_m");
    const int col_z = trace.add_column("tool_z_m");
    const int col_force = trace.add_column("force_n");
    const int col_error = trace.add_column("force_error_n");
    const int col_push = trace.add_column("tutor_force_x_n");
    const int col_coach = trace.add_column("coach_error");
    const std::int64_t ticks = static_cast<std::int64_t>(c.periods) * samples_per_period;
    trace.reserve(static_cast<std::size_t>(ticks));

    Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
    Eigen::VectorXd coach_error = Eigen::VectorXd::Zero(1);
    Eigen::Vector3d tutor_force_n = Eigen::Vector3d::Zero();
    Eigen::Vector3d push_error = Eigen::Vector3d::Zero();
    TaskResult result;
    const std::int64_t progress_every = std::max<std::int64_t>(1, ticks / 100);
    for (std::int64_t tick = 0; tick < ticks; ++tick) {
      const double t = static_cast<double>(tick) * c.dt_s;
      const int period = static_cast<int>(tick / samples_per_period);
      const bool coached = period >= c.first_period && period < c.first_period + c.coach_periods;
      const double x_m = x_state.y[0];
      const double z_m = z_state.y[0];
      const double force_n = c.stiffness_n_per_m * std::max(0.0, -z_m);  // surface at z = 0

      tutor_force_n.setZero();
      coach_error[0] = 0.0;
      if (coached && c.mode == CoachMode::kForce) {
        const double d = phase_offset(x_state.phase_rad, c.center_rad);
        if (std::abs(d) < 0.5 * c.width_rad) {
          const double bump = std::cos(std::numbers::pi * d / c.width_rad);
          tutor_force_n.x() = c.push_n * bump * bump;
        }
        force_coaching_error(push_params, tutor_force_n, push_error);
        coach_error[0] = push_error.x();
      } else if (coached) {
        const double distance_m = std::abs(x_m - marker_x_m);
        const double away = x_m >= marker_x_m ? 1.0 : -1.0;
        coach_error[0] = away * gesture_field_error(field, distance_m, true);
      }

      trace.begin_row(t);
      trace.set(col_x, x_m);
      trace.set(col_z, z_m);
      trace.set(col_force, force_n);
      trace.set(col_error, c.force_n - force_n);
      trace.set(col_push, tutor_force_n.x());
      trace.set(col_coach, coach_error[0]);

      x_dmp.basis().evaluate(x_state.phase_rad, activation);
      if (coached) coaching.step(x_dmp, activation, coach_error);
      adaptation.step(z_dmp, z_state, activation, c.force_n, force_n, c.dt_s);
      x_dmp.step(x_state, c.dt_s, x_ws, activation, zero, zero);
      z_dmp.step(z_state, c.dt_s, z_ws, activation, zero, zero);
      if (!std::isfinite(x_state.y[0]) || !std::isfinite(z_state.y[0])) {
        result.status = Status::diverged("tool position at t=" + format_double(t) + " s");
        result.physics_steps = tick + 1;
        break;
      }
      result.physics_steps = tick + 1;
      if (context.progress && tick % progress_every == 0) {
        context.progress(static_cast<double>(tick) / static_cast<double>(ticks));
      }
    }
    if (context.progress) context.progress(1.0);
    result.sim_time_s = static_cast<double>(result.physics_steps) * c.dt_s;

    // Path change per phase: the last period against the first, tick by tick (same phase).
    const std::size_t n = static_cast<std::size_t>(samples_per_period);
    const std::size_t last = static_cast<std::size_t>(c.periods - 1) * n;
    const std::size_t reference = static_cast<std::size_t>(c.first_period - 1) * n;
    double inside = 0.0;
    double outside = 0.0;
    if (trace.rows() >= last + n) {
      for (std::size_t i = 0; i < n; ++i) {
        const double phi = omega * static_cast<double>(i) * c.dt_s;
        const double change =
            std::abs(trace.value(last + i, col_x) - trace.value(reference + i, col_x));
        bool in_window = false;
        bool near_window = false;
        if (c.mode == CoachMode::kForce) {
          const double d = std::abs(phase_offset(phi, c.center_rad));
          in_window = d <= 0.5 * c.width_rad;
          near_window = d <= 0.5 * c.width_rad + c.guard_rad;
        } else {
          const double initial_x = trace.value(reference + i, col_x);
          in_window = std::abs(initial_x - marker_x_m) <= field.radius_m;
          // Guard: phases within guard_rad of a phase inside the field.
          for (int k = -1; k <= 1; k += 2) {
            const double shifted = c.amplitude_m * std::sin(phi + k * c.guard_rad);
            if (std::abs(shifted - marker_x_m) <= field.radius_m) near_window = true;
          }
          near_window = near_window || in_window;
        }
        if (in_window) {
          inside = std::max(inside, change);
        } else if (!near_window) {
          outside = std::max(outside, change);
        }
      }
    }
    const double half_tick = 0.5 * c.dt_s;
    for (int k = 0; k < c.periods; ++k) {
      MetricSet cycle;
      cycle.set("force_rms_n", column_stats(trace, col_error, k * period_s - half_tick,
                                            (k + 1) * period_s - half_tick)
                                   .rms);
      cycle.set("tutor_force_max_n", column_stats(trace, col_push, k * period_s - half_tick,
                                                  (k + 1) * period_s - half_tick)
                                         .max_abs);
      result.cycles.push_back(cycle);
    }
    result.metrics.set("change_inside_m", inside);
    result.metrics.set("change_outside_m", outside);
    result.metrics.set("force_rms_n", result.cycles.back().get("force_rms_n"));
    return result;
  }

 private:
  TaskDescription description_;
};

}  // namespace

std::unique_ptr<Task> make_coaching_task() { return std::make_unique<CoachingTask>(); }

}  // namespace tandem
