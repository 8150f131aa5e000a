#include "tandem/tasks/moving_contact.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/primitives/basis.hpp"
#include "tandem/primitives/coupling.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/primitives/periodic_dmp.hpp"
#include "tandem/primitives/repetitive_control.hpp"
#include "tandem/tasks/param_binding.hpp"
#include "tandem/tasks/rc_params.hpp"
#include "tandem/tasks/schema_pieces.hpp"

namespace tandem {

namespace {

enum class Waveform { kSine, kComplex };

const ChoiceTable<Waveform> kWaveforms{{"sine", Waveform::kSine}, {"complex", Waveform::kComplex}};

struct MovingContactConfig {
  WorldConfig world;
  double duration_s = 0.0;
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
  double goal_force_rms_n = 0.0;
};

ParamBinding<MovingContactConfig> make_binding() {
  using C = MovingContactConfig;
  const auto positive = ParamRange::positive();
  const auto non_negative = ParamRange::non_negative();
  ParamBinding<C> b;
  b.real("duration_s", &C::duration_s, 30.0, {0.0, 3600.0, true, false}, "s",
         "simulated time; must cover at least two object periods");
  b.include(&C::world, world_binding(WorldConfig{}, false));
  b.choice("object.waveform", &C::waveform, kWaveforms, Waveform::kSine,
           "object motion: a sine or a sine with three harmonics");
  b.real("object.amplitude_m", &C::amplitude_m, 0.05, ParamRange::closed(0.0, 1.0), "m",
         "amplitude of the object's fundamental");
  b.real("object.frequency_hz", &C::frequency_hz, 0.5, {0.0, 10.0, true, false}, "Hz",
         "object frequency, also the DMP frequency");
  b.real("object.center_m", &C::center_m, 0.5, ParamRange::closed(-1e3, 1e3), "m",
         "centre of the object motion");
  b.real("force.desired_n", &C::desired_force_n, 10.0, ParamRange::closed(0.0, 1e4), "N",
         "desired pressing force F_des");
  b.real("env.stiffness_n_per_m", &C::stiffness_n_per_m, 500.0, {0.0, 1e6, true, false}, "N/m",
         "stiffness k_env of the elastic contact (P2 eq 9)");
  b.real("noise.position_m", &C::noise_m, 0.0, ParamRange::closed(0.0, 0.1), "m",
         "half width of the uniform noise on the measured robot position");
  b.real("dmp.goal_m", &C::dmp_goal_m, 0.5, ParamRange::closed(-1e3, 1e3), "m",
         "goal g of the DMP");
  b.real("dmp.amplitude_m", &C::dmp_amplitude_m, 0.025, ParamRange::closed(0.0, 1.0), "m",
         "amplitude of the initial (too small) DMP motion");
  b.real("dmp.start_offset_m", &C::start_offset_m, 0.005, ParamRange::closed(0.0, 0.1), "m",
         "half width of the random initial position offset");
  b.integer("dmp.kernels", &C::kernels, 25, ParamRange::closed(2, 500),
            "von Mises kernels of the DMP and of c_ff");
  b.real("fb.k", &C::fb_k_m_per_n, 0.048, non_negative, "m/N",
         "feedback gain k of c_fb = k (F_des - F) (P2 eq 8)");
  b.real("rc.k_rc", &C::rc_k, 0.09, positive, "m/N",
         "learning gain L = k_RC of repetitive control (P2 eq 12)");
  b.real("rc.epsilon", &C::rc_epsilon, 0.95, {0.0, 1.0, true, false}, "",
         "robustness factor epsilon of the Q filter (P2 eq 13)");
  b.real("rc.alpha0", &C::rc_alpha0, 0.5, {0.0, 1.0, true, true}, "",
         "alpha_0 of Q; alpha_1 = (1 - alpha_0) / 2 (P2 eq 14)");
  b.real("rc.forgetting", &C::rc_forgetting, 0.99, {0.0, 1.0, true, false}, "",
         "forgetting factor lambda of the ILWR encoding c_ff (P2 eq 11)");
  b.integer("rc.samples_per_period", &C::rc_bins, 100, ParamRange::closed(3, 100000),
            "T, phase bins of the RC period delay line (Q acts on bins)");
  b.real("rc.start_s", &C::rc_start_s, 0.0, non_negative, "s",
         "time at which repetitive learning starts");
  b.real("goal.force_rms_n", &C::goal_force_rms_n, 1.0, positive, "N",
         "goal: RMS force error over the last two periods at most this");
  return b;
}

// Object waveform w(theta): a unit sine, or the fundamental plus three harmonics (A scales the
// fundamental).
double waveform_value(Waveform waveform, double theta) {
  if (waveform == Waveform::kSine) return std::sin(theta);
  return std::sin(theta) + 0.5 * std::sin(2.0 * theta + 0.7) + 0.3 * std::sin(3.0 * theta + 1.9) +
         0.15 * std::sin(5.0 * theta + 0.4);
}

constexpr double kDivergenceForceN = 1e6;

// The plant of P2 IV: a perfectly tracking robot (R1 = 1) pressing along +z on an object that
// moves periodically, through the elastic contact F = k_env (y - o) (P2 eq 9). The measured force
// uses the robot position with uniform noise.
class MovingContactPlant final : public TrackingPlant {
 public:
  MovingContactPlant(const MovingContactConfig& c, double start_m, std::mt19937_64& noise)
      : TrackingPlant(Eigen::Vector3d(0.0, 0.0, start_m)),
        c_(c),
        omega_(2.0 * std::numbers::pi * c.frequency_hz),
        noise_(noise) {}

