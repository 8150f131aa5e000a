// `tandem list`, `tandem run`, `tandem compare` (DESIGN.md, "What users and CI rely on").
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/engine/atomic_file.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/tasks/assets.hpp"
#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/task_registry.hpp"

namespace tandem::cli {

namespace {

// Progress on stderr: a bar redrawn in place when stderr is a terminal, otherwise one line per
// finished run (logs stay readable).
class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet), terminal_(isatty(STDERR_FILENO) == 1) {}

  ProgressFn bar(std::string label) {
    if (quiet_ || !terminal_) return {};
    label_ = std::move(label);
    last_percent_ = -1;
    return [this](double fraction) { draw(fraction); };
  }

  void finished(const std::string& label, const RunOutcome& outcome) {
    if (quiet_) return;
    if (terminal_) std::fputs("\r\033[K", stderr);
    std::fprintf(stderr, "%s: %s (%.3g s simulated in %.3g s)\n", label.c_str(),
                 outcome.result.status.to_string().c_str(), outcome.result.sim_time_s,
                 outcome.wall_time_s);
  }

 private:
  void draw(double fraction) {
    const int percent = static_cast<int>(100.0 * std::clamp(fraction, 0.0, 1.0));
    if (percent == last_percent_) return;
    last_percent_ = percent;
    constexpr int kWidth = 30;
    const int filled = percent * kWidth / 100;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.append(static_cast<std::size_t>(kWidth - filled), '.');
    std::fprintf(stderr, "\r%s [%s] %3d%%", label_.c_str(), bar.c_str(), percent);
    std::fflush(stderr);
  }

  bool quiet_;
  bool terminal_;
  std::string label_;
  int last_percent_ = -1;
};

struct ResolvedScenario {
  std::string controller;  // from the scenario file, empty if none
  std::vector<ParamOverride> overrides;
};

ResolvedScenario gather_overrides(const TaskDescription& task, const std::string& scenario_path,
                                  const std::vector<std::string>& sets) {
  ResolvedScenario resolved;
  if (!scenario_path.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(scenario_path, ec)) {
      throw InputError(
          scenario_path + ": --scenario expects a TOML file, got " +
          (std::filesystem::is_directory(scenario_path, ec) ? "a folder" : "no such file"));
    }
    Scenario scenario = load_scenario(scenario_path);
    if (scenario.task && *scenario.task != task.name) {
      throw InputError(scenario.task_origin + ": scenario is for task '" + *scenario.task +
                       "', not '" + task.name + "'");
    }
    if (scenario.controller) {
      if (!task.has_controller(*scenario.controller)) {
        try {
          check_controller(task, *scenario.controller);
        } catch (const InputError& e) {
          throw InputError(scenario.controller_origin + ": " + e.what());
        }
      }
      resolved.controller = *scenario.controller;
    }
    resolved.overrides = std::move(scenario.overrides);
  }
  for (const auto& set : sets) resolved.overrides.push_back(parse_set_argument(set));
  return resolved;
}

