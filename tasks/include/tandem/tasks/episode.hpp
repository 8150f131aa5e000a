#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string_view>
#include <vector>

#include "tandem/core/spatial.hpp"
#include "tandem/core/status.hpp"
#include "tandem/tasks/metric_set.hpp"
#include "tandem/tasks/peer_channel.hpp"

namespace tandem {

struct TaskContext;
class World;

/// What a run simulated: one of the papers' analytic plants, or a Bullet world.
enum class Plant { kAnalytic, kBullet };

/// "analytic" or "bullet", as metrics.json writes it.
std::string_view plant_name(Plant plant);

/// The rates of an episode: physics steps of `physics_dt_s`, a control tick every
/// `steps_per_tick` physics steps (commands are held in between), `ticks` control ticks in all,
/// and windows (periods or epochs) of `ticks_per_window` ticks each (0: one window, the episode).
struct EpisodeClock {
  double physics_dt_s = 1e-3;
  int steps_per_tick = 1;
  std::int64_t ticks = 0;
  std::int64_t ticks_per_window = 0;

  double control_dt_s() const { return physics_dt_s * steps_per_tick; }
  /// Clock from `physics.dt_s` and `control.rate_hz`: throws InputError naming both unless the
  /// control period is a whole number (>= 1) of physics steps (to 1e-9 relative).
  static EpisodeClock from_rates(double physics_dt_s, double control_rate_hz);
  /// Ticks in `duration_s`, rounded to the nearest tick.
  std::int64_t ticks_in(double duration_s) const;
};

/// What one arm's controller sees: its own arm only. Poses and twists are of its TCP in W.
struct ArmObservation {
  double time_s = 0.0;
  std::int64_t tick = 0;
  int window = 0;                ///< Period or epoch index.
  std::int64_t window_tick = 0;  ///< Ticks since the window began.
  double window_phase = 0.0;     ///< Fraction of the current window elapsed, in [0, 1).
  Eigen::VectorXd q;             ///< The arm's joint positions [rad | m] (empty on a 1-D plant).
  Eigen::VectorXd qdot;          ///< The arm's joint velocities.
  Eigen::Isometry3d X_WTcp = Eigen::Isometry3d::Identity();
  Vector6d V_WTcp_W = Vector6d::Zero();  ///< TCP twist [v; w] in W.
  /// The wrench the tool exerts on its environment [f; tau] (N; N m) about the TCP, in W, as the
  /// arm's wrist sensor measures it after subtracting the tool's known weight: positive along
  /// the direction the tool pushes.
  Vector6d F_env_W = Vector6d::Zero();
  /// The same wrench (the tool's on its environment, about the TCP, in W) sensed without the wrist
  /// sensor: from the joint-torque residual of the arm's last physics step (the joint torques of
  /// every force from outside the arm: contacts, a tutor's hand, a grasped load's weight, the last
  /// subtracted), as the TCP wrench that best explains them (J^T least squares). A force on a link
  /// proximal to the wrist (a forearm) is felt here, mapped to its least-squares TCP equivalent;
  /// the wrist sensor does not feel it. Filled by a Bullet arm whose ArmSpec asks for it, else
  /// zero.
  Vector6d F_env_joint_W = Vector6d::Zero();
  /// A tutor is coaching this arm now (P1 V: the tutor says so, as with a button on the arm).
  bool coaching = false;
  /// A coaching marker the arm's vision sees (P1 eq 19), position in W.
  bool marker_seen = false;
  Eigen::Vector3d p_WMarker_W = Eigen::Vector3d::Zero();
};

/// How a command drives the arm.
enum class CommandMode {
  kImpedance,    ///< Cartesian impedance towards a desired TCP pose and twist
  kJointTorque,  ///< joint torques on the arm's dofs (gravity compensation still added)
  kPosition,     ///< a perfectly tracking plant takes the desired TCP pose as is (1-D plants)
};

/// What one arm's controller asks for, held until its next tick.
struct ArmCommand {
  CommandMode mode = CommandMode::kImpedance;
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();  ///< Desired TCP pose in W.
  Vector6d V_WT_W = Vector6d::Zero();                      ///< Desired TCP twist in W.
  Vector6d F_ff_W = Vector6d::Zero();  ///< Feed-forward wrench on the environment in W.
  Eigen::Vector3d stiffness_n_per_m = Eigen::Vector3d::Constant(1000.0);
  Eigen::Vector3d stiffness_nm_per_rad = Eigen::Vector3d::Constant(100.0);
  Eigen::Vector3d damping_ns_per_m = Eigen::Vector3d::Constant(60.0);
  Eigen::Vector3d damping_nms_per_rad = Eigen::Vector3d::Constant(6.0);
  /// kImpedance on a redundant Bullet arm: null-space posture stiffness [N m/rad per chain dof]
  /// towards `q_nullspace`, or, when that is empty, towards the posture the arm's robot was set
  /// to when its world was built; 0: none.
  double nullspace_stiffness_nm_per_rad = 0.0;
  Eigen::VectorXd q_nullspace;  ///< One entry per chain dof, in chain order; empty: see above.
  Eigen::VectorXd tau;          ///< kJointTorque: one torque per arm dof [N m | N].
  /// Desired positions [rad | m] and velocities of the dofs the arm drives through its robot's
  /// joint servo (a Bullet arm's ArmSpec::servo_dofs, in that order); empty: unchanged.
  Eigen::VectorXd servo_q;
  Eigen::VectorXd servo_qdot;
};

/// One arm's controller: its own DMP, learner and coupling. It never holds the world, another
/// arm or another robot's model; it sees its observation and the last message of its peer.
class ArmController {
 public:
  virtual ~ArmController() = default;
  /// This tick's message to the peer, made before any controller steps. The default sends the
  /// TCP pose, twist and force of the observation (the loop sets sequence and time).
  virtual void make_message(const ArmObservation& observation, PeerMessage& message) const;
  /// One control tick: read the observation and the peer's last delivered message (nullptr when
  /// none has arrived, or the arm has no peer), write the command.
  virtual void step(const ArmObservation& observation, const PeerMessage* peer,
                    ArmCommand& command) = 0;
};

/// What the loop steps: a Bullet scene or an analytic plant, with its arms' sensing and
/// actuation. Scripted motion (a moving object, a tutor's pushes) belongs to the world.
class EpisodeWorld {
 public:
  virtual ~EpisodeWorld() = default;
  virtual Plant plant() const = 0;
  virtual int arms() const = 0;
  /// Fills `observation` for `arm` at the current time (sensing, with noise).
  virtual void observe(int arm, ArmObservation& observation) = 0;
  /// Takes the arm's command for the coming physics steps (turns it into held torques).
  virtual void command(int arm, const ArmCommand& command) = 0;
  /// One physics step.
  virtual void step() = 0;
  /// ok, or diverged:<what> once the state ran away (checked after each step).
  virtual const Status& status() const = 0;
  /// The Bullet World behind it, for scene recordings; nullptr for an analytic plant.
  virtual const World* bullet_world() const { return nullptr; }
};

/// The papers' analytic plant of one arm: a perfectly tracking robot (R1 = 1) whose tool takes
/// the commanded TCP position at each physics step. A task's plant derives from it and adds its
/// environment (surface, moving object, tutor) in observe().
class TrackingPlant : public EpisodeWorld {
 public:
  Plant plant() const final { return Plant::kAnalytic; }
  int arms() const final { return 1; }
  void command(int /*arm*/, const ArmCommand& command) final {
    commanded_W_ = command.X_WT.translation();
  }
  void step() final {
    tool_W_ = commanded_W_;
    ++steps_;
  }
  /// Always ok: what a plant's state may do wrong, its task's hooks check.
  const Status& status() const final { return status_; }

