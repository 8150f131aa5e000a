// `surface-follow` (P3 IV-A, Fig 1-2): a KUKA LWR 4+ in Bullet holds a roller (a sphere welded
// under its pad) and moves it along x at constant speed over an unknown triangle-shaped surface
// (a generated mesh, `surface.peak_m` high and `surface.width_m` wide at its base, flat before and
// after), keeping a constant force along z. The search path is a straight line in x encoded as a
// discrete DMP; the height is the admittance force control of P3 eq 16 on the reference,
//   z_c(k) = z_DMP(k) - (K_fi sum_j e(j) + K_fp e(k) + s(k)),   e = F_d - F_z,
// under Cartesian impedance (1000/1000/500 N/m, 100 N m/rad), with the feed-forward s(k):
// none (`fb`), standard ILC learned after each cycle from the applied displacement (P3 eq 10, 13;
// `ilc`), or RRILC over the DMP's Gaussian kernels, updated every tick (P3 eq 11-15; `rrilc`).
// Every cycle runs from the same start in a fresh world (the ILC assumption of equal initial
// conditions); the admittance's sum restarts with each cycle, and RRILC's covariance is reset to
// `learn.covariance_reset` I at each cycle's start (P3).
//
// Metrics per cycle (`cycles`, over the move along the path): `force_rms_n` and
// `force_max_abs_error_n` (desired against the wrist's reading), `contact_lost_s` (time with the
// reading below `contact.threshold_n`); overall the last cycle's.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "tandem/core/format.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/engine/triangle_mesh.hpp"
#include "tandem/primitives/basis.hpp"
#include "tandem/primitives/discrete_dmp.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/primitives/ilc.hpp"
#include "tandem/primitives/recursive_learning.hpp"
#include "tandem/robots/ik.hpp"
#include "tandem/tasks/assets.hpp"
#include "tandem/tasks/bullet_arms.hpp"
#include "tandem/tasks/epoch_worlds.hpp"
#include "tandem/tasks/param_binding.hpp"
#include "tandem/tasks/schema_pieces.hpp"
#include "tandem/tasks/task.hpp"

