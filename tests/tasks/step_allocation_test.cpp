// No allocation inside a task's control loop (STYLE.md): malloc is counted for the whole test
// (tests/support/malloc_counter.hpp), and the count must not change between the first and the
// last progress report of a run, which a task makes from inside its loop (every 1 % of the ticks).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "malloc_counter.hpp"
#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/task_registry.hpp"

namespace tandem {
namespace {

TEST(StepAllocation, TaskLoopsDoNotAllocate) {
  if (!test::kMallocCounterEnabled) {
    GTEST_SKIP() << "malloc is not countable under AddressSanitizer";
  }
  const test::MallocCounter counter;
  const TaskRegistry registry = make_builtin_registry();
  for (const Task* task : registry.tasks()) {
    for (const auto& controller : task->describe().controllers) {
      const ParamSet params(task->describe().params);
      std::vector<long> counts;
      counts.reserve(256);  // the recording itself must not allocate
      RunSettings settings;
      settings.progress = [&](double fraction) {
        if (fraction < 1.0) counts.push_back(counter.count());
      };
      // Streamed as `tandem run` does, so the trace buffer's flushes are inside the counted ticks.
      const std::filesystem::path trace_path =
          std::filesystem::temp_directory_path() /
          ("tandem_step_allocation_" + std::to_string(::getpid()) + ".csv");
      settings.trace_path = trace_path;
      const RunOutcome outcome = run_task(*task, controller, params, 1, settings);
      ASSERT_NE(outcome.result.status.kind, StatusKind::kDiverged) << task->describe().name;
      ASSERT_GE(counts.size(), 50U) << task->describe().name;
      EXPECT_EQ(counts.back(), counts.front())
          << task->describe().name << " " << controller << ": " << counts.back() - counts.front()
          << " allocations in the loop";
    }
  }
  EXPECT_GT(counter.count(), 0);  // the counter is live
}

// Settings that run code the defaults do not: table-wipe's tutor pushing through
// World::add_link_force (on the tool, and on the forearm sensed through the joint-torque residual)
// and moving the gesture's marker body.
TEST(StepAllocation, CoachedTableWipeDoesNotAllocate) {
  if (!test::kMallocCounterEnabled) {
    GTEST_SKIP() << "malloc is not countable under AddressSanitizer";
  }
  const test::MallocCounter counter;
  const TaskRegistry registry = make_builtin_registry();
  const Task& task = registry.get("table-wipe");
  for (const char* mode : {"force", "gesture", "torque"}) {
    std::vector<ParamOverride> overrides;
    if (std::string_view(mode) == "torque") {
      for (const char* set :
           {"coach.mode=force", "coach.sensing=torque", "coach.push_link=forearm"}) {
        overrides.push_back(parse_set_argument(set));
      }
    } else {
      overrides.push_back(parse_set_argument(std::string("coach.mode=") + mode));
    }
    const ParamSet params = resolve_params(task.describe(), overrides);
    std::vector<long> counts;
    counts.reserve(256);
    RunSettings settings;
    settings.progress = [&](double fraction) {
      if (fraction < 1.0) counts.push_back(counter.count());
    };
    const RunOutcome outcome = run_task(task, "direct", params, 1, settings);
    ASSERT_TRUE(outcome.result.status.is_ok()) << mode;
    ASSERT_GE(counts.size(), 50U) << mode;
    EXPECT_EQ(counts.back(), counts.front())
        << mode << ": " << counts.back() - counts.front() << " allocations in the loop";
  }
}

}  // namespace
}  // namespace tandem