std::string format_metric(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

void print_summary(const std::string& label, const RunOutcome& outcome,
                   const std::filesystem::path& dir) {
  std::printf("%s: %s\n", label.c_str(), outcome.result.status.to_string().c_str());
  std::size_t width = 0;
  for (const auto& entry : outcome.result.metrics.entries()) {
    width = std::max(width, entry.first.size());
  }
  for (const auto& [name, value] : outcome.result.metrics.entries()) {
    std::printf("  %-*s  %s\n", static_cast<int>(width), name.c_str(),
                format_metric(value).c_str());
  }
  std::printf("  %zu cycles, %zu trace rows; wrote %s and %s\n", outcome.result.cycles.size(),
              outcome.trace.rows(), (dir / "metrics.json").string().c_str(),
              (dir / "trace.csv").string().c_str());
}

std::string type_text(const ParamSpec& spec) {
  switch (spec.type) {
    case ParamType::kBool:
      return "bool";
    case ParamType::kInt:
      return "int " + spec.range.to_string();
    case ParamType::kDouble:
      return "real " + spec.range.to_string();
    case ParamType::kFile:
      return spec.optional ? "file or \"\" (none)" : "file";
    case ParamType::kChoice: {
      std::string text;
      for (const auto& c : spec.choices) text += (text.empty() ? "" : "|") + c;
      return text;
    }
  }
  return "";
}

// A scenario file with every parameter at its default, grouped in TOML tables by the first part
// of the dotted name, each with its unit, range and description as a comment.
std::string scenario_toml(const TaskDescription& task) {
  auto value_text = [](const ParamValue& value) {
    std::string text = param_value_text(value);
    if (std::holds_alternative<double>(value) && text.find_first_of(".eni") == std::string::npos) {
      text += ".0";  // stays a TOML float
    }
    return text;
  };
  auto line = [&](const ParamSpec& spec, const std::string& key) {
    std::string comment = spec.unit.empty() ? "" : spec.unit + "; ";
    if (spec.type == ParamType::kInt || spec.type == ParamType::kDouble) {
      comment += spec.range.to_string() + "; ";
    } else if (spec.type == ParamType::kChoice || spec.type == ParamType::kFile) {
      comment += type_text(spec) + "; ";
    }
    return key + " = " + value_text(spec.default_value) + "  # " + comment + spec.description +
           "\n";
  };
  std::string text = "# " + task.name + ": " + task.description + "\n# Controllers:";
  for (const auto& c : task.controllers) text += " " + c;
  text += "\n# Every parameter at its default. Copy, edit, and run with\n#   tandem run " +
          task.name + " --scenario <file>.toml [--set name=value]...\n";
  text += "task = \"" + task.name + "\"\ncontroller = \"" + task.controllers.front() + "\"\n";
  for (const auto& spec : task.params) {
    if (spec.name.find('.') == std::string::npos) text += line(spec, spec.name);
  }
  std::vector<std::string> tables;
  for (const auto& spec : task.params) {
    const auto dot = spec.name.find('.');
    if (dot == std::string::npos) continue;
    const std::string table = spec.name.substr(0, dot);
    if (std::find(tables.begin(), tables.end(), table) != tables.end()) continue;
    tables.push_back(table);
    text += "\n[" + table + "]\n";
    for (const auto& member : task.params) {
      if (member.name.rfind(table + ".", 0) == 0) {
        text += line(member, member.name.substr(table.size() + 1));
      }
    }
  }
  return text;
}

void print_list(const TaskRegistry& registry, const std::string& task_name) {
  if (task_name.empty()) {
    std::size_t name_width = 0;
    std::size_t controller_width = 0;
    std::vector<std::string> controllers;
    for (const Task* task : registry.tasks()) {
      std::string list;
      for (const auto& c : task->describe().controllers) list += (list.empty() ? "" : ",") + c;
      controllers.push_back(list);
      name_width = std::max(name_width, task->describe().name.size());
      controller_width = std::max(controller_width, list.size());
    }
    std::size_t i = 0;
    for (const Task* task : registry.tasks()) {
      std::printf("%-*s  %-*s  %s\n", static_cast<int>(name_width), task->describe().name.c_str(),
                  static_cast<int>(controller_width), controllers[i++].c_str(),
                  task->describe().description.c_str());
    }
    return;
  }
  const TaskDescription& task = registry.get(task_name).describe();
  std::printf("%s: %s\ncontrollers:", task.name.c_str(), task.description.c_str());
  for (const auto& c : task.controllers) std::printf(" %s", c.c_str());
  std::printf("\nparameters (name = default  type  unit  description):\n");
  for (const auto& spec : task.params) {
    std::printf("  %s = %s  %s  %s  %s\n", spec.name.c_str(),
                param_value_text(spec.default_value).c_str(), type_text(spec).c_str(),
                spec.unit.empty() ? "-" : spec.unit.c_str(), spec.description.c_str());
  }
}

struct RunOptions {
  std::string task;
  std::string controller;
  std::string scenario;
  std::vector<std::string> sets;
  std::string seed = "1";
  std::string out;
  std::string trace_every = "1";
  bool record = false;
  bool quiet = false;
};

struct CompareOptions {
  std::string task;
  std::vector<std::string> controllers;
  std::string scenario;
  std::vector<std::string> sets;
  std::string seeds = "1";
  std::string out;
  std::string trace_every = "1";
  bool record = false;
  bool quiet = false;
};

// Seeds are integers in [0, 2^63 - 1], so that every seed has one spelling.
constexpr std::uint64_t kMaxSeed = (std::uint64_t{1} << 63U) - 1U;

}  // namespace