namespace tandem {

namespace {

enum class Learner { kNone, kIlc, kRrilc };
// Which part of the applied feedback RRILC's target adds to sigma (P3 eq 15's C e).
enum class RrilcFeedback { kNone, kProportional, kAdmittance };
const ChoiceTable<RrilcFeedback> kRrilcFeedbacks{{"none", RrilcFeedback::kNone},
                                                 {"proportional", RrilcFeedback::kProportional},
                                                 {"admittance", RrilcFeedback::kAdmittance}};

const ChoiceTable<Learner> kLearners{
    {"fb", Learner::kNone}, {"ilc", Learner::kIlc}, {"rrilc", Learner::kRrilc}};

// The roller's centre sits this far below the pad's face plus its radius (a gap, so that the
// weld never starts in contact with the pad).
constexpr double kRollerGapM = 0.005;
// The roller starts this far above the flat surface: the admittance finds the contact.
constexpr double kStartGapM = 0.002;
// The flat surface extends this far beyond both ends of the path [m].
constexpr double kSurfaceMarginM = 0.1;
// Width of the surface across the path (y) [m].
constexpr double kSurfaceWidthM = 0.2;
// A wrist reading beyond this means the world ran away [N].
constexpr double kDivergedForceN = 1e4;

struct SurfaceFollowConfig {
  WorldConfig world;
  int cycles = 0;
  double peak_m = 0.0;
  double width_m = 0.0;
  double surface_stiffness = 0.0;
  double surface_damping = 0.0;
  double friction = 0.0;
  double roller_radius_m = 0.0;
  double roller_mass_kg = 0.0;
  double path_length_m = 0.0;
  double path_start_x_m = 0.0;
  double speed_m_per_s = 0.0;
  double ramp_s = 0.0;
  double settle_s = 0.0;
  int kernels = 0;
  double force_n = 0.0;
  double threshold_n = 0.0;
  double k_fi = 0.0;
  double k_fp = 0.0;
  double learning_gain = 0.0;
  double q = 0.0;
  int delay_ticks = 0;
  double forgetting = 0.0;
  double covariance_reset = 0.0;
  RrilcFeedback rrilc_feedback = RrilcFeedback::kNone;
  ImpedanceConfig impedance;
  double goal_force_rms_n = 0.0;
  double goal_contact_lost_s = 0.0;
};

ParamBinding<SurfaceFollowConfig> make_binding() {
  using C = SurfaceFollowConfig;
  const auto positive = ParamRange::positive();
  const auto non_negative = ParamRange::non_negative();
  ParamBinding<C> b;
  b.include(&C::world, world_binding(WorldConfig{1e-3, 10, 100.0}, true));
  b.integer("cycles", &C::cycles, 5, ParamRange::closed(1, 100),
            "learning cycles over the same path, each from the same start in a fresh world");
  b.real("surface.peak_m", &C::peak_m, 0.05, ParamRange::closed(0.0, 0.12), "m",
         "height of the triangle's apex above the flat surface");
  b.real("surface.width_m", &C::width_m, 0.15, ParamRange::closed(0.02, 1.0), "m",
         "base of the triangle along x, centred on the path (at most the path's length)");
  b.real("surface.stiffness_n_per_m", &C::surface_stiffness, 2e4, positive, "N/m",
         "contact stiffness between the roller and the surface");
  b.real("surface.damping_n_s_per_m", &C::surface_damping, 200.0, non_negative, "N s/m",
         "contact damping between the roller and the surface");
  b.real("surface.friction", &C::friction, 0.1, ParamRange::closed(0.0, 2.0), "",
         "friction between the roller and the surface (a roller rolls: low)");
  b.real("roller.radius_m", &C::roller_radius_m, 0.025, ParamRange::closed(0.01, 0.05), "m",
         "radius of the roller, a sphere welded under the pad");
  b.real("roller.mass_kg", &C::roller_mass_kg, 0.05, ParamRange::closed(0.01, 1.0), "kg",
         "mass of the roller (the wrist is tared with it held in the air)");
  b.real("path.length_m", &C::path_length_m, 0.3, ParamRange::closed(0.1, 0.6), "m",
         "length of the straight search path along x");
  b.real("path.start_x_m", &C::path_start_x_m, 0.42, ParamRange::closed(0.3, 0.7), "m",
         "x of the path's start in W (the LWR's base at the origin)");
  b.real("path.speed_m_per_s", &C::speed_m_per_s, 0.15, ParamRange::closed(0.01, 0.5), "m/s",
         "speed along the path between its ramps");
  b.real("path.ramp_s", &C::ramp_s, 0.2, ParamRange::closed(0.0, 2.0), "s",
         "the speed ramps up and down over this long at the path's ends (a cosine)");
  b.real("path.settle_s", &C::settle_s, 1.0, ParamRange::closed(0.1, 10.0), "s",
         "each cycle holds at the path's start this long under the admittance before moving");
  b.integer("dmp.kernels", &C::kernels, 30, ParamRange::closed(2, 500),
            "Gaussian kernels of the discrete DMP, also RRILC's features");
  b.real("force.desired_n", &C::force_n, 5.0, ParamRange::closed(0.5, 50.0), "N",
         "desired pressing force F_d along -z");
  b.real("contact.threshold_n", &C::threshold_n, 0.5, ParamRange::closed(0.0, 5.0), "N",
         "contact counts as lost while the wrist reads less than this");
  b.real("admittance.k_fi", &C::k_fi, 1e-4, non_negative, "m/N",
         "K_fi, gain of the sum of force errors (per control tick) in P3 eq 16");
  b.real("admittance.k_fp", &C::k_fp, 1e-3, non_negative, "m/N",
         "K_fp, proportional force gain of P3 eq 16");
  b.real("learn.l", &C::learning_gain, 1e-3, positive, "m/N", "learning gain L (P3 eq 13, 15)");
  b.real("learn.q", &C::q, 0.99, {0.0, 1.0, true, false}, "", "robustness factor Q (P3 eq 13, 15)");
  b.integer("learn.delay_ticks", &C::delay_ticks, 3, ParamRange::closed(0, 100),
            "d, lead of the learning error in control ticks (P3: 3)");
  b.real("learn.forgetting", &C::forgetting, 1.0, {0.0, 1.0, true, false}, "",
         "RRILC's forgetting factor lambda (P3: 1)");
  b.real("learn.covariance_reset", &C::covariance_reset, 10.0, positive, "",
         "RRILC's covariance is set to this times I at each cycle's start (P3: 10)");
  b.choice("learn.rrilc_feedback", &C::rrilc_feedback, kRrilcFeedbacks, RrilcFeedback::kNone,
           "the feedback term C e of RRILC's target (P3 eq 15): none, K_fp e, or the whole "
           "admittance displacement");
  b.include(&C::impedance, impedance_binding("impedance", {1000.0, 500.0, 100.0, 60.0, 1.0}));
  b.real("goal.force_rms_n", &C::goal_force_rms_n, 1.0, positive, "N",
         "goal: RMS force error over the last cycle's move at most this");
  b.real("goal.contact_lost_s", &C::goal_contact_lost_s, 0.0, non_negative, "s",
         "goal: contact lost for at most this long in the last cycle");
  return b;
}

// The surface's height above its flat part at distance s along the path [m]: flat, then the
// triangle centred on the path, then flat.
double surface_height_m(const SurfaceFollowConfig& c, double s_m) {
  const double half = 0.5 * c.width_m;
  const double from_apex = std::abs(s_m - 0.5 * c.path_length_m);
  return from_apex >= half ? 0.0 : c.peak_m * (1.0 - from_apex / half);
}

// The surface as a sheet of triangles in its frame (origin on the flat part under the path's
// start, x along the path, z up), counter-clockwise seen from above: vertices only where the
// slope changes.
std::shared_ptr<const TriangleMesh> surface_mesh(const SurfaceFollowConfig& c) {
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->source = "surface-follow's triangle surface";
  const double mid = 0.5 * c.path_length_m;
  const double stations[] = {-kSurfaceMarginM, mid - 0.5 * c.width_m, mid, mid + 0.5 * c.width_m,
                             c.path_length_m + kSurfaceMarginM};
  for (const double x : stations) {
    const double z = surface_height_m(c, x);
    mesh->vertices_m.emplace_back(x, -0.5 * kSurfaceWidthM, z);
    mesh->vertices_m.emplace_back(x, 0.5 * kSurfaceWidthM, z);
  }
  for (int i = 0; i + 1 < static_cast<int>(std::size(stations)); ++i) {
    const int a = 2 * i;
    mesh->triangles.push_back({a, a + 2, a + 3});
    mesh->triangles.push_back({a, a + 3, a + 1});
  }
  return mesh;
}

// The search path: x from 0 to the path's length, at constant speed between cosine ramps of the
// speed, sampled at the control rate (the DMP is fitted to it).
Eigen::MatrixXd search_path(const SurfaceFollowConfig& c, double dt_s) {
  const double ramp = c.ramp_s;
  const double duration = c.path_length_m / c.speed_m_per_s + ramp;
  const int samples = static_cast<int>(std::lround(duration / dt_s)) + 1;
  Eigen::MatrixXd path(samples, 1);
  double x = 0.0;
  for (int i = 0; i < samples; ++i) {
    path(i, 0) = x;
    // Midpoint rule on the speed profile v(t) = v r(t), r a cosine ramp at both ends.
    const double t = (i + 0.5) * dt_s;
    double r = 1.0;
    if (ramp > 0.0 && t < ramp) r = 0.5 * (1.0 - std::cos(std::numbers::pi * t / ramp));
    if (ramp > 0.0 && t > duration - ramp) {
      r = 0.5 * (1.0 - std::cos(std::numbers::pi * std::max(duration - t, 0.0) / ramp));
    }
    x += c.speed_m_per_s * r * dt_s;
  }
  path(samples - 1, 0) = c.path_length_m;
  return path;
}

// The arm: each cycle holds at the path's start for `path.settle_s`, then follows the discrete
// DMP along x; z is the admittance law of P3 eq 16 with the learner's feed-forward.
class FollowController final : public ArmController {
 public:
  FollowController(const SurfaceFollowConfig& c, Learner learner, DiscreteDmp dmp,
                   const Eigen::Isometry3d& X_WStart, double dt_s, std::int64_t settle_ticks,
                   std::int64_t move_ticks, double tare_n)
      : c_(c),
        learner_(learner),
        dt_s_(dt_s),
        settle_ticks_(settle_ticks),
        move_ticks_(move_ticks),
        dmp_(std::move(dmp)),
        state_(dmp_.initial_state()),
        workspace_(dmp_.make_workspace()),
        activation_(dmp_.kernels()),
        start_activation_(dmp_.kernels()),
        ilc_(1, ilc_params(c, move_ticks)),
        rrilc_(dmp_.kernels(), 1, rrilc_params(c)),
        X_WStart_(X_WStart),
        tare_n_(tare_n),
        error_(1),
        feedback_(1),
        displacement_(Eigen::VectorXd::Zero(1)),
        feedforward_(Eigen::VectorXd::Zero(1)),
        rrilc_feedback_(Eigen::VectorXd::Zero(1)) {
    dmp_.basis().evaluate(1.0, start_activation_);
  }

