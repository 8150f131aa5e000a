// `box-carry`: ARMAR-III (fixed platform) carries a box with both hands (report 2.1, Fig 2.2).
// Each arm has its own controller and its own discrete DMP of the hand position, fitted from its
// own demonstration: reach to the box's side, close in, lift, carry, set down. The second arm's
// demonstration lifts `demo.height_offset_m` higher, so uncoupled the box hangs tilted at the end
// of the carry. The arms couple through a virtual spring between the two hand heights (P2 eq 10),
// each arm reading the other's height only from the peer channel; `ilc` also learns the coupling
// term over epochs as a feed-forward on the phase (P3 eq 10: current-iteration ILC whose
// feedback is the spring term). The world is rebuilt every epoch; what was learned stays in the
// controllers. The task's hooks weld the box to both hands once they are at its sides and
// release it after it is set down. All epochs run in one episode loop, an epoch a window, each in
// its own world built before the loop.
//
// Metrics per epoch (`cycles`; the run's metrics are the last epoch's): `tilt_deg`, the angle
// between the box's z axis and W's z at the end of the hold after the carry (the box lifted and
// carried, Fig 2.2's "final position"), `max_tilt_deg` over lift, carry and hold, `height_diff_m`
// between the TCPs then, `internal_force_n`, the mean over lift, carry and hold of the squeeze
// along the hand-to-hand axis from the two wrist readings (positive: pressing the box),
// `box_target_error_m` and `box_dropped` (the box ends below the table top or further than
// `goal.target_m` from its target), `grasped`. Run-level: `epochs_to_converge` (first epoch with
// `tilt_deg` <= `goal.tilt_deg`, or epochs + 1) and `box_dropped_any_epoch`.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/primitives/coupling.hpp"
#include "tandem/primitives/discrete_dmp.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/primitives/ilc.hpp"
#include "tandem/tasks/assets.hpp"
#include "tandem/tasks/bullet_arms.hpp"
#include "tandem/tasks/param_binding.hpp"
#include "tandem/tasks/schema_pieces.hpp"
#include "tandem/tasks/task.hpp"

