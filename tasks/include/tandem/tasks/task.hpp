#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tandem/core/status.hpp"
#include "tandem/tasks/param.hpp"

namespace tandem {

class TraceRecorder;

/// Named scalar results in insertion order. Names carry their unit (`force_rms_n`).
class MetricSet {
 public:
  /// Sets or replaces a metric.
  void set(std::string_view name, double value);
  /// Value of a metric, NaN when absent.
  double get(std::string_view name) const;
  bool contains(std::string_view name) const;
  const std::vector<std::pair<std::string, double>>& entries() const { return entries_; }

 private:
  std::vector<std::pair<std::string, double>> entries_;
};

/// What one run of a task produced.
struct TaskResult {
  Status status;
  MetricSet metrics;
  std::vector<MetricSet> cycles;   ///< One entry per learning epoch or period.
  double sim_time_s = 0.0;         ///< Simulated time covered by the run.
  std::int64_t physics_steps = 0;  ///< Plant integration steps taken.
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

/// What the runner hands a task for one run: the only source of randomness (seeded by the
/// runner), the trace to fill (one row per control tick) and a progress sink (may be empty).
struct TaskContext {
  std::mt19937_64& rng;
  TraceRecorder& trace;
  ProgressFn progress;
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
  /// schema. Deterministic given params, controller and the state of `context.rng`.
  virtual TaskResult run(const ParamSet& params, std::string_view controller,
                         TaskContext& context) const = 0;
};

}  // namespace tandem