  void step(const ArmObservation& o, const PeerMessage* /*peer*/, ArmCommand& command) override {
    // The wrist's reading, tared with the roller held still in the air, positive pressing down.
    measured_n_ = -o.F_env_W[2] - tare_n_;
    tcp_W_ = o.X_WTcp.translation();
    error_[0] = c_.force_n - measured_n_;
    sum_m_ += c_.k_fi * error_[0];
    feedback_[0] = sum_m_ + c_.k_fp * error_[0];
    moving_ = o.window_tick >= settle_ticks_;
    command.mode = CommandMode::kImpedance;
    command.X_WT = X_WStart_;
    command.V_WT_W.setZero();
    if (!moving_) {
      // Hold at the path's start, with the learned feed-forward of the path's start.
      if (learner_ == Learner::kIlc) ilc_.feedforward(0.0, feedforward_);
      if (learner_ == Learner::kRrilc) rrilc_.feedforward(start_activation_, feedforward_);
      displacement_ = feedback_ + feedforward_;
    } else {
      const std::int64_t k = std::min(o.window_tick - settle_ticks_, move_ticks_ - 1);
      const double progress = static_cast<double>(k) / static_cast<double>(move_ticks_ - 1);
      dmp_.basis().evaluate(state_.x, activation_);
      switch (learner_) {
        case Learner::kNone:
          displacement_ = feedback_;
          break;
        case Learner::kIlc:
          ilc_.step(progress, error_, feedback_, displacement_);
          break;
        case Learner::kRrilc:
          rrilc_feedback_[0] = c_.rrilc_feedback == RrilcFeedback::kAdmittance ? feedback_[0]
                               : c_.rrilc_feedback == RrilcFeedback::kProportional
                                   ? c_.k_fp * error_[0]
                                   : 0.0;
          rrilc_.step(activation_, error_, rrilc_feedback_, displacement_);
          displacement_ += feedback_ - rrilc_feedback_;
          break;
      }
      feedforward_ = displacement_ - feedback_;
      dmp_.step(state_, dt_s_, workspace_, activation_, no_coupling(), no_coupling());
      command.X_WT.translation().x() += state_.y[0];
      command.V_WT_W[0] = state_.z[0] / dmp_.tau_s();
    }
    command.X_WT.translation().z() -= displacement_[0];
    command_z_m_ = command.X_WT.translation().z();
    c_.impedance.apply(command);
  }

