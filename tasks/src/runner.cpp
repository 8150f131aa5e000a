#include "tandem/tasks/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/atomic_file.hpp"
#include "tandem/tasks/assets.hpp"
#include "tandem/tasks/stats.hpp"
#include "tandem_tasks_build_config.hpp"

namespace tandem {

namespace {

using Json = nlohmann::ordered_json;

// The states a task's state machine went through, as events of its scene recording ("state
// <name>" at each state's entry), merged by time with the recording's grasp events. The
// recording ends with its `"events":[...]` list (SceneRecorder::to_json); only that list is
// read and rewritten, so the frames keep their layout and rounding.
void add_state_events(const std::vector<TaskResult::StateSpan>& states, std::string& recording) {
  if (states.empty() || recording.empty()) return;
  const std::string key = "\"events\":";
  const std::size_t at = recording.rfind(key);
  const std::size_t end = recording.rfind('}');
  if (at == std::string::npos || end == std::string::npos || end < at) return;
  Json events = Json::parse(recording.substr(at + key.size(), end - at - key.size()));
  for (const auto& state : states) {
    events.push_back(Json{{"time_s", state.enter_s}, {"text", "state " + state.name}});
  }
  std::stable_sort(events.begin(), events.end(), [](const Json& a, const Json& b) {
    return a["time_s"].get<double>() < b["time_s"].get<double>();
  });
  recording.replace(at + key.size(), end - at - key.size(), events.dump());
}

Json value_json(const ParamValue& value) {
  if (const auto* b = std::get_if<bool>(&value)) return *b;
  if (const auto* i = std::get_if<std::int64_t>(&value)) return *i;
  if (const auto* d = std::get_if<double>(&value)) return *d;
  return std::get<std::string>(value);
}

Json params_json(const ParamSet& params) {
  Json object = Json::object();
  for (const auto& [name, value] : params.entries()) object[name] = value_json(value);
  return object;
}

// Non-finite numbers have no JSON spelling; they are written as null.
Json number_json(double value) {
  if (!std::isfinite(value)) return nullptr;
  return value;
}

Json metrics_object(const MetricSet& metrics) {
  Json object = Json::object();
  for (const auto& [name, value] : metrics.entries()) object[name] = number_json(value);
  return object;
}

Json build_json() {
  const BuildInfo& info = build_info();
  return Json{{"version", info.version},
              {"git", info.git},
              {"compiler", info.compiler},
              {"bullet", info.bullet}};
}

bool all_finite(const MetricSet& metrics) {
  return std::all_of(metrics.entries().begin(), metrics.entries().end(),
                     [](const auto& entry) { return std::isfinite(entry.second); });
}

// The values of `metric` over the runs of `controller`, in run order.
std::vector<double> metric_values(const std::vector<CompareRun>& runs,
                                  const std::string& controller, const std::string& metric) {
  std::vector<double> values;
  for (const auto& run : runs) {
    if (run.controller == controller && run.metrics.contains(metric)) {
      values.push_back(run.metrics.get(metric));
    }
  }
  return values;
}

// Which of `first` and `other` is better on a metric of `direction`, from the difference
// other - first: the better one's name ("-" when the metric has no direction or the means are
// equal), and whether the Welch interval excludes zero.
std::pair<std::string, bool> better_of(const std::string& first, const std::string& other,
                                       MetricDirection direction, const WelchDifference& d) {
  if (direction == MetricDirection::kNeither || d.difference == 0.0 ||
      !std::isfinite(d.difference)) {
    return {"-", false};
  }
  const bool other_lower = d.difference < 0.0;
  const bool other_better = (direction == MetricDirection::kLowerIsBetter) == other_lower;
  const bool significant = std::isfinite(d.ci.low) && (d.ci.low > 0.0 || d.ci.high < 0.0);
  return {other_better ? other : first, significant};
}

std::string format_cell(double value) {
  if (!std::isfinite(value)) return "nan";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.4g", value);
  return buffer;
}

}  // namespace

const BuildInfo& build_info() {
  static const BuildInfo info{TANDEM_BUILD_VERSION, TANDEM_BUILD_GIT, TANDEM_BUILD_COMPILER,
                              TANDEM_BUILD_BULLET};
  return info;
}

void check_controller(const TaskDescription& task, std::string_view controller) {
  if (task.has_controller(controller)) return;
  std::string known;
  for (const auto& c : task.controllers) {
    if (!known.empty()) known += ", ";
    known += c;
  }
  throw InputError("unknown controller '" + std::string(controller) + "' for task '" + task.name +
                   "' (known: " + known + ")");
}

RunOutcome run_task(const Task& task, std::string_view controller, const ParamSet& params,
                    std::uint64_t seed, const RunSettings& settings) {
  check_controller(task.describe(), controller);
  RunOutcome outcome;
  outcome.trace.set_decimation(settings.trace_every);
  if (!settings.trace_path.empty()) outcome.trace.stream_to(settings.trace_path);
  RandomStreams streams(seed);
  // Without the process's cache the run reads its assets into one of its own.
  std::unique_ptr<AssetCache> own_assets;
  AssetCache* assets = settings.assets;
  if (assets == nullptr) {
    own_assets = std::make_unique<AssetCache>();
    assets = own_assets.get();
  }
  RecordingOptions record;
  if (const ParamValue* rate = params.find("record.rate_hz"))
    record.rate_hz = std::get<double>(*rate);
  if (const ParamValue* contacts = params.find("record.contacts")) {
    record.contacts = std::get<bool>(*contacts);
  }
  TaskContext context{streams,
                      outcome.trace,
                      settings.progress,
                      assets,
                      settings.record ? &record : nullptr,
                      &outcome.recording_json};
  const auto start = std::chrono::steady_clock::now();
  outcome.result = task.run(params, controller, context);
  const auto stop = std::chrono::steady_clock::now();
  outcome.wall_time_s = std::chrono::duration<double>(stop - start).count();
  add_state_events(outcome.result.states, outcome.recording_json);
  if (outcome.result.status.kind == StatusKind::kOk) {
    bool finite = all_finite(outcome.result.metrics);
    for (const auto& cycle : outcome.result.cycles) finite = finite && all_finite(cycle);
    if (!finite) outcome.result.status = Status::diverged("metrics");
  }
  return outcome;
}

std::string metrics_json(const TaskDescription& task, std::string_view controller,
                         std::uint64_t seed, const ParamSet& params, const RunOutcome& outcome) {
  const TaskResult& result = outcome.result;
  Json root = Json::object();
  root["task"] = task.name;
  root["controller"] = std::string(controller);
  root["seed"] = seed;
  root["status"] = result.status.to_string();
  root["plant"] = std::string(plant_name(result.plant));
  root["params"] = params_json(params);
  root["metrics"] = metrics_object(result.metrics);
  Json labels = Json::object();
  for (const auto& [name, value] : result.labels) labels[name] = value;
  root["labels"] = std::move(labels);
  Json states = Json::array();
  for (const auto& state : result.states) {
    states.push_back(
        Json{{"name", state.name}, {"enter_s", state.enter_s}, {"exit_s", state.exit_s}});
  }
  root["states"] = std::move(states);
  Json cycles = Json::array();
  for (const auto& cycle : result.cycles) cycles.push_back(metrics_object(cycle));
  root["cycles"] = std::move(cycles);
  const double rtf = outcome.wall_time_s > 0.0 ? result.sim_time_s / outcome.wall_time_s : 0.0;
  Json timing = Json{{"sim_time_s", result.sim_time_s},
                     {"wall_time_s", outcome.wall_time_s},
                     {"real_time_factor", rtf},
                     {"control_ticks", result.control_ticks}};
  // Bullet physics steps only where Bullet ran; an analytic plant reports its own steps.
  timing[result.plant == Plant::kBullet ? "physics_steps" : "plant_steps"] = result.physics_steps;
  // The shares of the run's wall time spent in the episode loop's parts (EpisodeStats); the rest
  // is the task's set-up before the loop and its metrics after it.
  const auto share = [&](double part_s) {
    return outcome.wall_time_s > 0.0 ? part_s / outcome.wall_time_s : 0.0;
  };
  timing["physics_share"] = share(result.physics_wall_s);
  timing["sensing_share"] = share(result.sensing_wall_s);
  timing["control_share"] = share(result.control_wall_s);
  timing["task_share"] = share(result.task_wall_s);
  timing["recording_share"] = share(result.recording_wall_s);
  timing["trace_rows"] = outcome.trace.rows();
  timing["trace_every"] = outcome.trace.decimation();
  root["timing"] = std::move(timing);
  root["build"] = build_json();
  return root.dump(2) + "\n";
}

void write_run(const std::filesystem::path& dir, const TaskDescription& task,
               std::string_view controller, std::uint64_t seed, const ParamSet& params,
               RunOutcome& outcome) {
  if (outcome.trace.streaming()) {
    outcome.trace.commit();
  } else {
    outcome.trace.write_csv(dir / "trace.csv");
  }
  if (!outcome.recording_json.empty()) {
    write_file_atomically(dir / "recording.json", outcome.recording_json);
  }
  write_file_atomically(dir / "metrics.json",
                        metrics_json(task, controller, seed, params, outcome));
}

std::vector<MetricSummary> summarize(const std::vector<std::string>& controllers,
                                     const std::vector<CompareRun>& runs) {
  std::vector<std::string> metric_names;
  for (const auto& run : runs) {
    for (const auto& entry : run.metrics.entries()) {
      if (std::find(metric_names.begin(), metric_names.end(), entry.first) == metric_names.end()) {
        metric_names.push_back(entry.first);
      }
    }
  }
  std::vector<MetricSummary> summaries;
  for (const auto& controller : controllers) {
    for (const auto& metric : metric_names) {
      MetricSummary summary;
      summary.controller = controller;
      summary.metric = metric;
      double sum = 0.0;
      for (const auto& run : runs) {
        if (run.controller != controller || !run.metrics.contains(metric)) continue;
        const double v = run.metrics.get(metric);
        summary.min = summary.count == 0 ? v : std::min(summary.min, v);
        summary.max = summary.count == 0 ? v : std::max(summary.max, v);
        sum += v;
        ++summary.count;
      }
      if (summary.count == 0) continue;
      summary.mean = sum / summary.count;
      double squares = 0.0;
      for (const auto& run : runs) {
        if (run.controller != controller || !run.metrics.contains(metric)) continue;
        const double d = run.metrics.get(metric) - summary.mean;
        squares += d * d;
      }
      summary.stddev = summary.count > 1 ? std::sqrt(squares / (summary.count - 1)) : 0.0;
      summaries.push_back(summary);
    }
  }
  return summaries;
}

std::string compare_json(const TaskDescription& task, const std::vector<std::string>& controllers,
                         const std::vector<std::uint64_t>& seeds, const ParamSet& params,
                         const std::vector<CompareRun>& runs) {
  Json root = Json::object();
  root["task"] = task.name;
  root["controllers"] = controllers;
  root["seeds"] = seeds;
  root["params"] = params_json(params);
  Json run_list = Json::array();
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  for (const auto& run : runs) {
    run_list.push_back(Json{{"controller", run.controller},
                            {"seed", run.seed},
                            {"status", run.status.to_string()},
                            {"metrics", metrics_object(run.metrics)}});
    sim_time_s += run.sim_time_s;
    wall_time_s += run.wall_time_s;
  }
  root["runs"] = std::move(run_list);
  Json summary = Json::object();
  for (const auto& s : summarize(controllers, runs)) {
    const SampleStats stats = sample_stats(metric_values(runs, s.controller, s.metric));
    summary[s.controller][s.metric] =
        Json{{"mean", number_json(s.mean)},
             {"stddev", number_json(s.stddev)},
             {"ci95", Json::array({number_json(stats.ci.low), number_json(stats.ci.high)})},
             {"min", number_json(s.min)},
             {"max", number_json(s.max)},
             {"count", s.count},
             {"direction", std::string(direction_name(metric_direction(s.metric)))}};
  }
  root["summary"] = std::move(summary);
  // Each controller against the first: other - first with Welch's 95 % interval.
  Json differences = Json::object();
  const auto summaries = summarize(controllers, runs);
  for (std::size_t c = 1; c < controllers.size(); ++c) {
    for (const auto& s : summaries) {
      if (s.controller != controllers.front()) continue;
      const auto first = metric_values(runs, controllers.front(), s.metric);
      const auto other = metric_values(runs, controllers[c], s.metric);
      if (other.empty()) continue;
      const WelchDifference d = welch_difference(first, other);
      const auto [better, significant] =
          better_of(controllers.front(), controllers[c], metric_direction(s.metric), d);
      differences[controllers[c]][s.metric] =
          Json{{"difference", number_json(d.difference)},
               {"ci95", Json::array({number_json(d.ci.low), number_json(d.ci.high)})},
               {"standard_error", number_json(d.standard_error)},
               {"dof", number_json(d.dof)},
               {"better", better},
               {"significant", significant}};
    }
  }
  root["against"] = controllers.front();
  root["differences"] = std::move(differences);
  root["timing"] = Json{{"sim_time_s", sim_time_s}, {"wall_time_s", wall_time_s}};
  root["build"] = build_json();
  return root.dump(2) + "\n";
}

std::string compare_table(const std::vector<std::string>& controllers,
                          const std::vector<CompareRun>& runs) {
  const auto summaries = summarize(controllers, runs);
  std::vector<std::string> metric_names;
  for (const auto& s : summaries) {
    if (std::find(metric_names.begin(), metric_names.end(), s.metric) == metric_names.end()) {
      metric_names.push_back(s.metric);
    }
  }
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> header{"controller", "status"};
  header.insert(header.end(), metric_names.begin(), metric_names.end());
  rows.push_back(header);
  for (const auto& controller : controllers) {
    int total = 0;
    int ok = 0;
    for (const auto& run : runs) {
      if (run.controller != controller) continue;
      ++total;
      if (run.status.kind == StatusKind::kOk) ++ok;
    }
    std::vector<std::string> row{controller,
                                 std::to_string(ok) + "/" + std::to_string(total) + " ok"};
    for (const auto& metric : metric_names) {
      std::string cell = "-";
      for (const auto& s : summaries) {
        if (s.controller != controller || s.metric != metric) continue;
        cell = format_cell(s.mean);
        if (s.count > 1) {
          const SampleStats stats = sample_stats(metric_values(runs, controller, metric));
          cell += " ± " + format_cell(s.stddev) + " [" + format_cell(stats.ci.low) + ", " +
                  format_cell(stats.ci.high) + "]";
        }
      }
      row.push_back(cell);
    }
    rows.push_back(row);
  }
  // Column widths in code points, so that "±" counts as one.
  auto width = [](const std::string& text) {
    std::size_t n = 0;
    for (const char c : text) {
      if ((static_cast<unsigned char>(c) & 0xC0U) != 0x80U) ++n;
    }
    return n;
  };
  std::vector<std::size_t> widths(header.size(), 0);
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], width(row[c]));
  }
  std::string table;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    table.push_back('|');
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      // Text columns left-aligned, number columns right-aligned.
      const std::size_t pad = widths[c] - width(rows[r][c]);
      table.push_back(' ');
      if (c >= 2) table.append(pad, ' ');
      table.append(rows[r][c]);
      table.append(c >= 2 ? 1 : pad + 1, ' ');
      table.push_back('|');
    }
    table.push_back('\n');
    if (r == 0) {
      table.push_back('|');
      for (std::size_t c = 0; c < widths.size(); ++c) {
        if (c < 2) table.push_back(':');
        table.append(widths[c] + 1, '-');
        if (c >= 2) table.push_back(':');
        table.push_back('|');
      }
      table.push_back('\n');
    }
  }
  if (controllers.size() < 2) return table;
  // Each controller against the first: the difference of the means with Welch's 95 % interval
  // and the better one by the metric's declared direction ("n.s." when the interval holds 0).
  table += "\nagainst " + controllers.front() + " (difference of means, Welch 95 % interval):\n\n";
  std::string header_row = "| metric | better |";
  std::string rule_row = "|:--|:--|";
  for (std::size_t c = 1; c < controllers.size(); ++c) {
    header_row += " " + controllers[c] + " - " + controllers.front() + " | better |";
    rule_row += "--:|:--|";
  }
  table += header_row + "\n" + rule_row + "\n";
  for (const auto& metric : metric_names) {
    const MetricDirection direction = metric_direction(metric);
    std::string row = "| " + metric + " | " + std::string(direction_name(direction)) + " |";
    const auto first = metric_values(runs, controllers.front(), metric);
    for (std::size_t c = 1; c < controllers.size(); ++c) {
      const auto other = metric_values(runs, controllers[c], metric);
      if (first.empty() || other.empty()) {
        row += " - | - |";
        continue;
      }
      const WelchDifference d = welch_difference(first, other);
      const auto [better, significant] =
          better_of(controllers.front(), controllers[c], direction, d);
      std::string cell = format_cell(d.difference);
      if (std::isfinite(d.ci.low)) {
        cell += " [" + format_cell(d.ci.low) + ", " + format_cell(d.ci.high) + "]";
      }
      row += " " + cell + " | " + better + (better != "-" && !significant ? " (n.s.)" : "") + " |";
    }
    table += row + "\n";
  }
  return table;
}

int exit_status(const Status& status) { return status.kind == StatusKind::kDiverged ? 3 : 0; }

}  // namespace tandem
