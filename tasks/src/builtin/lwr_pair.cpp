// `lwr-pair`: the example Bullet task of tasks/README.md. Two KUKA LWRs, the second one's base
// turned 90 degrees, each lift their TCP along their own discrete DMP. The demonstrations end at
// heights `demo.height_offset_m` apart; the `coupled` controllers pull their hands level through
// a virtual spring between the two TCP heights (P2 eq 10), each arm reading the other's height
// only from the peer channel. `uncoupled` ignores the peer.
#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/primitives/coupling.hpp"
#include "tandem/primitives/discrete_dmp.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/tasks/assets.hpp"
#include "tandem/tasks/bullet_arms.hpp"
#include "tandem/tasks/param_binding.hpp"
#include "tandem/tasks/schema_pieces.hpp"
#include "tandem/tasks/task.hpp"

namespace tandem {

namespace {

enum class Coupling { kCoupled, kUncoupled };

const ChoiceTable<Coupling> kControllers{{"coupled", Coupling::kCoupled},
                                         {"uncoupled", Coupling::kUncoupled}};

struct LwrPairConfig {
  WorldConfig world;
  RobotPlacement left;
  RobotPlacement right;
  double duration_s = 0.0;
  double tau_s = 0.0;
  int kernels = 0;
  double reach_m = 0.0;
  double lift_m = 0.0;
  double height_offset_m = 0.0;
  double spring_n_per_m = 0.0;
  double coupling_gain_m_per_n = 0.0;
  bool predict_peer = true;
  ImpedanceConfig impedance;
  PeerChannelParams channel;
  double goal_height_gap_m = 0.0;
  double goal_position_error_m = 0.0;
};

ParamBinding<LwrPairConfig> make_binding() {
  using C = LwrPairConfig;
  const auto positive = ParamRange::positive();
  ParamBinding<C> b;
  b.include(&C::world, world_binding(WorldConfig{1e-3, 10, 500.0}, true));
  // The right robot stands turned 90 degrees: the same joint angles reach in another direction.
  b.include(&C::left, robot_binding("left", {"robots/lwr/lwr.urdf", 0.0, 0.45, 0.0, 0.0, 0.5}));
  b.include(&C::right, robot_binding("right", {"robots/lwr/lwr.urdf", 0.0, -0.45, 0.0, 90.0, 0.5}));
  b.real("duration_s", &C::duration_s, 3.5, {0.0, 600.0, true, false}, "s", "simulated time");
  b.real("dmp.tau_s", &C::tau_s, 2.0, {0.0, 60.0, true, false}, "s",
         "duration of the demonstrations and of the DMPs");
  b.integer("dmp.kernels", &C::kernels, 15, ParamRange::closed(2, 200),
            "Gaussian kernels per DMP DOF");
  b.real("demo.reach_m", &C::reach_m, 0.15, ParamRange::closed(-0.3, 0.3), "m",
         "both demonstrations move their TCP this far along x of W");
  b.real("demo.lift_m", &C::lift_m, 0.10, ParamRange::closed(-0.3, 0.3), "m",
         "the first arm's demonstration lifts its TCP this much");
  b.real("demo.height_offset_m", &C::height_offset_m, 0.06, ParamRange::closed(-0.2, 0.2), "m",
         "the second arm's demonstration ends this much higher than the first's");
  b.real("spring.stiffness_n_per_m", &C::spring_n_per_m, 1000.0, positive, "N/m",
         "virtual spring between the two TCP heights, k of P2 eq 10 (rest distance 0)");
  b.real("coupling.gain_m_per_n", &C::coupling_gain_m_per_n, 0.06, ParamRange::closed(0.0, 10.0),
         "m/N", "velocity coupling C = gain F_spring on the height DOF of each DMP (P2 eq 7)");
  b.flag("coupling.predict", &C::predict_peer, true,
         "extrapolate the peer's height over the message's age with the velocity it sent");
  b.include(&C::impedance, impedance_binding("impedance", {1000.0, 1000.0, 100.0, 60.0, 6.0}));
  b.include(&C::channel, channel_binding());
  b.real("goal.height_gap_m", &C::goal_height_gap_m, 0.01, positive, "m",
         "goal: the TCP heights at the end differ by at most this");
  b.real("goal.position_error_m", &C::goal_position_error_m, 0.02, positive, "m",
         "goal: each TCP ends within this distance of its demonstration's end in x and y");
  return b;
}

// One arm's controller: a 3-DOF discrete DMP of its TCP position in W at a fixed orientation,
// under Cartesian impedance. Coupled, the height DOF gets C = gain k (0 - (z - z_peer)) with
// z_peer from the last message of the peer (P2 eq 7 with eq 10).
class LiftController final : public ArmController {
 public:
  LiftController(const LwrPairConfig& c, Coupling coupling, DiscreteDmp dmp,
                 const Eigen::Matrix3d& R_WT, double dt_s)
      : c_(c),
        coupled_(coupling == Coupling::kCoupled),
        dt_s_(dt_s),
        dmp_(std::move(dmp)),
        state_(dmp_.initial_state()),
        workspace_(dmp_.make_workspace()),
        velocity_coupling_(Eigen::VectorXd::Zero(3)),
        no_acceleration_coupling_(Eigen::VectorXd::Zero(3)),
        velocity_(Eigen::VectorXd::Zero(3)),
        R_WT_(R_WT) {
    spring_.stiffness_n_per_m = c.spring_n_per_m;
    spring_.rest_distance_m = 0.0;
  }