  // The cycle ended: the learners learn, everything else starts over.
  void end_cycle() {
    if (learner_ == Learner::kIlc) ilc_.finish_trial();
    if (learner_ == Learner::kRrilc) {
      rrilc_.finish_trial();
      rrilc_.start_cycle();
    }
    dmp_.reset(state_);
    sum_m_ = 0.0;
  }

  bool moving() const { return moving_; }
  double measured_n() const { return measured_n_; }
  double error_n() const { return error_[0]; }
  const Eigen::Vector3d& tcp_W() const { return tcp_W_; }
  double path_x_m() const { return state_.y[0]; }
  double command_z_m() const { return command_z_m_; }
  double admittance_m() const { return feedback_[0]; }
  double feedforward_m() const { return feedforward_[0]; }

 private:
  static IlcParams ilc_params(const SurfaceFollowConfig& c, std::int64_t move_ticks) {
    IlcParams p;
    p.samples = static_cast<int>(move_ticks);  // one grid point per control tick of the move
    p.q = c.q;
    p.learning_gain = c.learning_gain;
    p.delay_samples = c.delay_ticks;
    return p;
  }
  static RecursiveLearningParams rrilc_params(const SurfaceFollowConfig& c) {
    RecursiveLearningParams p;
    p.q = c.q;
    p.learning_gain = c.learning_gain;
    p.feedback_gain = 0.0;  // the admittance law is the feedback
    p.delay_samples = c.delay_ticks;
    p.forgetting = c.forgetting;
    p.covariance_reset = c.covariance_reset;
    return p;
  }
  const Eigen::VectorXd& no_coupling() const { return zero_; }

