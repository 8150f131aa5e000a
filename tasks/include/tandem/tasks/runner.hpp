#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "tandem/engine/trace_recorder.hpp"
#include "tandem/tasks/task.hpp"

namespace tandem {

/// The `build` block of metrics.json: what produced a result.
struct BuildInfo {
  std::string version;   ///< CMake project version.
  std::string git;       ///< `git describe` at configure time, or "unknown".
  std::string compiler;  ///< Compiler id and version.
  std::string bullet;    ///< Bullet version, e.g. "3.24".
};

/// Build information of this binary.
const BuildInfo& build_info();

/// One finished run: the task's result, its trace and the wall-clock time it took.
struct RunOutcome {
  TaskResult result;
  TraceRecorder trace;
  std::string recording_json;  ///< The scene recording (empty: none was made).
  double wall_time_s = 0.0;
};

/// Throws InputError "unknown controller 'x' for task 't' (known: a, b)" unless `task` has it.
void check_controller(const TaskDescription& task, std::string_view controller);

/// How a run records and what it may share with other runs.
struct RunSettings {
  ProgressFn progress;               ///< May be empty.
  std::filesystem::path trace_path;  ///< Stream the trace there (empty: keep it in memory).
  std::int64_t trace_every = 1;      ///< Keep one trace row in this many control ticks.
  /// The process's asset cache (robots, meshes); nullptr: the run loads into a cache of its own.
  AssetCache* assets = nullptr;
  /// Record the Bullet scene (`--record`) at the task's `record.rate_hz` (default 50), with
  /// contacts when `record.contacts`; write_run() writes it as recording.json.
  bool record = false;
};

/// Runs `task` once with RandomStreams seeded with `seed`. Checks the controller first. A run
/// whose status is ok but whose metrics are not finite is reported as `diverged:metrics`. With a
/// trace path, the trace is written as it is produced (bounded memory) and committed by
/// write_run(); a run that throws leaves no file behind.
RunOutcome run_task(const Task& task, std::string_view controller, const ParamSet& params,
                    std::uint64_t seed, const RunSettings& settings = {});

/// metrics.json of one run (DESIGN.md): task, controller, seed, status, plant, params (fully
/// resolved), metrics, cycles, timing (control ticks; Bullet physics steps, or plant steps of an
/// analytic plant), build. Only the wall-clock entries of timing vary between identical runs.
std::string metrics_json(const TaskDescription& task, std::string_view controller,
                         std::uint64_t seed, const ParamSet& params, const RunOutcome& outcome);

/// Writes `dir/trace.csv` (commits a streamed trace, or writes the in-memory one) and then
/// `dir/metrics.json`, each atomically.
void write_run(const std::filesystem::path& dir, const TaskDescription& task,
               std::string_view controller, std::uint64_t seed, const ParamSet& params,
               RunOutcome& outcome);

/// One run of a comparison.
struct CompareRun {
  std::string controller;
  std::uint64_t seed = 1;
  Status status;
  MetricSet metrics;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
};

/// Per controller and metric: mean, sample standard deviation, min and max over seeds.
struct MetricSummary {
  std::string controller;
  std::string metric;
  double mean = 0.0;
  double stddev = 0.0;
  double min = 0.0;
  double max = 0.0;
  int count = 0;
};

/// Summaries of `runs` in controller order, metrics in the order of the first run.
std::vector<MetricSummary> summarize(const std::vector<std::string>& controllers,
                                     const std::vector<CompareRun>& runs);

/// compare.json: task, controllers, seeds, params, runs, summary, timing, build.
std::string compare_json(const TaskDescription& task, const std::vector<std::string>& controllers,
                         const std::vector<std::uint64_t>& seeds, const ParamSet& params,
                         const std::vector<CompareRun>& runs);

/// A Markdown table with one row per controller and one column per metric (mean, and
/// "mean ± sd" over several seeds), ready to paste into a paper.
std::string compare_table(const std::vector<std::string>& controllers,
                          const std::vector<CompareRun>& runs);

/// Exit status for a run (DESIGN.md): 0 for ok and failed, 3 for diverged.
int exit_status(const Status& status);

}  // namespace tandem
