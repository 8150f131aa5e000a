#pragma once

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <random>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tandem/core/status.hpp"
#include "tandem/engine/scene_recording.hpp"
#include "tandem/tasks/episode.hpp"
#include "tandem/tasks/param.hpp"
#include "tandem/tasks/param_binding.hpp"
#include "tandem/tasks/random_streams.hpp"

namespace tandem {

class TraceRecorder;

/// What one run of a task produced.
struct TaskResult {
  Status status;
  Plant plant = Plant::kAnalytic;  ///< What was simulated.
  MetricSet metrics;
  std::vector<MetricSet> cycles;  ///< One entry per learning epoch or period.
  /// The few string results (a chosen grasp), metrics.json's `labels`.
  std::vector<std::pair<std::string, std::string>> labels;
  /// The states a task's state machine went through, in order (metrics.json's `states`).
  struct StateSpan {
    std::string name;
    double enter_s = 0.0;
    double exit_s = 0.0;
  };
  std::vector<StateSpan> states;
  double sim_time_s = 0.0;         ///< Simulated time covered by the run.
  std::int64_t control_ticks = 0;  ///< Control ticks run.
  std::int64_t physics_steps = 0;  ///< Physics (or plant) integration steps taken.
  double physics_wall_s = 0.0;     ///< Wall-clock time in those steps [s].
  double sensing_wall_s = 0.0;     ///< ... in sensing (EpisodeStats) [s].
  double control_wall_s = 0.0;     ///< ... in the controllers and their commands [s].
  double task_wall_s = 0.0;        ///< ... in the task's hooks: metrics and trace [s].
  double recording_wall_s = 0.0;   ///< ... in the scene recording [s].
  double loop_wall_s = 0.0;        ///< Wall-clock time of the episode loop [s].

  /// Copies status, counts and time from the episode loop.
  void take(const EpisodeStats& stats);
  /// Sets every metric of the last entry of `cycles` (the final period or epoch) in `metrics`.
  void metrics_from_last_cycle();
};

/// What `tandem list` and the parameter resolution know about a task.
struct TaskDescription {
  std::string name;                      ///< e.g. "moving-contact".
  std::string description;               ///< One line.
  std::vector<std::string> controllers;  ///< First one is the default.
  std::vector<ParamSpec> params;         ///< The schema, in the order of metrics.json.

  const ParamSpec* find_param(std::string_view name) const;
  bool has_controller(std::string_view name) const;
};

/// Called by a task with the fraction of the run done, in [0, 1].
using ProgressFn = std::function<void(double fraction)>;

class AssetCache;

/// A goal on one metric: ok when `metrics[metric] <= bound`, otherwise
/// `failed:<metric> <value> > <bound> (<param>)`, naming the parameter that sets the bound.
Status goal_at_most(const MetricSet& metrics, std::string_view metric, double bound,
                    std::string_view param);
/// Same with `metrics[metric] >= bound`.
Status goal_at_least(const MetricSet& metrics, std::string_view metric, double bound,
                     std::string_view param);

/// One goal of a task on one metric: at most (or at least) `bound`, which parameter `param` sets.
struct Goal {
  std::string_view metric;
  double bound = 0.0;
  std::string_view param;
  bool at_most = true;
};

/// The first goal of `goals` that `metrics` miss, as goal_at_most()/goal_at_least() word it; ok
/// when all are met.
Status check_goals(const MetricSet& metrics, std::initializer_list<Goal> goals);

/// What the runner hands a task for one run: the only sources of randomness (named streams seeded
/// by the runner), the trace to fill (one row per control tick), a progress sink (may be empty)
/// and the process's cache of immutable assets (robot models, meshes), loaded once and shared by
/// runs.
struct TaskContext {
  RandomStreams& streams;
  TraceRecorder& trace;
  ProgressFn progress;
  AssetCache* assets = nullptr;  ///< never nullptr when the runner calls a task
  /// Record the Bullet scene (run_episode does, for a world with a Bullet World): nullptr for
  /// no recording. The recording's JSON goes to `recording_json`.
  const RecordingOptions* record = nullptr;
  std::string* recording_json = nullptr;
};

/// One task: builds its plant, its controllers and its metrics from a resolved parameter set.
/// The runner, the command line and the benchmarks drive every task through this interface.
class Task {
 public:
  virtual ~Task() = default;

  /// Name, description, controllers and parameter schema; fixed for the task's lifetime.
  virtual const TaskDescription& describe() const = 0;

  /// Runs one episode (or one learning run over several periods) with `controller`, which the
  /// caller has checked against describe().controllers, and `params`, resolved against the
  /// schema. Deterministic given params, controller and the seed of `context.streams`. Tasks run
  /// their episodes through run_episode() (episode.hpp) and declare a goal: a run that misses it
  /// returns `failed:<reason>`.
  virtual TaskResult run(const ParamSet& params, std::string_view controller,
                         TaskContext& context) const = 0;
};

/// A task whose parameters are bound to a config struct once (ParamBinding): describe() is made
/// from the name, description, controllers and binding given; run() reads the config and calls
/// run_config().
template <class Config>
class BoundTask : public Task {
 public:
  BoundTask(std::string name, std::string description, std::vector<std::string> controllers,
            ParamBinding<Config> binding)
      : binding_(std::move(binding)) {
    description_.name = std::move(name);
    description_.description = std::move(description);
    description_.controllers = std::move(controllers);
    description_.params = binding_.specs();
  }

  const TaskDescription& describe() const final { return description_; }
  TaskResult run(const ParamSet& params, std::string_view controller,
                 TaskContext& context) const final {
    return run_config(binding_.read(params), controller, context);
  }

 protected:
  /// run() with the parameters read into their config.
  virtual TaskResult run_config(const Config& config, std::string_view controller,
                                TaskContext& context) const = 0;

 private:
  ParamBinding<Config> binding_;
  TaskDescription description_;
};

}  // namespace tandem