  const SurfaceFollowConfig& c_;
  Learner learner_;
  double dt_s_;
  std::int64_t settle_ticks_;
  std::int64_t move_ticks_;
  DiscreteDmp dmp_;
  DiscreteDmpState state_;
  DiscreteDmpWorkspace workspace_;
  BasisActivation activation_;
  BasisActivation start_activation_;
  Ilc ilc_;
  RecursiveLearning rrilc_;
  Eigen::Isometry3d X_WStart_;
  double tare_n_;
  Eigen::VectorXd error_, feedback_, displacement_, feedforward_, rrilc_feedback_;
  const Eigen::VectorXd zero_ = Eigen::VectorXd::Zero(1);
  double sum_m_ = 0.0;
  double measured_n_ = 0.0;
  double command_z_m_ = 0.0;
  bool moving_ = false;
  Eigen::Vector3d tcp_W_ = Eigen::Vector3d::Zero();
};

using FollowWorlds = EpochWorlds<int>;

// Per cycle: the force error and lost contact over the move; the trace.
class FollowHooks final : public EpisodeHooks {
 public:
  FollowHooks(const SurfaceFollowConfig& c, TraceRecorder& trace, FollowWorlds& worlds,
              FollowController& arm, double dt_s, double path_start_x_m, double surface_z_m)
      : c_(c),
        trace_(trace),
        worlds_(worlds),
        arm_(arm),
        dt_s_(dt_s),
        path_start_x_m_(path_start_x_m),
        surface_z_m_(surface_z_m),
        cycles_(c.cycles, {"force_rms_n", "force_max_abs_error_n", "contact_lost_s"}) {
    col_cycle_ = trace.add_column("cycle");
    col_x_ = trace.add_column("tcp_x_m");
    col_z_ = trace.add_column("tcp_z_m");
    col_path_x_ = trace.add_column("path_x_m");
    col_command_z_ = trace.add_column("command_z_m");
    col_surface_z_ = trace.add_column("surface_z_m");
    col_force_ = trace.add_column("force_n");
    col_error_ = trace.add_column("force_error_n");
    col_admittance_ = trace.add_column("admittance_m");
    col_feedforward_ = trace.add_column("feedforward_m");
    col_moving_ = trace.add_column("moving");
  }

  Status after_tick(const ArmObservation& o, bool recording) override {
    const double force_n = arm_.measured_n();
    if (!std::isfinite(force_n) || std::abs(force_n) > kDivergedForceN) {
      return Status::diverged("wrist force at t=" + format_double(o.time_s) + " s");
    }
    if (recording) {
      trace_.set(col_cycle_, static_cast<double>(o.window));
      trace_.set(col_x_, arm_.tcp_W().x());
      trace_.set(col_z_, arm_.tcp_W().z());
      trace_.set(col_path_x_, path_start_x_m_ + arm_.path_x_m());
      trace_.set(col_command_z_, arm_.command_z_m());
      // The surface's top under the TCP (what the learned displacement follows).
      trace_.set(col_surface_z_,
                 surface_z_m_ + surface_height_m(c_, arm_.tcp_W().x() - path_start_x_m_));
      trace_.set(col_force_, force_n);
      trace_.set(col_error_, arm_.error_n());
      trace_.set(col_admittance_, arm_.admittance_m());
      trace_.set(col_feedforward_, arm_.feedforward_m());
      trace_.set(col_moving_, arm_.moving() ? 1.0 : 0.0);
    }
    if (arm_.moving()) {
      error_.add(arm_.error_n());
      if (force_n < c_.threshold_n) lost_s_ += dt_s_;
    }
    return Status::ok();
  }

  void end_window(int window) override {
    if (window < c_.cycles) {
      MetricSet& m = cycles_[window];
      m.set("force_rms_n", error_.rms());
      m.set("force_max_abs_error_n", error_.max_abs);
      m.set("contact_lost_s", lost_s_);
    }
    error_.clear();
    lost_s_ = 0.0;
    arm_.end_cycle();
    worlds_.next();
  }

