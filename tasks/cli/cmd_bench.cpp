// `tandem bench`: every task (or the named ones) with every controller on its default scenario
// over K seeds, and each variant of its claims file with the controllers its claims name, in N
// worker processes, each run a `tandem run` of this binary in its own folder; the claims of
// tasks/claims/<task>.toml checked on the seeds' means and their 95 % intervals; DIR/bench.json
// and DIR/bench.md.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/engine/atomic_file.hpp"
#include "tandem/tasks/assets.hpp"
#include "tandem/tasks/claims.hpp"
#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/stats.hpp"
#include "tandem/tasks/task_registry.hpp"

namespace tandem::cli {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

struct BenchOptions {
  std::vector<std::string> tasks;
  std::string seeds = "3";
  std::string jobs;
  bool quick = false;
  std::vector<std::string> sets;
  std::string out = "out/bench";
  std::string baseline;
  bool record = false;
  bool strict = false;
  bool quiet = false;
};

// One table of the bench, a task's default scenario or one of its variants: what runs and what
// is claimed.
struct TaskPlan {
  const TaskDescription* task = nullptr;
  std::string name;     // the table's: "chair-push" or, for a variant, "chair-push[fig2.7]"
  std::string variant;  // empty for the default scenario
  std::string variant_why;
  std::vector<std::string> controllers;  // every one of the task's, or those the variant names
  std::string claims_source;             // the claims file; empty when it has none for the plan
  std::vector<Claim> claims;
  std::vector<std::string> set_args;  // `--set name=value` for every worker of the plan
  int seeds = 3;
  bool record = false;  // `--record`: each run's recording.json beside its trace.csv
};

// One run: a worker process's job and, once it finished, its metrics.json.
struct RunJob {
  std::size_t task_index = 0;
  std::string controller;
  std::uint64_t seed = 1;
  fs::path dir;
  int exit_code = -1;
  Json metrics_json;
};

// The value of `o` as a `--set name=value` of `tandem run` takes it: a string as it is (not
// quoted, as param_value_text prints it), a number as it round-trips.
std::string text_of(const ParamOverride& o) {
  if (const auto* text = std::get_if<std::string>(&o.value)) return *text;
  return param_value_text(o.value);
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Starts `tandem run` for `job` with stdout and stderr in job.dir/run.log; returns its pid.
pid_t spawn(const fs::path& self, const TaskPlan& plan, const RunJob& job) {
  std::vector<std::string> args{
      self.string(),    "run",    plan.task->name,          "--controller",
      job.controller,   "--seed", std::to_string(job.seed), "--out",
      job.dir.string(), "--quiet"};
  if (plan.record) args.emplace_back("--record");
  for (const auto& set : plan.set_args) {
    args.push_back("--set");
    args.push_back(set);
  }
  fs::create_directories(job.dir);
  const std::string log = (job.dir / "run.log").string();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// Runs every job in at most `jobs` processes at a time; a progress line on a terminal.
void run_pool(const fs::path& self, const std::vector<TaskPlan>& plans, std::vector<RunJob>& runs,
              unsigned jobs, bool quiet) {
  const bool terminal = !quiet && isatty(STDERR_FILENO) == 1;
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  std::size_t done = 0;
  const auto start = std::chrono::steady_clock::now();
  while (done < runs.size()) {
    while (next < runs.size() && running.size() < jobs) {
      const RunJob& job = runs[next];
      running[spawn(self, plans[job.task_index], job)] = next;
      ++next;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) throw std::runtime_error("waitpid failed");
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    RunJob& job = runs[it->second];
    running.erase(it);
    job.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    ++done;
    if (terminal) {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "\r\033[K[%zu/%zu] %.0f s  %s %s seed %llu", done, runs.size(), elapsed,
                   plans[job.task_index].task->name.c_str(), job.controller.c_str(),
                   static_cast<unsigned long long>(job.seed));
      std::fflush(stderr);
    }
  }
  if (terminal) std::fputs("\r\033[K", stderr);
}

std::string num(double value) {
  if (!std::isfinite(value)) return "-";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.4g", value);
  return buffer;
}

Json num_json(double value) {
  if (!std::isfinite(value)) return nullptr;
  return value;
}

Json stats_json(const SampleStats& s) {
  return Json{{"mean", num_json(s.mean)},
              {"stddev", num_json(s.stddev)},
              {"ci95", Json::array({num_json(s.ci.low), num_json(s.ci.high)})},
              {"count", s.count}};
}

double json_number(const Json& j) { return j.is_number() ? j.get<double>() : std::nan(""); }

// The shares of wall time that bench.json and bench.md report, from each run's metrics.json
// timing (the last: its sensing, task and recording shares together): key and the row's label in
// bench.md.
const std::array<std::pair<const char*, const char*>, 3> kTimingShares{{
    {"physics_share", "physics share of wall time"},
    {"control_share", "control share of wall time"},
    {"sensing_recording_share", "sensing, task and recording share of wall time"},
}};

// Per task: metric samples per controller in the order the metrics came.
struct TaskResults {
  std::vector<std::string> metric_names;
  MetricSamples samples;
  std::map<std::string, std::vector<double>> rtf;  // per controller
  // Per share of wall time (kTimingShares), per controller.
  std::map<std::string, std::map<std::string, std::vector<double>>> shares;
  std::map<std::string, std::pair<int, int>> ok;  // ok runs, runs
};

TaskResults collect(const TaskPlan& plan, std::size_t index, const std::vector<RunJob>& runs) {
  TaskResults r;
  for (const auto& job : runs) {
    if (job.task_index != index) continue;
    for (const auto& [name, value] : job.metrics_json["metrics"].items()) {
      (void)value;
      if (std::find(r.metric_names.begin(), r.metric_names.end(), name) == r.metric_names.end()) {
        r.metric_names.push_back(name);
      }
    }
  }
  for (const auto& controller : plan.controllers) {
    for (const auto& metric : r.metric_names) {
      std::vector<double> values;
      for (const auto& job : runs) {
        if (job.task_index != index || job.controller != controller) continue;
        const Json& m = job.metrics_json["metrics"];
        if (m.contains(metric) && m[metric].is_number()) values.push_back(m[metric].get<double>());
      }
      r.samples.push_back({MetricRef{controller, metric}, values});
    }
    auto& ok = r.ok[controller];
    for (const auto& job : runs) {
      if (job.task_index != index || job.controller != controller) continue;
      const Json& timing = job.metrics_json["timing"];
      r.rtf[controller].push_back(json_number(timing["real_time_factor"]));
      r.shares["physics_share"][controller].push_back(json_number(timing["physics_share"]));
      r.shares["control_share"][controller].push_back(json_number(timing["control_share"]));
      r.shares["sensing_recording_share"][controller].push_back(
          json_number(timing["sensing_share"]) + json_number(timing["task_share"]) +
          json_number(timing["recording_share"]));
      ++ok.second;
      if (job.metrics_json["status"] == "ok") ++ok.first;
    }
  }
  return r;
}

const std::vector<double>* find_samples(const MetricSamples& samples, const std::string& controller,
                                        const std::string& metric) {
  for (const auto& [ref, values] : samples) {
    if (ref.controller == controller && ref.metric == metric) return &values;
  }
  return nullptr;
}

// The baseline's summary entry of table/controller/metric (a table: a task or `task[variant]`),
// or nullptr.
const Json* baseline_entry(const Json& baseline, const std::string& table,
                           const std::string& controller, const std::string& metric) {
  if (!baseline.is_object() || !baseline.contains("tasks")) return nullptr;
  for (const auto& t : baseline["tasks"]) {
    if (!t.is_object() || t.value("name", t.value("task", "")) != table) continue;
    const Json& summary = t["summary"];
    if (summary.contains(controller) && summary[controller].contains(metric)) {
      return &summary[controller][metric];
    }
  }
  return nullptr;
}

// "+0.012" and whether the new mean lies outside the baseline's interval (or, with no interval,
// differs from its mean).
std::pair<std::string, bool> change_cell(const Json* old, const SampleStats& now) {
  if (old == nullptr || !(*old)["mean"].is_number()) return {"new", false};
  const double old_mean = (*old)["mean"].get<double>();
  const double change = now.mean - old_mean;
  const Json& ci = (*old)["ci95"];
  bool outside = change != 0.0;
  if (ci.is_array() && ci[0].is_number() && ci[1].is_number()) {
    outside = now.mean < ci[0].get<double>() || now.mean > ci[1].get<double>();
  }
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%+.3g", change);
  return {std::string(buffer) + (outside ? " **!**" : ""), outside};
}

std::string stats_cell(const SampleStats& s) {
  if (s.count == 0) return "-";
  if (s.count < 2) return num(s.mean);
  return num(s.mean) + " [" + num(s.ci.low) + ", " + num(s.ci.high) + "]";
}

// The bench.md cell of the interval a claim's level was judged on.
std::string interval_cell(const ClaimVerdict& v) {
  const std::string range = "[" + num(v.interval.low) + ", " + num(v.interval.high) + "]";
  switch (v.interval_kind) {
    case ClaimIntervalKind::kStudent:
      return "t: " + range;
    case ClaimIntervalKind::kWelch:
      return "Welch, of lhs - bound: " + range;
    case ClaimIntervalKind::kPoint:
      return "zero variance: " + range;
    case ClaimIntervalKind::kNone:
      break;
  }
  return "none (1 seed)";
}

std::string verdict_cell(ClaimLevel level) {
  const std::string name(claim_level_name(level));
  return level == ClaimLevel::kFails ? "**" + name + "**" : name;
}

// bench.json's account of the interval a claim's level was judged on: what it is of, its bounds
// and what they were compared with.
Json claim_interval_json(const ClaimVerdict& v, const Claim& claim) {
  std::string of = claim.lhs.text();
  if (claim.rhs_metric) {
    of += " - ";
    if (claim.factor != 1.0) of += num(claim.factor) + " * ";
    of += claim.rhs_metric->text();
  }
  Json j{{"kind", std::string(claim_interval_kind_name(v.interval_kind))},
         {"of", of},
         {"estimate", num_json(v.estimate)},
         {"ci95", Json::array({num_json(v.interval.low), num_json(v.interval.high)})},
         {"against", num_json(v.interval_bound)},
         {"dof", num_json(v.dof)}};
  return j;
}

std::string md_row(const std::vector<std::string>& cells) {
  std::string row = "|";
  for (const auto& c : cells) row += " " + c + " |";
  return row + "\n";
}

}  // namespace

void add_bench_commands(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<BenchOptions>();
  auto* bench = app.add_subcommand(
      "bench",
      "Every task (or the named ones) with every controller over K seeds; checks the claims of "
      "tasks/claims/<task>.toml; writes bench.json and bench.md");
  bench->add_option("tasks", o->tasks, "Tasks (default: every registered task)");
  bench->add_option("--seeds", o->seeds, "Seeds 1..K per controller, K in [1, 1000] (default 3)");
  bench->add_option("--jobs", o->jobs, "Worker processes (default: every core)");
  bench->add_flag("--quick", o->quick,
                  "The claims files' [quick] overrides: fewer seeds and epochs");
  bench->add_option("--set", o->sets, "Override a parameter of the named tasks: dotted.name=value")
      ->take_all();
  bench->add_option("--out", o->out, "Output folder (default out/bench)");
  bench->add_option("--baseline", o->baseline,
                    "An earlier bench.json: adds a change column, marks changes outside the "
                    "baseline's 95 % interval");
  bench->add_flag("--record", o->record,
                  "Record each run's Bullet scene into its folder's recording.json (results are "
                  "the same without it)");
  bench->add_flag("--strict", o->strict,
                  "Exit 1 also when a claim holds only on the mean (its 95 % interval reaches "
                  "over the bound, or a single seed)");
  bench->add_flag("--quiet", o->quiet, "No progress line and no tables on stdout");
  bench->callback([o, bench, &exit_code]() {
    const bool seeds_given = bench->count("--seeds") > 0;
    const auto seed_count = static_cast<int>(parse_count("--seeds", o->seeds, 1, 1000));
    const unsigned cores = std::max(1U, std::thread::hardware_concurrency());
    const auto jobs =
        o->jobs.empty() ? cores : static_cast<unsigned>(parse_count("--jobs", o->jobs, 1, 1024));
    if (!o->sets.empty() && o->tasks.empty()) {
      throw InputError(
          "--set applies to the named tasks: name the tasks it is for (tandem bench "
          "TASK... --set name=value)");
    }
    Json baseline;
    if (!o->baseline.empty()) {
      std::error_code ec;
      if (!fs::is_regular_file(o->baseline, ec)) {
        throw InputError("--baseline " + o->baseline + ": no such file (expected a bench.json)");
      }
      try {
        baseline = Json::parse(slurp(o->baseline));
      } catch (const Json::exception& e) {
        throw InputError("--baseline " + o->baseline + ": not JSON: " + e.what());
      }
      if (!baseline.is_object() || !baseline.contains("tasks") || !baseline["tasks"].is_array()) {
        throw InputError("--baseline " + o->baseline +
                         ": not a bench.json (expected an object with a 'tasks' array)");
      }
    }
    const TaskRegistry registry = make_builtin_registry();
    std::vector<const Task*> tasks;
    if (o->tasks.empty()) {
      tasks = registry.tasks();
    } else {
      for (const auto& name : o->tasks) {
        const Task* task = &registry.get(name);
        if (std::find(tasks.begin(), tasks.end(), task) != tasks.end()) {
          throw InputError("task '" + name + "' is named twice");
        }
        tasks.push_back(task);
      }
    }
    std::vector<ParamOverride> set_overrides;
    for (const auto& set : o->sets) set_overrides.push_back(parse_set_argument(set));
    const fs::path claims_dir = data_dir() / "tasks" / "claims";
    std::vector<TaskPlan> plans;
    for (const Task* task : tasks) {
      const TaskDescription& description = task->describe();
      const ClaimsFile file = load_claims(claims_dir / (description.name + ".toml"), description);
      TaskPlan plan;
      plan.task = &description;
      plan.name = description.name;
      plan.controllers = description.controllers;
      plan.claims_source = file.claims.empty() ? "" : file.source;
      plan.claims = file.claims;
      plan.seeds = seed_count;
      plan.record = o->record;
      if (o->quick && !seeds_given && file.quick_seeds > 0) plan.seeds = file.quick_seeds;
      std::vector<ParamOverride> base;
      if (o->quick) base = file.quick_overrides;
      // Default scenario: [quick].set, --set; a variant: [quick].set, its set, --set.
      const auto set_args_of = [&](const std::vector<ParamOverride>& own) {
        std::vector<ParamOverride> overrides = base;
        overrides.insert(overrides.end(), own.begin(), own.end());
        overrides.insert(overrides.end(), set_overrides.begin(), set_overrides.end());
        resolve_params(description, overrides);  // an unknown or bad --set names it: exit 2
        std::vector<std::string> args;
        for (const auto& ov : overrides) args.push_back(ov.name + "=" + text_of(ov));
        return args;
      };
      plan.set_args = set_args_of({});
      std::vector<TaskPlan> variant_plans;
      for (const ClaimVariant& variant : file.variants) {
        TaskPlan v = plan;
        v.name = description.name + "[" + variant.name + "]";
        v.variant = variant.name;
        v.variant_why = variant.why;
        v.controllers = variant.controllers(description);
        v.claims_source = file.source;
        v.claims = variant.claims;
        v.set_args = set_args_of(variant.overrides);
        variant_plans.push_back(std::move(v));
      }
      plans.push_back(std::move(plan));
      for (auto& v : variant_plans) plans.push_back(std::move(v));
    }

    const fs::path out(o->out);
    std::vector<RunJob> runs;
    for (std::size_t t = 0; t < plans.size(); ++t) {
      for (const auto& controller : plans[t].controllers) {
        for (int s = 1; s <= plans[t].seeds; ++s) {
          RunJob job;
          job.task_index = t;
          job.controller = controller;
          job.seed = static_cast<std::uint64_t>(s);
          job.dir = out / "runs" / plans[t].name / controller / ("seed-" + std::to_string(s));
          runs.push_back(std::move(job));
        }
      }
    }
    const auto start = std::chrono::steady_clock::now();
    run_pool(fs::read_symlink("/proc/self/exe"), plans, runs, jobs, o->quiet);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (auto& job : runs) {
      const std::string where =
          plans[job.task_index].name + " " + job.controller + " seed " + std::to_string(job.seed);
      if (job.exit_code != 0 && job.exit_code != 3) {
        const std::string log = slurp(job.dir / "run.log");
        const std::string message =
            where + ": tandem run exited " + std::to_string(job.exit_code) + ": " + log;
        if (job.exit_code == 2) throw InputError(message);
        throw std::runtime_error(message);
      }
      job.metrics_json = Json::parse(slurp(job.dir / "metrics.json"));
    }

    // Reports.
    Json root = Json::object();
    root["quick"] = o->quick;
    root["jobs"] = jobs;
    const BuildInfo& info = build_info();
    root["build"] = Json{{"version", info.version},
                         {"git", info.git},
                         {"compiler", info.compiler},
                         {"bullet", info.bullet}};
    root["wall_time_s"] = wall_s;
    Json task_list = Json::array();
    std::string md = "# tandem bench\n\n";
    md += std::string(o->quick ? "Quick bench" : "Bench") + ": " + std::to_string(runs.size()) +
          " runs in " + std::to_string(jobs) + " processes, " + num(wall_s) +
          " s wall; cells are the mean over seeds and its 95 % interval (Student t). A claim "
          "holds when its mean and its whole 95 % interval (Student t of lhs for a number, "
          "Welch's of lhs - bound for a metric) are on its side of the bound, holds on the mean "
          "when only the mean is (not significant with these seeds), and fails otherwise.\n";
    std::vector<std::string> failed;
    std::vector<std::string> mean_only;
    int claims_checked = 0;
    for (std::size_t t = 0; t < plans.size(); ++t) {
      const TaskPlan& plan = plans[t];
      const TaskDescription& task = *plan.task;
      const TaskResults results = collect(plan, t, runs);
      Json tj = Json::object();
      tj["task"] = task.name;
      tj["name"] = plan.name;
      tj["variant"] = plan.variant.empty() ? Json(nullptr) : Json(plan.variant);
      if (!plan.variant.empty()) tj["variant_why"] = plan.variant_why;
      tj["controllers"] = plan.controllers;
      tj["seeds"] = plan.seeds;
      tj["overrides"] = plan.set_args;
      tj["claims_file"] = plan.claims_source;
      for (const auto& job : runs) {
        if (job.task_index == t) {
          tj["params"] = job.metrics_json["params"];
          break;
        }
      }
      Json run_list = Json::array();
      for (const auto& job : runs) {
        if (job.task_index != t) continue;
        run_list.push_back(Json{{"controller", job.controller},
                                {"seed", job.seed},
                                {"status", job.metrics_json["status"]},
                                {"metrics", job.metrics_json["metrics"]},
                                {"timing", job.metrics_json["timing"]},
                                {"dir", job.dir.string()}});
      }
      tj["runs"] = std::move(run_list);
      Json summary = Json::object();
      for (const auto& [ref, values] : results.samples) {
        if (values.empty()) continue;
        Json s = stats_json(sample_stats(values));
        s["direction"] = std::string(direction_name(metric_direction(ref.metric)));
        summary[ref.controller][ref.metric] = std::move(s);
      }
      tj["summary"] = summary;
      Json timing = Json::object();
      for (const auto& controller : plan.controllers) {
        timing[controller] =
            Json{{"real_time_factor", stats_json(sample_stats(results.rtf.at(controller)))}};
        for (const auto& [key, label] : kTimingShares) {
          (void)label;
          timing[controller][key] = stats_json(sample_stats(results.shares.at(key).at(controller)));
        }
      }
      tj["timing"] = std::move(timing);

      // The table: one row per metric, controllers side by side.
      md += "\n## " + plan.name + " (" + std::to_string(plan.seeds) + " seed" +
            (plan.seeds == 1 ? "" : "s") + ")\n\n";
      if (!plan.variant.empty()) {
        md += "Variant `" + plan.variant + "` of " + task.name +
              (plan.variant_why.empty() ? "" : ": " + plan.variant_why) + ".\n\n";
      }
      if (!plan.set_args.empty()) {
        md += "Overrides:";
        for (const auto& s : plan.set_args) md += " `" + s + "`";
        md += "\n\n";
      }
      std::vector<std::string> header{"metric", "better"};
      for (const auto& c : plan.controllers) {
        header.push_back(c);
        if (!baseline.is_null()) header.push_back("change");
      }
      md += md_row(header);
      std::vector<std::string> rule(header.size(), "---");
      md += md_row(rule);
      std::vector<std::string> status_row{"runs ok", ""};
      for (const auto& c : plan.controllers) {
        const auto& [ok, total] = results.ok.at(c);
        status_row.push_back(std::to_string(ok) + "/" + std::to_string(total));
        if (!baseline.is_null()) status_row.push_back("");
      }
      md += md_row(status_row);
      for (const auto& metric : results.metric_names) {
        std::vector<std::string> row{metric, std::string(direction_name(metric_direction(metric)))};
        for (const auto& c : plan.controllers) {
          const auto* values = find_samples(results.samples, c, metric);
          const SampleStats s = sample_stats(values == nullptr ? std::vector<double>{} : *values);
          row.push_back(stats_cell(s));
          if (!baseline.is_null()) {
            row.push_back(
                s.count == 0
                    ? "-"
                    : change_cell(baseline_entry(baseline, plan.name, c, metric), s).first);
          }
        }
        md += md_row(row);
      }
      const auto timing_row =
          [&](const std::string& label,
              const std::map<std::string, std::vector<double>>& per_controller) {
            std::vector<std::string> row{label, ""};
            for (const auto& c : plan.controllers) {
              row.push_back(stats_cell(sample_stats(per_controller.at(c))));
              if (!baseline.is_null()) row.push_back("");
            }
            md += md_row(row);
          };
      timing_row("real-time factor", results.rtf);
      for (const auto& [key, label] : kTimingShares) timing_row(label, results.shares.at(key));

      // The claims. bench.json names a claim's place in the data folder
      // (tasks/claims/<task>.toml:line:col), not where that folder is on this machine.
      const std::string data_prefix = data_dir().string() + "/";
      Json claims = Json::array();
      if (!plan.claims.empty()) {
        md +=
            "\n| claim | mean [95 % interval] | bound | 95 % interval judged | verdict |\n"
            "|---|---|---|---|---|\n";
      }
      for (const auto& claim : plan.claims) {
        const ClaimVerdict v = check_claim(claim, results.samples);
        ++claims_checked;
        const std::string origin = claim.origin.rfind(data_prefix, 0) == 0
                                       ? claim.origin.substr(data_prefix.size())
                                       : claim.origin;
        Json cj{{"claim", claim.text()},
                {"why", claim.why},
                {"origin", origin},
                {"holds", v.holds},
                {"level", std::string(claim_level_name(v.level))},
                {"reason", v.reason},
                {"lhs", stats_json(v.lhs)},
                {"bound", num_json(v.bound)}};
        if (v.rhs) cj["rhs"] = stats_json(*v.rhs);
        cj["interval"] = claim_interval_json(v, claim);
        claims.push_back(std::move(cj));
        md += md_row({"`" + claim.text() + "`", stats_cell(v.lhs), num(v.bound), interval_cell(v),
                      verdict_cell(v.level)});
        const std::string named =
            plan.name + ": " + claim.text() + " (" + v.reason + "; " + claim.origin + ")";
        if (v.level == ClaimLevel::kFails) failed.push_back(named);
        if (v.level == ClaimLevel::kHoldsOnMean) mean_only.push_back(named);
      }
      tj["claims"] = std::move(claims);
      task_list.push_back(std::move(tj));
    }
    root["tasks"] = std::move(task_list);
    const int held = claims_checked - static_cast<int>(failed.size() + mean_only.size());
    root["claims"] = Json{{"checked", claims_checked},
                          {"failed", static_cast<int>(failed.size())},
                          {"holds", held},
                          {"holds_on_mean", static_cast<int>(mean_only.size())},
                          {"strict", o->strict},
                          {"failures", failed},
                          {"mean_only", mean_only}};
    md += "\n" + std::to_string(claims_checked) + " claims checked: " + std::to_string(held) +
          " hold, " + std::to_string(mean_only.size()) + " hold on the mean only, " +
          std::to_string(failed.size()) + " failed.\n";
    fs::create_directories(out);
    write_file_atomically(out / "bench.json", root.dump(2) + "\n");
    write_file_atomically(out / "bench.md", md);
    if (!o->quiet) std::printf("%s", md.c_str());
    std::printf("report: %s and %s (%.0f s wall)\n", (out / "bench.md").string().c_str(),
                (out / "bench.json").string().c_str(), wall_s);
    for (const auto& m : mean_only) {
      std::fprintf(stderr, "tandem bench: claim holds only on the mean%s: %s\n",
                   o->strict ? " (fails under --strict)" : "", m.c_str());
    }
    for (const auto& f : failed) {
      std::fprintf(stderr, "tandem bench: claim failed: %s\n", f.c_str());
    }
    exit_code = failed.empty() && (!o->strict || mean_only.empty()) ? 0 : 1;
  });
}

}  // namespace tandem::cli