  void observe(int /*arm*/, ArmObservation& o) override {
    object_m_ = c_.center_m + c_.amplitude_m * waveform_value(c_.waveform, omega_ * time_s());
    force_n_ = c_.stiffness_n_per_m * (robot_m() - object_m_);
    const double noisy_m = robot_m() + uniform_symmetric(noise_, c_.noise_m);
    o.X_WTcp.translation().z() = robot_m();
    o.F_env_W[2] = c_.stiffness_n_per_m * (noisy_m - object_m_);
  }

  double time_s() const { return static_cast<double>(steps()) * c_.world.physics_dt_s; }
  double object_m() const { return object_m_; }
  double robot_m() const { return tool_W().z(); }
  double force_n() const { return force_n_; }

 private:
  const MovingContactConfig& c_;
  double omega_;
  double object_m_ = 0.0;
  double force_n_ = 0.0;
  std::mt19937_64& noise_;
};

// The arm's controller: a periodic DMP coupled at velocity level (P2 eq 6-8) to the force error,
// C = k (F_des - F_meas) [+ c_ff(phi)], with c_ff learned by repetitive control (P2 eq 12-14)
// encoded over the phase by ILWR (P2 eq 11) for `fb+ff`.
class MovingContactController final : public ArmController {
 public:
  MovingContactController(const MovingContactConfig& c, bool feedforward, PeriodicDmpFit fit,
                          double start_offset_m, double dt_s)
      : c_(c),
        dt_s_(dt_s),
        feedforward_(feedforward),
        dmp_(std::move(fit.dmp)),
        state_(fit.initial_state),
        workspace_(dmp_.make_workspace()),
        activation_(dmp_.kernels()),
        coupling_(1, c.fb_k_m_per_n),
        rc_(1, repetitive_control_params(c)),
        ff_(dmp_.kernels(), 1, phase_feedforward_params(c)),
        desired_(Eigen::VectorXd::Constant(1, c.desired_force_n)),
        measured_(1),
        error_(1),
        u_rc_(Eigen::VectorXd::Zero(1)),
        c_ff_(Eigen::VectorXd::Zero(1)),
        c_fb_(1),
        velocity_(1),
        no_acceleration_(Eigen::VectorXd::Zero(1)) {
    state_.y[0] += start_offset_m;
  }

  double start_m() const { return state_.y[0]; }
  double c_fb() const { return c_fb_[0]; }
  double c_ff() const { return c_ff_[0]; }

  void step(const ArmObservation& o, const PeerMessage* /*peer*/, ArmCommand& command) override {
    measured_[0] = o.F_env_W[2];
    error_ = desired_ - measured_;
    dmp_.basis().evaluate(state_.phase_rad, activation_);
    if (feedforward_ && o.time_s >= c_.rc_start_s) {
      ff_.evaluate(activation_, c_ff_);
      rc_.step(state_.phase_rad, error_, u_rc_);
      ff_.update(activation_, u_rc_);
    }
    coupling_.feedback(desired_, measured_, c_fb_);
    velocity_ = c_fb_ + c_ff_;
    dmp_.step(state_, dt_s_, workspace_, activation_, velocity_, no_acceleration_);
    command.mode = CommandMode::kPosition;
    command.X_WT.translation().z() = state_.y[0];
  }

 private:
  const MovingContactConfig& c_;
  double dt_s_;
  bool feedforward_;
  PeriodicDmp dmp_;
  PeriodicDmpState state_;
  PeriodicDmpWorkspace workspace_;
  BasisActivation activation_;
  ForceCoupling coupling_;
  RepetitiveControl rc_;
  PhaseFeedforward ff_;
  Eigen::VectorXd desired_, measured_, error_, u_rc_, c_ff_, c_fb_, velocity_;
  const Eigen::VectorXd no_acceleration_;
};

// Trace, per-period windows of the true force error, and the last two periods.
class MovingContactHooks final : public EpisodeHooks {
 public:
  MovingContactHooks(const MovingContactConfig& c, int periods, TraceRecorder& trace,
                     const MovingContactPlant& plant, const MovingContactController& arm)
      : c_(c),
        periods_(periods),
        trace_(trace),
        plant_(plant),
        arm_(arm),
        cycles_(periods, {"force_rms_n", "force_max_n"}) {
    col_object_ = trace.add_column("object_m");
    col_robot_ = trace.add_column("robot_m");
    col_force_ = trace.add_column("force_n");
    col_error_ = trace.add_column("force_error_n");
    col_fb_ = trace.add_column("c_fb_m");
    col_ff_ = trace.add_column("c_ff_m");
  }