  std::vector<MetricSet> cycles(int windows) { return cycles_.take(std::min(windows, c_.cycles)); }

 private:
  const SurfaceFollowConfig& c_;
  TraceRecorder& trace_;
  FollowWorlds& worlds_;
  FollowController& arm_;
  double dt_s_;
  double path_start_x_m_;
  double surface_z_m_;
  WindowMetrics cycles_;
  WindowStats error_;
  double lost_s_ = 0.0;
  int col_cycle_, col_x_, col_z_, col_path_x_, col_command_z_, col_surface_z_, col_force_,
      col_error_, col_admittance_, col_feedforward_, col_moving_;
};

class SurfaceFollowTask final : public BoundTask<SurfaceFollowConfig> {
 public:
  SurfaceFollowTask()
      : BoundTask("surface-follow",
                  "A KUKA LWR in Bullet rolls along an unknown triangle-shaped surface at 5 N: "
                  "admittance force control alone, with ILC, or with RRILC (P3 IV-A)",
                  choice_names(kLearners), make_binding()) {}

  TaskResult run_config(const SurfaceFollowConfig& c, std::string_view controller,
                        TaskContext& context) const override {
    EpisodeClock clock = c.world.clock();
    const double dt_s = clock.control_dt_s();
    const Learner learner = choice_value(kLearners, controller);
    if (c.width_m > c.path_length_m) {
      throw InputError("surface.width_m = " + format_double(c.width_m) +
                       " must not exceed path.length_m = " + format_double(c.path_length_m));
    }
    // The search path as a discrete DMP of x (relative to the path's start).
    DiscreteDmpParams dmp_params;
    dmp_params.kernels = c.kernels;
    DiscreteDmp dmp = fit_discrete_dmp(dmp_params, search_path(c, dt_s), dt_s).dmp;
    const std::int64_t settle_ticks = clock.ticks_in(c.settle_s);
    const std::int64_t move_ticks = clock.ticks_in(dmp.tau_s()) + 1;

    // The start: the LWR's pad face down above the path's start (inverse kinematics from the
    // table-wipe pose).
    Eigen::VectorXd q0(7);
    q0 << 0.0, 0.7, 0.0, -1.3, 0.0, 1.1, 0.0;
    Eigen::Isometry3d X_WStart;
    {
      BulletArmsWorld probe(
          build_scene(scene_spec(c, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), false, false),
                      *context.assets),
          arm_specs());
      probe.set_robot_configuration(0, q0);
      X_WStart = probe.tcp_pose(0);
      X_WStart.translation().x() = c.path_start_x_m;
      const RobotModel& model = *probe.scene().robot_model("lwr");
      RobotData data(model);
      const IkResult r = solve_ik(model, data, model.chain("arm"), X_WStart, IkParams{}, q0);
      if (r.status != IkStatus::kConverged) {
        throw InputError("path.start_x_m = " + format_double(c.path_start_x_m) +
                         ": the LWR cannot reach the path's start (inverse kinematics stops " +
                         format_double(r.position_error_m) + " m short)");
      }
    }
    const Eigen::Vector3d p_WRoller =
        X_WStart.translation() - Eigen::Vector3d(0.0, 0.0, c.roller_radius_m + kRollerGapM);
    // The flat surface's top, just under the roller.
    const Eigen::Vector3d p_WSurface(c.path_start_x_m, X_WStart.translation().y(),
                                     p_WRoller.z() - c.roller_radius_m - kStartGapM);

    std::vector<FollowWorlds::Epoch> epochs;
    for (int cycle = 0; cycle < c.cycles; ++cycle) {
      FollowWorlds::Epoch e;
      e.arms = std::make_unique<BulletArmsWorld>(
          build_scene(scene_spec(c, p_WSurface, p_WRoller, true, true), *context.assets),
          arm_specs());
      e.arms->set_robot_configuration(0, q0);
      weld_roller(*e.arms);
      epochs.push_back(std::move(e));
    }
    FollowWorlds worlds(std::move(epochs));
    const double tare_n = wrist_tare_n(c, X_WStart, q0, p_WRoller, *context.assets);
    FollowController arm(c, learner, std::move(dmp), X_WStart, dt_s, settle_ticks, move_ticks,
                         tare_n);
    FollowHooks hooks(c, context.trace, worlds, arm, dt_s, c.path_start_x_m, p_WSurface.z());
    ArmController* const arms[] = {&arm};
    clock.ticks_per_window = settle_ticks + move_ticks;
    clock.ticks = c.cycles * clock.ticks_per_window;