namespace tandem {

namespace {

enum class BoxController { kUncoupled, kFeedback, kIlc };

const ChoiceTable<BoxController> kControllers{{"ilc", BoxController::kIlc},
                                              {"fb", BoxController::kFeedback},
                                              {"uncoupled", BoxController::kUncoupled}};

struct BoxCarryConfig {
  WorldConfig world;
  int epochs = 0;
  double box_width_m = 0.0;
  double box_depth_m = 0.0;
  double box_height_m = 0.0;
  double box_mass_kg = 0.0;
  double box_forward_m = 0.0;
  double box_down_m = 0.0;
  double box_side_m = 0.0;
  double gap_m = 0.0;
  double box_friction = 0.0;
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
  double carry_x_m = 0.0;
  double carry_y_m = 0.0;
  int kernels = 0;
  double spring_n_per_m = 0.0;
  double coupling_gain_m_per_n = 0.0;
  bool predict_peer = true;
  int ilc_samples = 0;
  double ilc_q = 0.0;
  double ilc_learning_gain = 0.0;
  int ilc_delay = 0;
  ImpedanceConfig impedance;
  PeerChannelParams channel;
  double grasp_tolerance_m = 0.0;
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
  b.real("box.width_m", &C::box_width_m, 0.30, ParamRange::closed(0.1, 0.6), "m",
         "box size between the hands (along y of W)");
  b.real("box.depth_m", &C::box_depth_m, 0.20, ParamRange::closed(0.05, 0.5), "m",
         "box size along x of W");
  b.real("box.height_m", &C::box_height_m, 0.15, ParamRange::closed(0.05, 0.5), "m",
         "box size along z of W");
  b.real("box.mass_kg", &C::box_mass_kg, 2.0, {0.0, 20.0, true, true}, "kg", "box mass");
  b.real("box.forward_m", &C::box_forward_m, 0.10, ParamRange::closed(-0.3, 0.6), "m",
         "box centre ahead (x of W) of the midpoint of the hands' start positions");
  b.real("box.side_m", &C::box_side_m, -0.1, ParamRange::closed(-0.4, 0.4), "m",
         "box centre this far along y of W from the midpoint of the hands' start positions");
  b.real("box.down_m", &C::box_down_m, 0.0, ParamRange::closed(-0.3, 0.4), "m",
         "box centre below the midpoint of the hands' start positions");
  b.real("box.friction", &C::box_friction, 0.6, ParamRange::closed(0.0, 2.0), "",
         "friction of the box and the table");
  b.real("phase.reach_s", &C::reach_s, 1.2, seconds, "s",
         "demonstration: hands from their start to beside the box, `grasp.clearance_m` out");
  b.real("phase.close_s", &C::close_s, 0.6, seconds, "s",
         "demonstration: hands close in on the box's sides");
  b.real("phase.hold_s", &C::hold_s, 0.3, seconds, "s",
         "demonstration: hands still at the box's sides (the grasp is made then)");
  b.real("phase.lift_s", &C::lift_s, 1.0, seconds, "s", "demonstration: lift");
  b.real("phase.carry_s", &C::carry_s, 1.4, seconds, "s",
         "demonstration: carry, then held still as long as `phase.hold_s`");
  b.real("phase.lower_s", &C::lower_s, 1.0, seconds, "s", "demonstration: set the box down");
  b.real("phase.rest_s", &C::rest_s, 0.4, seconds, "s",
         "after the demonstration: the box is released and rests on the table");
  b.real("grasp.clearance_m", &C::clearance_m, 0.04, ParamRange::closed(0.0, 0.2), "m",
         "hands approach this far outside the box's sides before closing in");
  b.real("grasp.gap_m", &C::gap_m, 0.002, ParamRange::closed(-0.02, 0.05), "m",
         "the hands' faces stop this far from the box's sides (negative: they press in)");
  b.real("grasp.tolerance_m", &C::grasp_tolerance_m, 0.03, positive, "m",
         "a hand is at the box when its TCP is this close to its grasp point");
  b.real("demo.lift_m", &C::lift_m, 0.05, ParamRange::closed(0.0, 0.4), "m",
         "the first (right) arm's demonstration lifts the box this much");
  b.real("demo.height_offset_m", &C::height_offset_m, 0.12, ParamRange::closed(-0.2, 0.2), "m",
         "the second (left) arm's demonstration lifts this much higher (back to level when it "
         "sets the box down)");
  b.real("carry.x_m", &C::carry_x_m, 0.0, ParamRange::closed(-0.6, 0.6), "m", "carry along x of W");
  b.real("carry.y_m", &C::carry_y_m, 0.2, ParamRange::closed(-0.6, 0.6), "m",
         "carry along y of W (sideways)");
  b.integer("dmp.kernels", &C::kernels, 60, ParamRange::closed(2, 400),
            "Gaussian kernels per DMP DOF");
  b.real("spring.stiffness_n_per_m", &C::spring_n_per_m, 1000.0, positive, "N/m",
         "virtual spring between the two hand heights, k of P2 eq 10 (rest distance 0)");
  b.real("coupling.gain_m_per_n", &C::coupling_gain_m_per_n, 0.01, ParamRange::closed(0.0, 10.0),
         "m/N", "velocity coupling C = gain F_spring on the height DOF of each DMP (P2 eq 7)");
  b.flag("coupling.predict", &C::predict_peer, true,
         "extrapolate the peer's height over the message's age with the velocity it sent");
  b.integer("ilc.samples", &C::ilc_samples, 200, ParamRange::closed(2, 100000),
            "ILC grid points over the episode (P3 eq 9-10)");
  b.real("ilc.q", &C::ilc_q, 0.99, {0.0, 1.0, true, true}, "", "ILC robustness filter Q");
  b.real("ilc.learning_gain_m_per_n", &C::ilc_learning_gain, 0.01, ParamRange::closed(0.0, 10.0),
         "m/N", "ILC learning gain L on the spring force (P3 eq 9)");
  b.integer("ilc.delay_samples", &C::ilc_delay, 1, ParamRange::closed(0, 100),
            "ILC lead d in grid points of the error used for learning");
  b.include(&C::impedance, impedance_binding("impedance", {1000.0, 1000.0, 100.0, 80.0, 2.0}));
  b.include(&C::channel, channel_binding());
  b.real("goal.tilt_deg", &C::goal_tilt_deg, 1.0, positive, "deg",
         "goal: the box's tilt at the end of the carry, last epoch, is at most this");
  b.real("goal.target_m", &C::goal_target_m, 0.10, positive, "m",
         "the box counts as dropped when it ends further than this from its target (or below "
         "the table top)");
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

// One arm's demonstration, sampled every dt_s from 0 to lowered_s: minimum-jerk segments
// start -> pre-grasp -> grasp -> (hold) -> lifted -> carried -> (hold) -> set down.
Eigen::MatrixXd demonstration(const BoxCarryConfig& c, const Timeline& tl,
                              const Eigen::Vector3d& start, const Eigen::Vector3d& grasp,
                              const Eigen::Vector3d& outward, double extra_lift_m, double dt_s) {
  struct Via {
    double t_s;
    Eigen::Vector3d p;
  };
  const Eigen::Vector3d lifted = grasp + Eigen::Vector3d(0.0, 0.0, c.lift_m + extra_lift_m);
  const Eigen::Vector3d carried = lifted + Eigen::Vector3d(c.carry_x_m, c.carry_y_m, 0.0);
  const Eigen::Vector3d set_down = grasp + Eigen::Vector3d(c.carry_x_m, c.carry_y_m, 0.0);
  const Via via[] = {{0.0, start},
                     {c.reach_s, grasp + c.clearance_m * outward},
                     {tl.closed_s, grasp},
                     {tl.lift_at_s, grasp},
                     {tl.lift_at_s + c.lift_s, lifted},
                     {tl.carried_s, carried},
                     {tl.settled_s, carried},
                     {tl.lowered_s, set_down}};
  const int samples = static_cast<int>(std::lround(tl.lowered_s / dt_s)) + 1;
  Eigen::MatrixXd demo(samples, 3);
  std::size_t segment = 1;
  for (int i = 0; i < samples; ++i) {
    const double t = std::min(i * dt_s, tl.lowered_s);
    while (segment + 1 < std::size(via) && t > via[segment].t_s) ++segment;
    const Via& a = via[segment - 1];
    const Via& b = via[segment];
    const double span = b.t_s - a.t_s;
    const double blend = span > 0.0 ? minimum_jerk_blend((t - a.t_s) / span) : 1.0;
    demo.row(i) = (a.p + blend * (b.p - a.p)).transpose();
  }
  return demo;
}

// One arm's controller: a 3-DOF discrete DMP of its TCP position in W at the start orientation,
// under Cartesian impedance. Coupled, the height DOF gets C = gain k (z_peer - z) from the spring
// of P2 eq 10 with z_peer from the peer's last message; `ilc` adds the feed-forward it learned
// on the episode's phase (Ilc with the spring term as its current-iteration feedback, P3 eq 10).
class CarryController final : public ArmController {
 public:
  CarryController(const BoxCarryConfig& c, BoxController kind, DiscreteDmp dmp,
                  const Eigen::Matrix3d& R_WT, double dt_s)
      : c_(c),
        kind_(kind),
        dt_s_(dt_s),
        dmp_(std::move(dmp)),
        state_(dmp_.initial_state()),
        workspace_(dmp_.make_workspace()),
        velocity_coupling_(Eigen::VectorXd::Zero(3)),
        no_acceleration_coupling_(Eigen::VectorXd::Zero(3)),
        error_(Eigen::VectorXd::Zero(1)),
        ilc_command_(Eigen::VectorXd::Zero(1)),
        R_WT_(R_WT),
        ilc_(1, ilc_params(c)) {
    spring_.stiffness_n_per_m = c.spring_n_per_m;
    spring_.rest_distance_m = 0.0;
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

  // A new epoch: the DMP from its start; the learned feed-forward stays.
  void begin_epoch() {
    state_.y = dmp_.start();
    state_.z.setZero();
    state_.x = 1.0;
    spring_force_n_ = 0.0;
    coupling_ = 0.0;
  }
  // The epoch ended: ILC learns from it.
  void end_epoch() {
    if (kind_ == BoxController::kIlc) ilc_.finish_trial();
  }

  void step(const ArmObservation& o, const PeerMessage* peer, ArmCommand& command) override {
    tcp_W_ = o.X_WTcp.translation();
    F_env_W_ = o.F_env_W.head<3>();
    spring_force_n_ = 0.0;
    const bool coupled = kind_ != BoxController::kUncoupled;
    // A message sent before this epoch began comes from the previous epoch's world.
    const double epoch_start_s = o.time_s - static_cast<double>(o.window_tick) * dt_s_;
    if (coupled && peer != nullptr && peer->sent_time_s >= epoch_start_s - 1e-9) {
      // The message is latency old: with prediction, the peer's height now is extrapolated
      // with the velocity it sent.
      const double age_s = c_.predict_peer ? o.time_s - peer->sent_time_s : 0.0;
      const double peer_z_m = peer->p_WC_W.z() + age_s * peer->v_WC_W.z();
      spring_force_n_ = peer_spring_force_n(spring_, tcp_W_.z(), peer_z_m);
    }
    // The spring's force is the error of the coupling (its desired value is 0).
    coupling_ = 0.0;
    if (kind_ == BoxController::kIlc) {
      // u = gain e + s(phase) with e the spring force: the feedback of `fb` plus what was
      // learned, s_l = Q (u_l + L e_l) (P3 eq 10).
      error_[0] = spring_force_n_;
      ilc_.step(o.window_phase, error_, ilc_command_);
      coupling_ = ilc_command_[0];
    } else if (coupled) {
      coupling_ = c_.coupling_gain_m_per_n * spring_force_n_;
    }
    velocity_coupling_[2] = coupling_;
    dmp_.step(state_, dt_s_, workspace_, velocity_coupling_, no_acceleration_coupling_);
    command.mode = CommandMode::kImpedance;
    command.X_WT.linear() = R_WT_;
    command.X_WT.translation() = state_.y;
    command.V_WT_W.setZero();
    command.V_WT_W.head<3>() = (state_.z + velocity_coupling_) / dmp_.tau_s();
    c_.impedance.apply(command);
  }

  const Eigen::Vector3d& tcp_W() const { return tcp_W_; }
  const Eigen::Vector3d& F_env_W() const { return F_env_W_; }
  Eigen::Vector3d desired_W() const { return state_.y; }
  double spring_force_n() const { return spring_force_n_; }
  double coupling() const { return coupling_; }

 private:
  const BoxCarryConfig& c_;
  BoxController kind_;
  double dt_s_;
  DiscreteDmp dmp_;
  DiscreteDmpState state_;
  DiscreteDmpWorkspace workspace_;
  Eigen::VectorXd velocity_coupling_;
  Eigen::VectorXd no_acceleration_coupling_;
  Eigen::VectorXd error_;
  Eigen::VectorXd ilc_command_;
  Eigen::Matrix3d R_WT_;
  Ilc ilc_;
  VirtualSpringParams spring_;
  Eigen::Vector3d tcp_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d F_env_W_ = Eigen::Vector3d::Zero();
  double spring_force_n_ = 0.0;
  double coupling_ = 0.0;
};

double tilt_deg(const Eigen::Isometry3d& X_WBox) {
  const double cosine = std::clamp(X_WBox.linear()(2, 2), -1.0, 1.0);
  return std::acos(cosine) * 180.0 / std::numbers::pi;
}

// The worlds of all epochs, built before the loop (so that nothing allocates in it), stepped one
// after the other: epoch e runs in a fresh world e.
class EpochWorlds final : public EpisodeWorld {
 public:
  // Each world's two hand grasps of the box are prepared here, before the loop, so that grasping
  // and releasing during the run allocate nothing.
  explicit EpochWorlds(std::vector<std::unique_ptr<BulletArmsWorld>> worlds)
      : worlds_(std::move(worlds)) {
    for (const auto& epoch_world : worlds_) {
      World& w = epoch_world->scene().world();
      const MultiBodyHandle robot = epoch_world->scene().robot("armar");
      const BodyHandle box = epoch_world->scene().body("box");
      const MultiBody& mb = w.multibody(robot);
      grasps_.push_back({w.prepare_grasp(robot, mb.link_index("right_hand"), box),
                         w.prepare_grasp(robot, mb.link_index("left_hand"), box)});
    }
  }
  Plant plant() const override { return Plant::kBullet; }
  int arms() const override { return current().arms(); }
  void observe(int arm, ArmObservation& observation) override {
    current().observe(arm, observation);
  }
  void command(int arm, const ArmCommand& command) override { current().command(arm, command); }
  void step() override { current().step(); }
  const Status& status() const override { return current().status(); }
  // The first epoch's world: a recording shows the first epoch.
  const World* bullet_world() const override { return worlds_.front()->bullet_world(); }

