#include "tandem/tasks/moving_contact.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "tandem/engine/trace_recorder.hpp"
#include "tandem/primitives/basis.hpp"
#include "tandem/primitives/coupling.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/primitives/periodic_dmp.hpp"
#include "tandem/primitives/repetitive_control.hpp"
#include "tandem/tasks/trace_metrics.hpp"

namespace tandem {

namespace {

enum class Waveform { kSine, kComplex };

// Everything a run needs, read once from the parameter set.
struct MovingContactConfig {
  double duration_s = 0.0;
  double dt_s = 0.0;
  Waveform waveform = Waveform::kSine;
  double amplitude_m = 0.0;
  double frequency_hz = 0.0;
  double center_m = 0.0;
  double desired_force_n = 0.0;
  double stiffness_n_per_m = 0.0;
  double noise_m = 0.0;
  double dmp_goal_m = 0.0;
  double dmp_amplitude_m = 0.0;
  double start_offset_m = 0.0;
  int kernels = 0;
  double fb_k_m_per_n = 0.0;
  double rc_k = 0.0;
  double rc_epsilon = 0.0;
  double rc_alpha0 = 0.0;
  double rc_forgetting = 0.0;
  double rc_start_s = 0.0;
  int rc_bins = 0;

  static MovingContactConfig from(const ParamSet& p) {
    MovingContactConfig c;
    c.duration_s = p.real("duration_s");
    c.dt_s = p.real("control.dt_s");
    c.waveform = p.choice("object.waveform") == "complex" ? Waveform::kComplex : Waveform::kSine;
    c.amplitude_m = p.real("object.amplitude_m");
    c.frequency_hz = p.real("object.frequency_hz");
    c.center_m = p.real("object.center_m");
    c.desired_force_n = p.real("force.desired_n");
    c.stiffness_n_per_m = p.real("env.stiffness_n_per_m");
    c.noise_m = p.real("noise.position_m");
    c.dmp_goal_m = p.real("dmp.goal_m");
    c.dmp_amplitude_m = p.real("dmp.amplitude_m");
    c.start_offset_m = p.real("dmp.start_offset_m");
    c.kernels = static_cast<int>(p.integer("dmp.kernels"));
    c.fb_k_m_per_n = p.real("fb.k");
    c.rc_k = p.real("rc.k_rc");
    c.rc_epsilon = p.real("rc.epsilon");
    c.rc_alpha0 = p.real("rc.alpha0");
    c.rc_forgetting = p.real("rc.forgetting");
    c.rc_start_s = p.real("rc.start_s");
    c.rc_bins = static_cast<int>(p.integer("rc.samples_per_period"));
    return c;
  }
};

// Object waveform w(theta): a unit sine, or the fundamental plus three harmonics (A scales the
// fundamental).
double waveform_value(Waveform waveform, double theta) {
  if (waveform == Waveform::kSine) return std::sin(theta);
  return std::sin(theta) + 0.5 * std::sin(2.0 * theta + 0.7) + 0.3 * std::sin(3.0 * theta + 1.9) +
         0.15 * std::sin(5.0 * theta + 0.4);
}

// Uniform sample in [-half_width, half_width]; draws nothing when half_width is 0.
double uniform_symmetric(std::mt19937_64& rng, double half_width) {
  if (half_width == 0.0) return 0.0;
  return half_width * (2.0 * std::generate_canonical<double, 53>(rng) - 1.0);
}

constexpr double kDivergenceForceN = 1e6;

class MovingContactTask final : public Task {
 public:
  MovingContactTask() {
    description_.name = "moving-contact";
    description_.description =
        "Keep a desired force on a periodically moving object: feedback vs feedback + "
        "repetitive-control feed-forward (P2 IV)";
    description_.controllers = {"fb", "fb+ff"};
    const auto positive = ParamRange::positive();
    const auto non_negative = ParamRange::non_negative();
    auto& s = description_.params;
    s.push_back(ParamSpec::real("duration_s", 30.0, {0.0, 3600.0, true, false}, "s",
                                "simulated time; must cover at least two object periods"));
    s.push_back(ParamSpec::real("control.dt_s", 1e-3, {0.0, 0.1, true, false}, "s",
                                "control and plant period"));
    s.push_back(ParamSpec::choice("object.waveform", "sine", {"sine", "complex"},
                                  "object motion: a sine or a sine with three harmonics"));
    s.push_back(ParamSpec::real("object.amplitude_m", 0.05, ParamRange::closed(0.0, 1.0), "m",
                                "amplitude of the object's fundamental"));
    s.push_back(ParamSpec::real("object.frequency_hz", 0.5, {0.0, 10.0, true, false}, "Hz",
                                "object frequency, also the DMP frequency"));
    s.push_back(
        ParamSpec::real("object.center_m", 0.5, ParamRange{}, "m", "centre of the object motion"));
    s.push_back(ParamSpec::real("force.desired_n", 10.0, ParamRange::closed(0.0, 1e4), "N",
                                "desired pressing force F_des"));
    s.push_back(ParamSpec::real("env.stiffness_n_per_m", 500.0, {0.0, 1e6, true, false}, "N/m",
                                "stiffness k_env of the elastic contact (P2 eq 9)"));
    s.push_back(ParamSpec::real("noise.position_m", 0.0, ParamRange::closed(0.0, 0.1), "m",
                                "half width of the uniform noise on the measured robot position"));
    s.push_back(ParamSpec::real("dmp.goal_m", 0.5, ParamRange{}, "m", "goal g of the DMP"));
    s.push_back(ParamSpec::real("dmp.amplitude_m", 0.025, ParamRange::closed(0.0, 1.0), "m",
                                "amplitude of the initial (too small) DMP motion"));
    s.push_back(ParamSpec::real("dmp.start_offset_m", 0.005, ParamRange::closed(0.0, 0.1), "m",
                                "half width of the random initial position offset"));
    s.push_back(ParamSpec::integer("dmp.kernels", 25, ParamRange::closed(2, 500),
                                   "von Mises kernels of the DMP and of c_ff"));
    s.push_back(ParamSpec::real("fb.k", 0.048, non_negative, "m/N",
                                "feedback gain k of c_fb = k (F_des - F) (P2 eq 8)"));
    s.push_back(ParamSpec::real("rc.k_rc", 0.09, positive, "m/N",
                                "learning gain L = k_RC of repetitive control (P2 eq 12)"));
    s.push_back(ParamSpec::real("rc.epsilon", 0.95, {0.0, 1.0, true, false}, "",
                                "robustness factor epsilon of the Q filter (P2 eq 13)"));
    s.push_back(ParamSpec::real("rc.alpha0", 0.5, {0.0, 1.0, true, true}, "",
                                "alpha_0 of Q; alpha_1 = (1 - alpha_0) / 2 (P2 eq 14)"));
    s.push_back(ParamSpec::real("rc.forgetting", 0.99, {0.0, 1.0, true, false}, "",
                                "forgetting factor lambda of the ILWR encoding c_ff (P2 eq 11)"));
    s.push_back(ParamSpec::integer("rc.samples_per_period", 100, ParamRange::closed(3, 100000),
                                   "T, phase bins of the RC period delay line (Q acts on bins)"));
    s.push_back(ParamSpec::real("rc.start_s", 0.0, non_negative, "s",
                                "time at which repetitive learning starts"));
  }