    TaskResult result;
    result.plant = Plant::kBullet;
    const EpisodeStats stats = run_episode(clock, worlds, arms, PeerChannelParams{},
                                           PeerTopology::none(1), hooks, context);
    result.take(stats);
    result.cycles = hooks.cycles(stats.windows);
    result.metrics_from_last_cycle();
    if (result.status.is_ok()) {
      result.status = check_goals(
          result.metrics, {{"force_rms_n", c.goal_force_rms_n, "goal.force_rms_n"},
                           {"contact_lost_s", c.goal_contact_lost_s, "goal.contact_lost_s"}});
    }
    return result;
  }

 private:
  static std::vector<ArmSpec> arm_specs() { return {{"lwr", "arm", "wrist"}}; }

  // The wrist's reading (pressing, along -z) with the roller welded under the pad and held
  // still at the start, in the air, for 0.3 s: the tare taken off every reading.
  static double wrist_tare_n(const SurfaceFollowConfig& c, const Eigen::Isometry3d& X_WStart,
                             const Eigen::VectorXd& q0, const Eigen::Vector3d& p_WRoller,
                             AssetCache& assets) {
    BulletArmsWorld world(
        build_scene(scene_spec(c, Eigen::Vector3d::Zero(), p_WRoller, true, false), assets),
        arm_specs());
    world.set_robot_configuration(0, q0);
    weld_roller(world);
    ArmCommand command;
    command.X_WT = X_WStart;
    c.impedance.apply(command);
    ArmObservation o;
    const auto steps = static_cast<int>(std::lround(0.3 / c.world.physics_dt_s));
    for (int i = 0; i < steps; ++i) {
      if (i % 10 == 0) {
        world.observe(0, o);
        world.command(0, command);
      }
      world.step();
    }
    world.observe(0, o);
    return -o.F_env_W[2];
  }

  static void weld_roller(BulletArmsWorld& world) {
    Scene& scene = world.scene();
    const MultiBodyHandle lwr = scene.robot("lwr");
    scene.world().make_grasp(lwr, scene.world().multibody(lwr).link_index("lwr_pad"),
                             scene.body("roller"));
  }

  static SceneSpec scene_spec(const SurfaceFollowConfig& c, const Eigen::Vector3d& p_WSurface,
                              const Eigen::Vector3d& p_WRoller, bool with_roller,
                              bool with_surface) {
    SceneSpec spec;
    spec.world.step_s = c.world.physics_dt_s;
    spec.world.solver_iterations = c.world.solver_iterations;
    spec.robots.push_back({"lwr", "robots/lwr/lwr.urdf", Eigen::Isometry3d::Identity(), true, {}});
    spec.sensors.push_back({"wrist", "lwr", "lwr_pad"});
    if (!with_roller) return spec;
    BodySpec roller;
    roller.name = "roller";
    roller.shape = BodyShape::kSphere;
    roller.radius_m = c.roller_radius_m;
    roller.mass_kg = c.roller_mass_kg;
    roller.X_WB.translation() = p_WRoller;
    roller.material.friction = 1.0;  // friction coefficients multiply: the surface's is the pair's
    spec.bodies.push_back(roller);
    if (!with_surface) return spec;
    BodySpec surface;
    surface.name = "surface";
    surface.shape = BodyShape::kMesh;
    surface.mesh_data = surface_mesh(c);
    surface.mass_kg = 0.0;
    surface.X_WB.translation() = p_WSurface;
    surface.material.friction = c.friction;
    surface.material.contact_stiffness_n_per_m = c.surface_stiffness;
    surface.material.contact_damping_n_s_per_m = c.surface_damping;
    spec.bodies.push_back(surface);
    return spec;
  }
};

}  // namespace

std::unique_ptr<Task> make_surface_follow_task() { return std::make_unique<SurfaceFollowTask>(); }

}  // namespace tandem