  BulletArmsWorld& current() { return *worlds_[static_cast<std::size_t>(epoch_)]; }
  const BulletArmsWorld& current() const { return *worlds_[static_cast<std::size_t>(epoch_)]; }
  int epoch() const { return epoch_; }
  int epochs() const { return static_cast<int>(worlds_.size()); }
  // The current world's prepared grasp of hand `arm` (0 right, 1 left).
  GraspHandle grasp(int arm) const {
    return grasps_[static_cast<std::size_t>(epoch_)][static_cast<std::size_t>(arm)];
  }
  // Moves on to the next epoch's world; false after the last.
  bool next() {
    if (epoch_ + 1 >= epochs()) return false;
    ++epoch_;
    return true;
  }

 private:
  std::vector<std::unique_ptr<BulletArmsWorld>> worlds_;
  std::vector<std::array<GraspHandle, 2>> grasps_;
  int epoch_ = 0;
};

// One epoch's grasp, trace and metrics. The grasp is made at the first tick after the hands
// closed in on the box at which both TCPs are within tolerance of their grasp points, and
// released when the box is set down.
class BoxCarryHooks final : public EpisodeHooks {
 public:
  BoxCarryHooks(TraceRecorder& trace, const BoxCarryConfig& c, double dt_s, EpochWorlds& worlds,
                CarryController& right, CarryController& left, const Eigen::Vector3d& grasp_right,
                const Eigen::Vector3d& grasp_left, const Eigen::Vector3d& target,
                double table_top_z_m)
      : trace_(trace),
        c_(c),
        timeline_(c),
        dt_s_(dt_s),
        worlds_(worlds),
        arm_{&right, &left},
        grasp_point_{grasp_right, grasp_left},
        target_(target),
        table_top_z_m_(table_top_z_m),
        cycles_(worlds.epochs(), {"tilt_deg", "max_tilt_deg", "height_diff_m", "internal_force_n",
                                  "box_target_error_m", "box_dropped", "grasped"}) {
    const char* names[2] = {"right", "left"};
    for (int a = 0; a < 2; ++a) {
      const std::string p = names[a];
      col_[a][0] = trace.add_column(p + "_tcp_x_m");
      col_[a][1] = trace.add_column(p + "_tcp_y_m");
      col_[a][2] = trace.add_column(p + "_tcp_z_m");
      col_[a][3] = trace.add_column(p + "_desired_x_m");
      col_[a][4] = trace.add_column(p + "_desired_y_m");
      col_[a][5] = trace.add_column(p + "_desired_z_m");
      col_[a][6] = trace.add_column(p + "_spring_force_n");
      col_[a][7] = trace.add_column(p + "_coupling_m");
    }
    col_epoch_ = trace.add_column("epoch");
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
    grasps_[0] = worlds_.grasp(0);
    grasps_[1] = worlds_.grasp(1);
    held_ = false;
    released_ = false;
    max_tilt_deg_ = 0.0;
    squeeze_.clear();
    tilt_at_settled_ = std::numeric_limits<double>::quiet_NaN();
    height_diff_at_settled_ = std::numeric_limits<double>::quiet_NaN();
    robot_ = world_->scene().robot("armar");
    box_ = world_->scene().body("box");
    const MultiBody& mb = world_->scene().world().multibody(robot_);
    hand_link_[0] = mb.link_index("right_hand");
    hand_link_[1] = mb.link_index("left_hand");
  }