  const TaskDescription& describe() const override { return description_; }

  TaskResult run(const ParamSet& params, std::string_view controller,
                 TaskContext& context) const override {
    const MovingContactConfig c = MovingContactConfig::from(params);
    const bool feedforward = controller == "fb+ff";
    const double period_s = 1.0 / c.frequency_hz;
    const double omega = 2.0 * std::numbers::pi * c.frequency_hz;
    const int periods = static_cast<int>(std::floor(c.duration_s / period_s + 1e-9));
    if (periods < 2) {
      throw InputError("'duration_s' must cover at least two object periods (>= " +
                       format_double(2.0 * period_s) + " s), got " + format_double(c.duration_s));
    }
    const int samples_per_period = static_cast<int>(std::lround(period_s / c.dt_s));
    if (samples_per_period < 3) {
      throw InputError("'control.dt_s' must give at least 3 ticks per object period, got " +
                       format_double(c.dt_s));
    }

    // The initial DMP: the object's frequency, too small an amplitude (P2 IV).
    PeriodicDmpParams dmp_params;
    dmp_params.kernels = c.kernels;
    Eigen::MatrixXd demo(samples_per_period, 1);
    for (int i = 0; i < samples_per_period; ++i) {
      demo(i, 0) = c.dmp_goal_m + c.dmp_amplitude_m * std::sin(omega * i * c.dt_s);
    }
    PeriodicDmpFit fit = fit_periodic_dmp(dmp_params, demo, c.dt_s, omega);
    const PeriodicDmp& dmp = fit.dmp;
    PeriodicDmpState state = fit.initial_state;
    state.y[0] += uniform_symmetric(context.rng, c.start_offset_m);
    PeriodicDmpWorkspace workspace = dmp.make_workspace();
    BasisActivation activation(dmp.kernels());

    const ForceCoupling coupling(1, c.fb_k_m_per_n);
    RepetitiveControlParams rc_params;
    rc_params.samples_per_period = c.rc_bins;
    rc_params.learning_gain = c.rc_k;
    rc_params.epsilon = c.rc_epsilon;
    rc_params.alpha0 = c.rc_alpha0;
    rc_params.alpha1 = 0.5 * (1.0 - c.rc_alpha0);
    RepetitiveControl rc(1, rc_params);
    PhaseFeedforwardParams ff_params;
    ff_params.forgetting = c.rc_forgetting;
    PhaseFeedforward ff(dmp.kernels(), 1, ff_params);

    TraceRecorder& trace = context.trace;
    const int col_object = trace.add_column("object_m");
    const int col_robot = trace.add_column("robot_m");
    const int col_force = trace.add_column("force_n");
    const int col_error = trace.add_column("force_error_n");
    const int col_fb = trace.add_column("c_fb_m");
    const int col_ff = trace.add_column("c_ff_m");
    const auto ticks = static_cast<std::int64_t>(std::llround(c.duration_s / c.dt_s));
    trace.reserve(static_cast<std::size_t>(ticks));

    Eigen::VectorXd desired = Eigen::VectorXd::Constant(1, c.desired_force_n);
    Eigen::VectorXd measured(1);
    Eigen::VectorXd error(1);
    Eigen::VectorXd u_rc = Eigen::VectorXd::Zero(1);
    Eigen::VectorXd c_ff = Eigen::VectorXd::Zero(1);
    Eigen::VectorXd c_fb(1);
    Eigen::VectorXd coupling_velocity(1);
    const Eigen::VectorXd no_acceleration = Eigen::VectorXd::Zero(1);

    TaskResult result;
    const std::int64_t progress_every = std::max<std::int64_t>(1, ticks / 100);
    std::int64_t tick = 0;
    for (; tick < ticks; ++tick) {
      const double t = static_cast<double>(tick) * c.dt_s;
      const double object_m = c.center_m + c.amplitude_m * waveform_value(c.waveform, omega * t);
      const double robot_m = state.y[0];
      const double force_n = c.stiffness_n_per_m * (robot_m - object_m);
      const double noisy_m = robot_m + uniform_symmetric(context.rng, c.noise_m);
      measured[0] = c.stiffness_n_per_m * (noisy_m - object_m);
      error = desired - measured;

      dmp.basis().evaluate(state.phase_rad, activation);
      if (feedforward && t >= c.rc_start_s) {
        ff.evaluate(activation, c_ff);
        rc.step(state.phase_rad, error, u_rc);
        ff.update(activation, u_rc);
      }
      coupling.feedback(desired, measured, c_fb);
      coupling_velocity = c_fb + c_ff;

      trace.begin_row(t);
      trace.set(col_object, object_m);
      trace.set(col_robot, robot_m);
      trace.set(col_force, force_n);
      trace.set(col_error, c.desired_force_n - force_n);
      trace.set(col_fb, c_fb[0]);
      trace.set(col_ff, c_ff[0]);

      if (!std::isfinite(force_n) || std::abs(force_n) > kDivergenceForceN) {
        result.status = Status::diverged("force at t=" + format_double(t) + " s");
        ++tick;
        break;
      }
      dmp.step(state, c.dt_s, workspace, activation, coupling_velocity, no_acceleration);
      if (context.progress && tick % progress_every == 0) {
        context.progress(static_cast<double>(tick) / static_cast<double>(ticks));
      }
    }
    if (context.progress) context.progress(1.0);
    result.physics_steps = tick;
    result.sim_time_s = static_cast<double>(tick) * c.dt_s;

    const double half_tick = 0.5 * c.dt_s;
    for (int k = 0; k < periods; ++k) {
      const ColumnStats stats =
          column_stats(trace, col_error, k * period_s - half_tick, (k + 1) * period_s - half_tick);
      if (stats.count == 0) break;
      MetricSet cycle;
      cycle.set("force_rms_n", stats.rms);
      cycle.set("force_max_n", stats.max_abs);
      result.cycles.push_back(cycle);
    }
    const ColumnStats last = column_stats(trace, col_error, (periods - 2) * period_s - half_tick,
                                          periods * period_s - half_tick);
    result.metrics.set("force_rms_n", last.rms);
    result.metrics.set("force_max_n", last.max_abs);
    return result;
  }

 private:
  TaskDescription description_;
};

}  // namespace

std::unique_ptr<Task> make_moving_contact_task() { return std::make_unique<MovingContactTask>(); }

}  // namespace tandem