  void step(const ArmObservation& o, const PeerMessage* peer, ArmCommand& command) override {
    tcp_W_ = o.X_WTcp.translation();
    spring_force_n_ = 0.0;
    if (coupled_ && peer != nullptr) {
      // The message is latency old: with prediction, the peer's height now is extrapolated
      // with the velocity it sent.
      const double age_s = c_.predict_peer ? o.time_s - peer->sent_time_s : 0.0;
      const double peer_z_m = peer->p_WC_W.z() + age_s * peer->v_WC_W.z();
      spring_force_n_ = peer_spring_force_n(spring_, tcp_W_.z(), peer_z_m);
      if (peer->sequence != last_sequence_) {
        last_sequence_ = peer->sequence;
        ++messages_;
      }
    }
    velocity_coupling_[2] = c_.coupling_gain_m_per_n * spring_force_n_;
    dmp_.step(state_, dt_s_, workspace_, velocity_coupling_, no_acceleration_coupling_);
    velocity_ = (state_.z + velocity_coupling_) / dmp_.tau_s();
    command.mode = CommandMode::kImpedance;
    command.X_WT.linear() = R_WT_;
    command.X_WT.translation() = state_.y;
    command.V_WT_W.setZero();
    command.V_WT_W.head<3>() = velocity_;
    c_.impedance.apply(command);
  }

  const Eigen::Vector3d& tcp_W() const { return tcp_W_; }
  Eigen::Vector3d desired_W() const { return state_.y; }
  const Eigen::VectorXd& goal() const { return dmp_.goal(); }
  double spring_force_n() const { return spring_force_n_; }
  std::int64_t messages() const { return messages_; }

 private:
  const LwrPairConfig& c_;
  bool coupled_;
  double dt_s_;
  DiscreteDmp dmp_;
  DiscreteDmpState state_;
  DiscreteDmpWorkspace workspace_;
  Eigen::VectorXd velocity_coupling_;
  Eigen::VectorXd no_acceleration_coupling_;
  Eigen::VectorXd velocity_;
  Eigen::Matrix3d R_WT_;
  VirtualSpringParams spring_;
  Eigen::Vector3d tcp_W_ = Eigen::Vector3d::Zero();
  double spring_force_n_ = 0.0;
  std::int64_t last_sequence_ = -1;
  std::int64_t messages_ = 0;
};

// Trace columns of both arms; the metrics are taken from the last tick.
class LwrPairHooks final : public EpisodeHooks {
 public:
  LwrPairHooks(TraceRecorder& trace, const LiftController& left, const LiftController& right)
      : trace_(trace), arm_{&left, &right} {
    const char* names[2] = {"left", "right"};
    for (int a = 0; a < 2; ++a) {
      const std::string p = names[a];
      col_[a][0] = trace.add_column(p + "_tcp_x_m");
      col_[a][1] = trace.add_column(p + "_tcp_y_m");
      col_[a][2] = trace.add_column(p + "_tcp_z_m");
      col_[a][3] = trace.add_column(p + "_desired_z_m");
      col_[a][4] = trace.add_column(p + "_spring_force_n");
    }
    col_gap_ = trace.add_column("height_gap_m");
  }

  Status after_tick(const ArmObservation& /*first_arm*/, bool recording) override {
    if (recording) {
      for (int a = 0; a < 2; ++a) {
        const LiftController& arm = *arm_[a];
        trace_.set(col_[a][0], arm.tcp_W().x());
        trace_.set(col_[a][1], arm.tcp_W().y());
        trace_.set(col_[a][2], arm.tcp_W().z());
        trace_.set(col_[a][3], arm.desired_W().z());
        trace_.set(col_[a][4], arm.spring_force_n());
      }
      trace_.set(col_gap_, arm_[1]->tcp_W().z() - arm_[0]->tcp_W().z());
    }
    for (int a = 0; a < 2; ++a) {
      peak_spring_n_ = std::max(peak_spring_n_, std::abs(arm_[a]->spring_force_n()));
    }
    return Status::ok();
  }

