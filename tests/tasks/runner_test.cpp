// The runner: seeding, metrics.json layout, status handling, determinism, compare output.
#include "tandem/tasks/runner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "tandem/core/input_error.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/task_registry.hpp"

namespace tandem {
namespace {

// A random walk: enough to exercise the runner without any plant.
class WalkTask final : public Task {
 public:
  WalkTask() {
    description_.name = "walk";
    description_.description = "random walk";
    description_.controllers = {"plain", "double"};
    description_.params.push_back(
        ParamSpec::integer("steps", 100, ParamRange::closed(1, 100000), "steps"));
    description_.params.push_back(
        ParamSpec::real("noise.sigma_m", 0.1, ParamRange::non_negative(), "m", "step size"));
    description_.params.push_back(ParamSpec::flag("explode", false, "return a NaN metric"));
    description_.params.push_back(ParamSpec::flag("diverge", false, "report divergence"));
  }
  const TaskDescription& describe() const override { return description_; }
  TaskResult run(const ParamSet& params, std::string_view controller,
                 TaskContext& context) const override {
    const int column = context.trace.add_column("x_m");
    const double scale = controller == "double" ? 2.0 : 1.0;
    std::normal_distribution<double> normal(0.0, params.real("noise.sigma_m"));
    double x = 0.0;
    TaskResult result;
    const auto steps = params.integer("steps");
    for (std::int64_t i = 0; i < steps; ++i) {
      x += scale * normal(context.streams[RngStream::kNoise]);
      context.trace.begin_row(0.01 * static_cast<double>(i));
      context.trace.set(column, x);
      MetricSet cycle;
      cycle.set("x_m", x);
      result.cycles.push_back(cycle);
    }
    result.metrics.set("final_x_m", params.flag("explode") ? std::nan("") : x);
    result.metrics.set("steps", static_cast<double>(steps));
    if (params.flag("diverge")) result.status = Status::diverged("x");
    result.sim_time_s = 0.01 * static_cast<double>(steps);
    result.physics_steps = steps;
    return result;
  }

 private:
  TaskDescription description_;
};

nlohmann::json without_timing(const std::string& text) {
  auto json = nlohmann::json::parse(text);
  json.erase("timing");
  return json;
}

TEST(Runner, MetricsJsonHasTheDesignLayoutWithResolvedParams) {
  const WalkTask task;
  const ParamSet params = resolve_params(task.describe(), {parse_set_argument("steps=5")});
  const RunOutcome outcome = run_task(task, "plain", params, 42);
  const auto json =
      nlohmann::ordered_json::parse(metrics_json(task.describe(), "plain", 42, params, outcome));
  std::vector<std::string> keys;
  for (const auto& item : json.items()) keys.push_back(item.key());
  // The design's layout, with `states` (a task's state machine, issue 11) after `labels`.
  EXPECT_EQ(keys,
            (std::vector<std::string>{"task", "controller", "seed", "status", "plant", "params",
                                      "metrics", "labels", "states", "cycles", "timing", "build"}));
  EXPECT_TRUE(json["states"].is_array());
  EXPECT_EQ(json["task"], "walk");
  EXPECT_EQ(json["seed"], 42);
  EXPECT_EQ(json["status"], "ok");
  EXPECT_EQ(json["params"]["steps"], 5);
  EXPECT_EQ(json["params"]["noise.sigma_m"], 0.1);
  EXPECT_EQ(json["params"]["explode"], false);
  EXPECT_EQ(json["cycles"].size(), 5U);
  EXPECT_EQ(json["plant"], "analytic");
  // An analytic plant reports its own steps, never Bullet physics steps.
  EXPECT_EQ(json["timing"]["plant_steps"], 5);
  EXPECT_FALSE(json["timing"].contains("physics_steps"));
  EXPECT_EQ(json["timing"]["sim_time_s"], 0.05);
  EXPECT_EQ(json["build"]["version"], "0.1.0");
  for (const char* key : {"git", "compiler", "bullet"}) {
    EXPECT_FALSE(json["build"][key].get<std::string>().empty()) << key;
  }
  // Numbers round-trip exactly through the text.
  EXPECT_EQ(json["metrics"]["final_x_m"].get<double>(), outcome.result.metrics.get("final_x_m"));
}

TEST(Runner, SameSeedSameOutputDifferentSeedDifferentOutput) {
  const WalkTask task;
  const ParamSet params(task.describe().params);
  const RunOutcome a = run_task(task, "plain", params, 1);
  const RunOutcome b = run_task(task, "plain", params, 1);
  const RunOutcome c = run_task(task, "plain", params, 2);
  EXPECT_EQ(a.trace.to_csv(), b.trace.to_csv());
  EXPECT_EQ(without_timing(metrics_json(task.describe(), "plain", 1, params, a)),
            without_timing(metrics_json(task.describe(), "plain", 1, params, b)));
  EXPECT_NE(a.trace.to_csv(), c.trace.to_csv());
}

TEST(Runner, StatusesAndExitCodes) {
  const WalkTask task;
  const ParamSet nan_metric = resolve_params(task.describe(), {parse_set_argument("explode=true")});
  const RunOutcome exploded = run_task(task, "plain", nan_metric, 1);
  EXPECT_EQ(exploded.result.status.to_string(), "diverged:metrics");
  EXPECT_EQ(exit_status(exploded.result.status), 3);
  EXPECT_TRUE(nlohmann::json::parse(metrics_json(task.describe(), "plain", 1, nan_metric,
                                                 exploded))["metrics"]["final_x_m"]
                  .is_null());
  const ParamSet diverge = resolve_params(task.describe(), {parse_set_argument("diverge=true")});
  EXPECT_EQ(run_task(task, "plain", diverge, 1).result.status.to_string(), "diverged:x");
  EXPECT_EQ(exit_status(Status::failed("goal")), 0);
  EXPECT_EQ(Status::failed("goal").to_string(), "failed:goal");
  EXPECT_EQ(exit_status(Status::ok()), 0);
}

TEST(Runner, UnknownControllerAndTaskNameWhatIsKnown) {
  const WalkTask task;
  try {
    run_task(task, "triple", ParamSet(task.describe().params), 1);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "unknown controller 'triple' for task 'walk' (known: plain, double)");
  }
  TaskRegistry registry;
  registry.add(std::make_unique<WalkTask>());
  EXPECT_EQ(&registry.get("walk").describe(), &registry.find("walk")->describe());
  try {
    registry.get("run");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "unknown task 'run' (known: walk)");
  }
}

