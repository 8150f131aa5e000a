// coaching (P1 V, Fig 6-7): only the coached part of the wiping path changes.
#include "tandem/tasks/coaching.hpp"

#include <gtest/gtest.h>

#include "tandem/core/input_error.hpp"
#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"

namespace tandem {
namespace {

RunOutcome run_with(const std::vector<std::string>& sets) {
  const auto task = make_coaching_task();
  std::vector<ParamOverride> overrides;
  for (const auto& s : sets) overrides.push_back(parse_set_argument(s));
  return run_task(*task, "coaching", resolve_params(task->describe(), overrides), 1);
}

TEST(Coaching, DescribesItsParameters) {
  const auto task = make_coaching_task();
  EXPECT_NE(task->describe().find_param("coach.mode"), nullptr);
  for (const auto& spec : task->describe().params) {
    EXPECT_EQ(spec.check(spec.default_value), "") << spec.name;
  }
}

// P1 Fig 6-7: pushes at one part of the path change that part only. The claim asks the change
// outside the window to be at most 10 % of the change inside (0.02 % seen: 0.006 mm against
// 29 mm); kernels spread a change over about one kernel width, which the guard band covers.
TEST(Coaching, PushesChangeOnlyThePushedPartOfThePath) {
  const RunOutcome outcome = run_with({"coach.mode=force"});
  ASSERT_EQ(outcome.result.status.to_string(), "ok");
  const double inside = outcome.result.metrics.get("change_inside_m");
  const double outside = outcome.result.metrics.get("change_outside_m");
  EXPECT_GT(inside, 0.01);  // the push visibly moved the path (29 mm seen)
  EXPECT_LE(outside, 0.1 * inside) << outside << " against " << inside;
  // The path moved in the push direction (+x) at the window centre (phase 90 deg = 0.5 s).
  const int x = outcome.trace.find_column("tool_x_m");
  const std::size_t last_period = 8 * 2000;  // 9 periods of 2000 ticks; period 1 is the reference
  EXPECT_GT(outcome.trace.value(last_period + 500, x) - outcome.trace.value(2000 + 500, x), 0.01);
  // The height adaptation kept the contact force meanwhile (0.015 N RMS seen at 6 N).
  EXPECT_LT(outcome.result.metrics.get("force_rms_n"), 0.1);
}

TEST(Coaching, PushesInsideTheDeadZoneChangeNothing) {
  const RunOutcome outcome = run_with({"coach.force_n=1.5"});  // dead zone 2 N
  // Nothing learned: the path repeats to rounding (1e-9 m is far below any coached change).
  EXPECT_LT(outcome.result.metrics.get("change_inside_m"), 1e-9);
  EXPECT_LT(outcome.result.metrics.get("change_outside_m"), 1e-9);
}

// P1 V, eq 19: the marker's field pushes the path away near the marker only.
TEST(Coaching, GestureFieldChangesOnlyThePathNearTheMarker) {
  const RunOutcome outcome = run_with({"coach.mode=gesture"});
  ASSERT_EQ(outcome.result.status.to_string(), "ok");
  const double inside = outcome.result.metrics.get("change_inside_m");
  EXPECT_GT(inside, 0.003);  // 8.6 mm seen
  EXPECT_LE(outcome.result.metrics.get("change_outside_m"), 0.1 * inside);
  // Pushed away from the marker, which sits beyond the path's +x end.
  const int x = outcome.trace.find_column("tool_x_m");
  EXPECT_LT(outcome.trace.value(8 * 2000 + 500, x) - outcome.trace.value(2000 + 500, x), -0.003);
}

TEST(Coaching, CoachingMustLeaveTheLastPeriodFree) {
  try {
    run_with({"periods=5", "coach.periods=3"});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "'coach.first_period' and 'coach.periods' must leave the last period uncoached "
                 "(periods = 5), got first period 2 and 3 periods");
  }
}

}  // namespace
}  // namespace tandem
