// The `box-carry` task: ARMAR-III carries a box with two arms, each under its own controller,
// coupled through the peer channel and learning the coupling over epochs with ILC.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "tandem/engine/trace_recorder.hpp"
#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/task_registry.hpp"

namespace tandem {
namespace {

RunOutcome run_box(const std::string& controller, const std::map<std::string, std::string>& set) {
  const TaskRegistry registry = make_builtin_registry();
  const Task& task = registry.get("box-carry");
  std::vector<ParamOverride> overrides;
  for (const auto& [name, value] : set) overrides.push_back(parse_set_argument(name + "=" + value));
  return run_task(task, controller, resolve_params(task.describe(), overrides), 1);
}

void print(const std::string& label, const RunOutcome& o) {
  std::printf("%s: %s\n", label.c_str(), o.result.status.to_string().c_str());
  for (std::size_t e = 0; e < o.result.cycles.size(); ++e) {
    const MetricSet& m = o.result.cycles[e];
    std::printf("  epoch %zu tilt %.3f max %.3f dz %.4f squeeze %.2f miss %.3f dropped %.0f\n",
                e + 1, m.get("tilt_deg"), m.get("max_tilt_deg"), m.get("height_diff_m"),
                m.get("internal_force_n"), m.get("box_target_error_m"), m.get("box_dropped"));
  }
  std::printf("  epochs_to_converge %.0f wall %.2f s\n", o.result.metrics.get("epochs_to_converge"),
              o.wall_time_s);
}

TEST(BoxCarry, Explore) {
  for (const char* c : {"uncoupled", "fb", "ilc"}) print(c, run_box(c, {}));
}

}  // namespace
}  // namespace tandem