TEST(Runner, CompareSummarisesPerControllerOverSeeds) {
  const WalkTask task;
  const ParamSet params(task.describe().params);
  std::vector<CompareRun> runs;
  for (const char* controller : {"plain", "double"}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const RunOutcome o = run_task(task, controller, params, seed);
      runs.push_back({controller, seed, o.result.status, o.result.metrics, 1.0, 0.0});
    }
  }
  const auto summaries = summarize({"plain", "double"}, runs);
  ASSERT_EQ(summaries.size(), 4U);  // 2 controllers x 2 metrics
  EXPECT_EQ(summaries[0].controller, "plain");
  EXPECT_EQ(summaries[0].metric, "final_x_m");
  EXPECT_EQ(summaries[0].count, 3);
  // Same seeds: the doubled walk is exactly twice the plain one, so are its mean and spread.
  EXPECT_DOUBLE_EQ(summaries[2].mean, 2.0 * summaries[0].mean);
  EXPECT_DOUBLE_EQ(summaries[2].stddev, 2.0 * summaries[0].stddev);
  EXPECT_DOUBLE_EQ(summaries[1].mean, 100.0);
  EXPECT_EQ(summaries[1].stddev, 0.0);
  const std::string table = compare_table({"plain", "double"}, runs);
  EXPECT_EQ(table.rfind("| controller | status |", 0), 0U) << table;
  EXPECT_NE(table.find(" final_x_m |"), std::string::npos) << table;
  // Mean ± sd [95 % interval], then each controller against the first (Welch).
  EXPECT_NE(table.find("against plain (difference of means, Welch 95 % interval)"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("|:-----------|:-------|"), std::string::npos) << table;
  EXPECT_NE(table.find("| plain      | 3/3 ok |"), std::string::npos) << table;
  EXPECT_NE(table.find(" ± "), std::string::npos) << table;
  const auto json = nlohmann::json::parse(
      compare_json(task.describe(), {"plain", "double"}, {1, 2, 3}, params, runs));
  EXPECT_EQ(json["runs"].size(), 6U);
  EXPECT_EQ(json["summary"]["double"]["steps"]["mean"], 100.0);
  EXPECT_EQ(json["seeds"], nlohmann::json({1, 2, 3}));
}

}  // namespace
}  // namespace tandem