  /// The tool's position in W [m].
  const Eigen::Vector3d& tool_W() const { return tool_W_; }
  /// Physics steps taken.
  std::int64_t steps() const { return steps_; }

 protected:
  explicit TrackingPlant(const Eigen::Vector3d& start_W)
      : tool_W_(start_W), commanded_W_(start_W) {}

 private:
  Status status_;
  Eigen::Vector3d tool_W_;
  Eigen::Vector3d commanded_W_;
  std::int64_t steps_ = 0;
};

/// The task's per-tick work besides control: its trace row, its metrics, its goal.
class EpisodeHooks {
 public:
  virtual ~EpisodeHooks() = default;
  /// After every controller stepped this tick; the loop has begun the trace row at the tick's
  /// time when `recording`. Return ok to go on, or a failed/diverged status to stop the episode.
  virtual Status after_tick(const ArmObservation& first_arm, bool recording) = 0;
  /// After the last tick of window `window` (a period or an epoch), physics stepped.
  virtual void end_window(int window) { static_cast<void>(window); }
  /// The task is over (a state machine reached its final state): checked after each tick's
  /// physics, ends the episode with an ok status before clock.ticks.
  virtual bool finished() const { return false; }
};

/// Counts of a finished episode.
struct EpisodeStats {
  Status status;
  std::int64_t control_ticks = 0;
  std::int64_t physics_steps = 0;
  int windows = 0;  ///< Windows completed.
  double sim_time_s = 0.0;
  /// Wall-clock time of the loop's parts [s], the only wall-clock figures here: the world's
  /// physics steps (EpisodeWorld::step), sensing (EpisodeWorld::observe), control (the
  /// controllers' messages and steps and EpisodeWorld::command, which turns a command into
  /// torques), the task's hooks (after_tick, end_window: metrics and trace rows) and the scene
  /// recording. The loop's bookkeeping and the channels make up the rest of loop_wall_s.
  double physics_wall_s = 0.0;
  double sensing_wall_s = 0.0;
  double control_wall_s = 0.0;
  double task_wall_s = 0.0;
  double recording_wall_s = 0.0;
  /// Wall-clock time of the whole loop [s] (without what the task did before and after it).
  double loop_wall_s = 0.0;
};

/// Who listens to whom: arm i receives the messages of arm peer_of[i] (-1: no peer) through its
/// own one-way channel.
struct PeerTopology {
  std::vector<int> peer_of;
  /// Arms 0 and 1 of a pair, each the other's peer.
  static PeerTopology pair() { return {{1, 0}}; }
  /// `arms` arms without peers.
  static PeerTopology none(int arms) {
    return {std::vector<int>(static_cast<std::size_t>(arms), -1)};
  }
};

/// The one episode loop of tandem. Each control tick, in this fixed order:
///  1. every arm observes (world.observe);
///  2. every controller sends its message into the channel towards the arm that listens to it;
///  3. every controller receives its peer's last delivered message, steps, and its command goes
///     to the world (held until the next tick);
///  4. the trace row is begun at the tick's time and hooks.after_tick() records and checks;
///  5. the world takes clock.steps_per_tick physics steps, checking divergence after each;
///  6. at the end of a window, hooks.end_window().
/// With context.record set and a Bullet world, a SceneRecorder captures the scene before the
/// first step and after physics steps at the recording rate; its JSON ends in
/// *context.recording_json.
/// Progress goes to context.progress; drops come from the kChannel stream; nothing allocates after
/// the first tick. A diverged world or a hook's non-ok status ends the episode with that status.
EpisodeStats run_episode(const EpisodeClock& clock, EpisodeWorld& world,
                         std::span<ArmController* const> controllers,
                         const PeerChannelParams& channel, const PeerTopology& topology,
                         EpisodeHooks& hooks, TaskContext& context);

/// Per-window metrics made before the episode, so that filling them at each window's end does not
/// allocate: `windows` sets, each with every name of `names` present (NaN until set).
class WindowMetrics {
 public:
  WindowMetrics(int windows, std::initializer_list<std::string_view> names);
  /// The metrics of window `window` (asserted in range).
  MetricSet& operator[](int window);
  /// The first `windows` sets, the rest dropped.
  std::vector<MetricSet> take(int windows);

 private:
  std::vector<MetricSet> sets_;
};

/// Running statistics of one signal over a window, accumulated in time order (so they equal
/// column statistics of the same trace rows bit for bit).
struct WindowStats {
  double sum = 0.0;
  double squares = 0.0;
  double max_abs = 0.0;
  std::int64_t count = 0;

  void add(double value);
  void clear() { *this = {}; }
  double mean() const { return count > 0 ? sum / static_cast<double>(count) : 0.0; }
  double rms() const;
};

}  // namespace tandem