  void fill(MetricSet& m) const {
    double position_error_m = 0.0;
    for (int a = 0; a < 2; ++a) {
      const LiftController& arm = *arm_[a];
      const Eigen::Vector2d miss = arm.tcp_W().head<2>() - arm.goal().head<2>();
      position_error_m = std::max(position_error_m, miss.norm());
    }
    m.set("height_gap_m", std::abs(arm_[1]->tcp_W().z() - arm_[0]->tcp_W().z()));
    m.set("position_error_m", position_error_m);
    m.set("demo_height_gap_m", std::abs(arm_[1]->goal()[2] - arm_[0]->goal()[2]));
    m.set("peak_spring_force_n", peak_spring_n_);
    m.set("peer_messages", static_cast<double>(arm_[0]->messages() + arm_[1]->messages()));
  }

 private:
  TraceRecorder& trace_;
  const LiftController* arm_[2];
  int col_[2][5];
  int col_gap_;
  double peak_spring_n_ = 0.0;
};

// A minimum-jerk demonstration from p0 to p1 over tau_s, sampled every dt_s.
Eigen::MatrixXd minimum_jerk(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double tau_s,
                             double dt_s) {
  const int samples = static_cast<int>(std::lround(tau_s / dt_s)) + 1;
  Eigen::MatrixXd demo(samples, 3);
  for (int i = 0; i < samples; ++i) {
    const double s = static_cast<double>(i) / (samples - 1);
    const double blend = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
    demo.row(i) = (p0 + blend * (p1 - p0)).transpose();
  }
  return demo;
}

class LwrPairTask final : public BoundTask<LwrPairConfig> {
 public:
  LwrPairTask()
      : BoundTask(
            "lwr-pair",
            "Two KUKA LWRs in Bullet lift their hands level, each under its own DMP, coupled by a "
            "virtual spring through the peer channel (P2 eq 10)",
            choice_names(kControllers), make_binding()) {}

  TaskResult run_config(const LwrPairConfig& c, std::string_view controller,
                        TaskContext& context) const override {
    EpisodeClock clock = c.world.clock();
    clock.ticks = clock.ticks_in(c.duration_s);
    const double dt_s = clock.control_dt_s();
    if (c.tau_s < 4.0 * dt_s) {
      throw InputError("'dmp.tau_s' must span at least 4 control ticks, got " +
                       format_double(c.tau_s) + " s at " + format_double(c.world.control_rate_hz) +
                       " Hz");
    }
    const Coupling coupling = choice_value(kControllers, controller);

    SceneSpec spec;
    spec.world.step_s = c.world.physics_dt_s;
    spec.world.solver_iterations = c.world.solver_iterations;
    const char* names[2] = {"left", "right"};
    spec.robots.push_back(c.left.spec("left"));
    spec.robots.push_back(c.right.spec("right"));
    for (const char* name : names) {
      spec.sensors.push_back({std::string(name) + "_wrist", name, "lwr_pad"});
    }
    std::vector<ArmSpec> arm_specs;
    for (const char* name : names) {
      arm_specs.push_back({name, "arm", std::string(name) + "_wrist"});
    }
    BulletArmsWorld world(build_scene(spec, *context.assets), arm_specs);

    Eigen::VectorXd q0(7);
    q0 << 0.0, 0.5, 0.0, -1.4, 0.0, 1.2, 0.0;
    std::vector<std::unique_ptr<LiftController>> arms;
    DiscreteDmpParams dmp_params;
    dmp_params.kernels = c.kernels;
    dmp_params.amplitude_scaling = false;
    for (int a = 0; a < 2; ++a) {
      world.set_robot_configuration(a, q0);
      const Eigen::Isometry3d X_WTcp0 = world.tcp_pose(a);
      const Eigen::Vector3d p0 = X_WTcp0.translation();
      const Eigen::Vector3d p1 =
          p0 + Eigen::Vector3d(c.reach_m, 0.0, c.lift_m + (a == 1 ? c.height_offset_m : 0.0));
      DiscreteDmpFit fit = fit_discrete_dmp(dmp_params, minimum_jerk(p0, p1, c.tau_s, dt_s), dt_s);
      arms.push_back(std::make_unique<LiftController>(c, coupling, std::move(fit.dmp),
                                                      X_WTcp0.linear(), dt_s));
    }
    LwrPairHooks hooks(context.trace, *arms[0], *arms[1]);
    ArmController* const controllers[] = {arms[0].get(), arms[1].get()};

    TaskResult result;
    result.plant = Plant::kBullet;
    result.take(
        run_episode(clock, world, controllers, c.channel, PeerTopology::pair(), hooks, context));
    hooks.fill(result.metrics);
    if (result.status.is_ok()) {
      result.status = check_goals(
          result.metrics, {{"position_error_m", c.goal_position_error_m, "goal.position_error_m"},
                           {"height_gap_m", c.goal_height_gap_m, "goal.height_gap_m"}});
    }
    return result;
  }
};

}  // namespace

std::unique_ptr<Task> make_lwr_pair_task() { return std::make_unique<LwrPairTask>(); }

}  // namespace tandem