  Status after_tick(const ArmObservation& o, bool recording) override {
    const double force_n = plant_.force_n();
    const double error_n = c_.desired_force_n - force_n;
    if (recording) {
      trace_.set(col_object_, plant_.object_m());
      trace_.set(col_robot_, plant_.robot_m());
      trace_.set(col_force_, force_n);
      trace_.set(col_error_, error_n);
      trace_.set(col_fb_, arm_.c_fb());
      trace_.set(col_ff_, arm_.c_ff());
    }
    if (!std::isfinite(force_n) || std::abs(force_n) > kDivergenceForceN) {
      return Status::diverged("force at t=" + format_double(o.time_s) + " s");
    }
    if (o.window < periods_) {
      window_.add(error_n);
      if (o.window >= periods_ - 2) last_two_.add(error_n);
    }
    return Status::ok();
  }

  void end_window(int window) override {
    if (window >= periods_) return;
    cycles_[window].set("force_rms_n", window_.rms());
    cycles_[window].set("force_max_n", window_.max_abs);
    window_.clear();
  }

  std::vector<MetricSet> cycles(int windows) { return cycles_.take(std::min(windows, periods_)); }
  const WindowStats& last_two() const { return last_two_; }

 private:
  const MovingContactConfig& c_;
  int periods_;
  TraceRecorder& trace_;
  const MovingContactPlant& plant_;
  const MovingContactController& arm_;
  int col_object_, col_robot_, col_force_, col_error_, col_fb_, col_ff_;
  WindowStats window_;
  WindowStats last_two_;
  WindowMetrics cycles_;
};

class MovingContactTask final : public BoundTask<MovingContactConfig> {
 public:
  MovingContactTask()
      : BoundTask("moving-contact",
                  "Keep a desired force on a periodically moving object: feedback vs feedback + "
                  "repetitive-control feed-forward (P2 IV)",
                  std::vector<std::string>{"fb", "fb+ff"}, make_binding()) {}

  TaskResult run_config(const MovingContactConfig& c, std::string_view controller,
                        TaskContext& context) const override {
    EpisodeClock clock = c.world.clock();
    const double dt_s = clock.control_dt_s();
    const double period_s = 1.0 / c.frequency_hz;
    const double omega = 2.0 * std::numbers::pi * c.frequency_hz;
    const int periods = static_cast<int>(std::floor(c.duration_s / period_s + 1e-9));
    if (periods < 2) {
      throw InputError("'duration_s' must cover at least two object periods (>= " +
                       format_double(2.0 * period_s) + " s), got " + format_double(c.duration_s));
    }
    const int samples_per_period = static_cast<int>(std::lround(period_s / dt_s));
    if (samples_per_period < 3) {
      throw InputError("'control.rate_hz' must give at least 3 ticks per object period, got " +
                       format_double(c.world.control_rate_hz));
    }
    clock.ticks = clock.ticks_in(c.duration_s);
    clock.ticks_per_window = samples_per_period;

    // The initial DMP: the object's frequency, too small an amplitude (P2 IV).
    PeriodicDmpParams dmp_params;
    dmp_params.kernels = c.kernels;
    Eigen::MatrixXd demo(samples_per_period, 1);
    for (int i = 0; i < samples_per_period; ++i) {
      demo(i, 0) = c.dmp_goal_m + c.dmp_amplitude_m * std::sin(omega * i * dt_s);
    }
    const double offset_m = uniform_symmetric(context.streams[RngStream::kInit], c.start_offset_m);
    MovingContactController arm(c, controller == "fb+ff",
                                fit_periodic_dmp(dmp_params, demo, dt_s, omega), offset_m, dt_s);
    MovingContactPlant plant(c, arm.start_m(), context.streams[RngStream::kNoise]);
    MovingContactHooks hooks(c, periods, context.trace, plant, arm);
    ArmController* const arms[] = {&arm};

    TaskResult result;
    result.plant = Plant::kAnalytic;
    const EpisodeStats stats =
        run_episode(clock, plant, arms, PeerChannelParams{}, PeerTopology::none(1), hooks, context);
    result.take(stats);
    result.cycles = hooks.cycles(stats.windows);
    result.metrics.set("force_rms_n", hooks.last_two().rms());
    result.metrics.set("force_max_n", hooks.last_two().max_abs);
    if (result.status.is_ok()) {
      result.status =
          goal_at_most(result.metrics, "force_rms_n", c.goal_force_rms_n, "goal.force_rms_n");
    }
    return result;
  }
};

}  // namespace

std::unique_ptr<Task> make_moving_contact_task() { return std::make_unique<MovingContactTask>(); }

}  // namespace tandem