  Status after_tick(const ArmObservation& first_arm, bool recording) override {
    World& w = world_->scene().world();
    const double t = static_cast<double>(first_arm.window_tick) * dt_s_;
    if (!held_ && !released_ && t >= timeline_.closed_s && t < timeline_.lift_at_s + c_.lift_s) {
      bool at_box = true;
      for (int a = 0; a < 2; ++a) {
        at_box = at_box && (arm_[a]->tcp_W() - grasp_point_[a]).norm() <= c_.grasp_tolerance_m;
      }
      if (at_box) {
        for (int a = 0; a < 2; ++a) w.engage(grasps_[a]);
        held_ = true;
      }
    }
    if (held_ && t >= timeline_.lowered_s) {
      for (int a = 0; a < 2; ++a) w.release(grasps_[a]);
      held_ = false;
      released_ = true;
    }
    const Eigen::Isometry3d X_WBox = w.body_pose(box_);
    const double tilt = tilt_deg(X_WBox);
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
        trace_.set(col_[a][6], arm.spring_force_n());
        trace_.set(col_[a][7], arm.coupling());
      }
      trace_.set(col_epoch_, epoch_);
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
  // This epoch's metrics: the box's centre should end at target_.
  void fill(MetricSet& m) {
    const Eigen::Vector3d& target = target_;
    const double table_top_z_m = table_top_z_m_;
    World& w = world_->scene().world();
    for (int a = 0; a < 2; ++a) {
      if (held_) w.release(grasps_[a]);
    }
    held_ = false;
    const Eigen::Isometry3d X_WBox = w.body_pose(box_);
    const double miss_m = (X_WBox.translation() - target).norm();
    const double bottom_z_m = X_WBox.translation().z() - 0.5 * c_.box_height_m;
    const bool dropped = miss_m > c_.goal_target_m || bottom_z_m < table_top_z_m - 0.02;
    m.set("tilt_deg", std::isnan(tilt_at_settled_) ? 90.0 : tilt_at_settled_);
    m.set("max_tilt_deg", max_tilt_deg_);
    m.set("height_diff_m", std::isnan(height_diff_at_settled_) ? 1.0 : height_diff_at_settled_);
    m.set("internal_force_n", squeeze_.mean());
    m.set("box_target_error_m", miss_m);
    m.set("box_dropped", dropped ? 1.0 : 0.0);
    m.set("grasped", released_ ? 1.0 : 0.0);
  }