// A flag's value as an unsigned decimal integer in [min, max]: digits only (no sign, no
// exponent, no spaces), no overflow. Throws InputError naming the flag otherwise.
std::uint64_t parse_count(const std::string& flag, const std::string& text, std::uint64_t min,
                          std::uint64_t max) {
  std::uint64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  const bool digits_only = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return c >= '0' && c <= '9';
  });
  if (!digits_only || ec != std::errc() || ptr != end || value < min || value > max) {
    throw InputError(flag + ": expected an integer in [" + std::to_string(min) + ", " +
                     std::to_string(max) + "], got '" + text + "'");
  }
  return value;
}

void add_run_commands(CLI::App& app, int& exit_code) {
  // One asset cache for the process: robots and meshes are read once and shared by every run of
  // a `compare`; `list` never asks it for anything.
  auto assets = std::make_shared<AssetCache>();
  auto* list = app.add_subcommand("list", "List the tasks with their controllers");
  auto list_task = std::make_shared<std::string>();
  auto list_toml = std::make_shared<bool>(false);
  list->add_option("task", *list_task, "Show the parameters of this task");
  list->add_flag("--toml", *list_toml, "Print the task's parameters as a scenario file");
  list->callback([list_task, list_toml]() {
    const TaskRegistry registry = make_builtin_registry();
    if (*list_toml) {
      if (list_task->empty()) throw InputError("list --toml: expected a task name, got none");
      std::printf("%s", scenario_toml(registry.get(*list_task).describe()).c_str());
      return;
    }
    print_list(registry, *list_task);
  });

  auto run_options = std::make_shared<RunOptions>();
  auto* run = app.add_subcommand("run",
                                 "Run one episode of a task; writes metrics.json and "
                                 "trace.csv");
  run->add_option("task", run_options->task, "Task name (see tandem list)")->required();
  run->add_option("--controller", run_options->controller,
                  "Controller (default: the task's "
                  "first)");
  run->add_option("--scenario", run_options->scenario, "Scenario file (TOML)");
  run->add_option("--set", run_options->sets, "Override a parameter: dotted.name=value")
      ->take_all();
  run->add_option("--seed", run_options->seed,
                  "Seed of the run's random streams, an integer in [0, 2^63-1] (default 1)");
  run->add_option("--trace-every", run_options->trace_every,
                  "Keep one trace row in N control ticks (default 1: every tick)");
  run->add_flag("--record", run_options->record,
                "Record the Bullet scene into recording.json (record.rate_hz, record.contacts)");
  run->add_option("--out", run_options->out,
                  "Output folder (default out/<task>/<controller>/seed-<seed>)");
  run->add_flag("--quiet", run_options->quiet, "No summary table and no progress");
  run->callback([run_options, assets, &exit_code]() {
    const RunOptions& o = *run_options;
    const std::uint64_t seed = parse_count("--seed", o.seed, 0, kMaxSeed);
    const auto trace_every =
        static_cast<std::int64_t>(parse_count("--trace-every", o.trace_every, 1, 1000000000));
    const TaskRegistry registry = make_builtin_registry();
    const Task& task = registry.get(o.task);
    const TaskDescription& description = task.describe();
    const ResolvedScenario scenario = gather_overrides(description, o.scenario, o.sets);
    std::string controller = o.controller;
    if (controller.empty()) controller = scenario.controller;
    if (controller.empty()) controller = description.controllers.front();
    check_controller(description, controller);
    const ParamSet params = resolve_params(description, scenario.overrides);
    const std::filesystem::path dir =
        o.out.empty()
            ? std::filesystem::path("out") / o.task / controller / ("seed-" + std::to_string(seed))
            : std::filesystem::path(o.out);
    const std::string label = o.task + " " + controller + " seed " + std::to_string(seed);
    Progress progress(o.quiet);
    RunSettings settings{progress.bar(label), dir / "trace.csv", trace_every, assets.get(),
                         o.record};
    RunOutcome outcome = run_task(task, controller, params, seed, settings);
    progress.finished(label, outcome);
    write_run(dir, description, controller, seed, params, outcome);
    if (!o.quiet) print_summary(label, outcome, dir);
    exit_code = exit_status(outcome.result.status);
  });

  auto compare_options = std::make_shared<CompareOptions>();
  auto* compare = app.add_subcommand(
      "compare", "Run controller variants on the same scenario and seeds; writes compare.json");
  compare->add_option("task", compare_options->task, "Task name (see tandem list)")->required();
  compare->add_option("--controllers", compare_options->controllers, "Controllers A,B[,C...]")
      ->delimiter(',')
      ->required();
  compare->add_option("--scenario", compare_options->scenario, "Scenario file (TOML)");
  compare->add_option("--set", compare_options->sets, "Override a parameter: dotted.name=value")
      ->take_all();
  compare->add_option("--seeds", compare_options->seeds,
                      "Seeds 1..K for every controller, K in [1, 1000000]");
  compare->add_option("--trace-every", compare_options->trace_every,
                      "Keep one trace row in N control ticks (default 1: every tick)");
  compare->add_flag("--record", compare_options->record,
                    "Record each run's Bullet scene into its recording.json");
  compare->add_option("--out", compare_options->out, "Output folder (default out/<task>/compare)");
  compare->add_flag("--quiet", compare_options->quiet, "No progress lines");
  compare->callback([compare_options, assets, &exit_code]() {
    const CompareOptions& o = *compare_options;
    const auto seed_count = parse_count("--seeds", o.seeds, 1, 1000000);
    const auto trace_every =
        static_cast<std::int64_t>(parse_count("--trace-every", o.trace_every, 1, 1000000000));
    const TaskRegistry registry = make_builtin_registry();
    const Task& task = registry.get(o.task);
    const TaskDescription& description = task.describe();
    for (std::size_t i = 0; i < o.controllers.size(); ++i) {
      check_controller(description, o.controllers[i]);
      for (std::size_t j = 0; j < i; ++j) {
        if (o.controllers[j] == o.controllers[i]) {
          throw InputError("--controllers: '" + o.controllers[i] +
                           "' is listed twice (each controller runs once per seed)");
        }
      }
    }
    const ResolvedScenario scenario = gather_overrides(description, o.scenario, o.sets);
    const ParamSet params = resolve_params(description, scenario.overrides);
    const std::filesystem::path dir = o.out.empty()
                                          ? std::filesystem::path("out") / o.task / "compare"
                                          : std::filesystem::path(o.out);
    std::vector<std::uint64_t> seeds;
    for (std::uint64_t s = 1; s <= seed_count; ++s) seeds.push_back(s);
    Progress progress(o.quiet);
    std::vector<CompareRun> runs;
    int status = 0;
    for (const auto& controller : o.controllers) {
      for (const std::uint64_t seed : seeds) {
        const std::string label = o.task + " " + controller + " seed " + std::to_string(seed);
        const std::filesystem::path run_dir = dir / controller / ("seed-" + std::to_string(seed));
        RunSettings settings{progress.bar(label), run_dir / "trace.csv", trace_every, assets.get(),
                             o.record};
        RunOutcome outcome = run_task(task, controller, params, seed, settings);
        progress.finished(label, outcome);
        write_run(run_dir, description, controller, seed, params, outcome);
        runs.push_back(CompareRun{controller, seed, outcome.result.status, outcome.result.metrics,
                                  outcome.result.sim_time_s, outcome.wall_time_s});
        status = std::max(status, exit_status(outcome.result.status));
      }
    }
    write_file_atomically(dir / "compare.json",
                          compare_json(description, o.controllers, seeds, params, runs));
    std::printf("%s", compare_table(o.controllers, runs).c_str());
    exit_code = status;
  });
}

}  // namespace tandem::cli