  TraceRecorder& trace_;
  const BoxCarryConfig& c_;
  Timeline timeline_;
  double dt_s_;
  EpochWorlds& worlds_;
  BulletArmsWorld* world_ = nullptr;
  CarryController* arm_[2];
  Eigen::Vector3d grasp_point_[2];
  Eigen::Vector3d target_;
  double table_top_z_m_;
  WindowMetrics cycles_;
  MultiBodyHandle robot_;
  BodyHandle box_;
  int hand_link_[2] = {0, 0};
  GraspHandle grasps_[2];
  bool held_ = false;
  bool released_ = false;
  int epoch_ = 0;
  int col_[2][8];
  int col_epoch_;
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
};

// Half the extent along y of W of ARMAR-III's hand collider (a 0.08 x 0.04 x 0.14 m box centred
// 0.07 m below the hand frame along its z, the TCP 0.13 m below) oriented as R_WT, measured from
// the TCP: the distance from the TCP to the hand's face towards +y or -y.
double hand_half_extent_y_m(const Eigen::Matrix3d& R_WT) {
  const Eigen::Vector3d half(0.04, 0.02, 0.07);
  const Eigen::Vector3d centre_from_tcp_T(0.0, 0.0, 0.06);
  const double centre_y = std::abs(R_WT.row(1).dot(centre_from_tcp_T));
  return centre_y + R_WT.row(1).cwiseAbs().dot(half);
}

// ARMAR-III's start configuration: elbows bent, arms slightly out (as tests/tasks/bullet_arms).
Eigen::VectorXd start_configuration(const RobotModel& model) {
  Eigen::VectorXd q0 = model.neutral_configuration();
  q0[model.dof_index("right_elbow").value] = -0.6;
  q0[model.dof_index("left_elbow").value] = -0.6;
  q0[model.dof_index("right_shoulder2").value] = 0.3;
  q0[model.dof_index("left_shoulder2").value] = 0.3;
  q0[model.dof_index("hip_pitch").value] = 0.1;
  return q0;
}

class BoxCarryTask final : public Task {
 public:
  BoxCarryTask() : binding_(make_binding()) {
    description_.name = "box-carry";
    description_.description =
        "ARMAR-III carries a box with both hands, each arm under its own DMP, coupled by a "
        "virtual spring on the hand heights and learned over epochs with ILC (report 2.1)";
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

    // The hands' start positions fix where the box stands (the same every epoch).
    Eigen::Isometry3d X_WTcp0[2];
    Eigen::VectorXd q0;
    {
      BulletArmsWorld probe(
          build_scene(scene_spec(c, Eigen::Vector3d::Zero(), 0.0, false), *context.assets),
          arm_specs());
      q0 = start_configuration(*probe.scene().robot_model("armar"));
      for (int a = 0; a < 2; ++a) {
        probe.set_robot_configuration(a, q0);
        X_WTcp0[a] = probe.tcp_pose(a);
      }
    }
    const Eigen::Vector3d middle = 0.5 * (X_WTcp0[0].translation() + X_WTcp0[1].translation()) +
                                   Eigen::Vector3d(c.box_forward_m, c.box_side_m, -c.box_down_m);
    // Arm 0 is the right arm (at -y), arm 1 the left. A hand's TCP sits inside its hand: the
    // grasp point is the hand's half extent along y of W (at the start orientation, which the
    // controllers hold) out from the box's side, plus the gap.
    const Eigen::Vector3d outward[2] = {-Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitY()};
    Eigen::Vector3d grasp_point[2];
    for (int a = 0; a < 2; ++a) {
      const double half_hand_m = hand_half_extent_y_m(X_WTcp0[a].linear());
      grasp_point[a] = middle + (0.5 * c.box_width_m + half_hand_m + c.gap_m) * outward[a];
    }
    const double table_top_z_m = middle.z() - 0.5 * c.box_height_m;
    const Eigen::Vector3d target = middle + Eigen::Vector3d(c.carry_x_m, c.carry_y_m, 0.0);

    DiscreteDmpParams dmp_params;
    dmp_params.kernels = c.kernels;
    dmp_params.amplitude_scaling = false;
    std::vector<std::unique_ptr<CarryController>> arms;
    for (int a = 0; a < 2; ++a) {
      DiscreteDmpFit fit =
          fit_discrete_dmp(dmp_params,
                           demonstration(c, timeline, X_WTcp0[a].translation(), grasp_point[a],
                                         outward[a], a == 1 ? c.height_offset_m : 0.0, dt_s),
                           dt_s);
      arms.push_back(std::make_unique<CarryController>(c, kind, std::move(fit.dmp),
                                                       X_WTcp0[a].linear(), dt_s));
    }
    std::vector<std::unique_ptr<BulletArmsWorld>> epoch_worlds;
    for (int epoch = 0; epoch < c.epochs; ++epoch) {
      auto world = std::make_unique<BulletArmsWorld>(
          build_scene(scene_spec(c, middle, table_top_z_m, true), *context.assets), arm_specs());
      for (int a = 0; a < 2; ++a) world->set_robot_configuration(a, q0);
      epoch_worlds.push_back(std::move(world));
    }
    EpochWorlds worlds(std::move(epoch_worlds));
    BoxCarryHooks hooks(context.trace, c, dt_s, worlds, *arms[0], *arms[1], grasp_point[0],
                        grasp_point[1], target, table_top_z_m);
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

  static SceneSpec scene_spec(const BoxCarryConfig& c, const Eigen::Vector3d& box_centre,
                              double table_top_z_m, bool with_box) {
    SceneSpec spec;
    spec.world.step_s = c.world.physics_dt_s;
    spec.world.solver_iterations = c.world.solver_iterations;
    spec.robots.push_back(
        {"armar", "robots/armar3/armar3.urdf", Eigen::Isometry3d::Identity(), true, {}});
    spec.sensors.push_back({"right_wrist", "armar", "right_hand"});
    spec.sensors.push_back({"left_wrist", "armar", "left_hand"});
    if (with_box) {
      ContactMaterial material;
      material.friction = c.box_friction;
      // The table covers the box's start and its target, in front of the robot.
      const Eigen::Vector3d lo =
          box_centre.cwiseMin(box_centre + Eigen::Vector3d(c.carry_x_m, c.carry_y_m, 0));
      const Eigen::Vector3d hi =
          box_centre.cwiseMax(box_centre + Eigen::Vector3d(c.carry_x_m, c.carry_y_m, 0));
      BodySpec table;
      table.name = "table";
      table.size_m = Eigen::Vector3d(hi.x() - lo.x() + c.box_depth_m,
                                     hi.y() - lo.y() + c.box_width_m + 0.1, table_top_z_m);
      table.mass_kg = 0.0;
      table.X_WB.translation() =
          Eigen::Vector3d(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), 0.5 * table_top_z_m);
      table.material = material;
      spec.bodies.push_back(table);
      BodySpec box;
      box.name = "box";
      box.size_m = Eigen::Vector3d(c.box_depth_m, c.box_width_m, c.box_height_m);
      box.mass_kg = c.box_mass_kg;
      box.X_WB.translation() = box_centre;
      box.material = material;
      spec.bodies.push_back(box);
    }
    return spec;
  }

  ParamBinding<BoxCarryConfig> binding_;
  TaskDescription description_;
};

}  // namespace

std::unique_ptr<Task> make_box_carry_task() { return std::make_unique<BoxCarryTask>(); }

}  // namespace tandem
