// force-adapt (P1 III-IV, Fig 3-5): the paper's claims on a tilted surface.
#include "tandem/tasks/force_adapt.hpp"

#include <gtest/gtest.h>

#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"

namespace tandem {
namespace {

MetricSet run_metrics(std::string_view controller, const std::vector<std::string>& sets,
                      std::vector<MetricSet>* cycles = nullptr) {
  const auto task = make_force_adapt_task();
  std::vector<ParamOverride> overrides;
  for (const auto& s : sets) overrides.push_back(parse_set_argument(s));
  const ParamSet params = resolve_params(task->describe(), overrides);
  const RunOutcome outcome = run_task(*task, controller, params, 1);
  EXPECT_NE(outcome.result.status.kind, StatusKind::kDiverged) << outcome.result.status.to_string();
  if (cycles != nullptr) *cycles = outcome.result.cycles;
  return outcome.result.metrics;
}

TEST(ForceAdapt, DescribesItsControllersAndParameters) {
  const auto task = make_force_adapt_task();
  const TaskDescription& d = task->describe();
  EXPECT_EQ(d.controllers, (std::vector<std::string>{"velocity-resolved", "direct", "diff"}));
  for (const char* name : {"surface.shape", "surface.slope_deg", "reference.shape",
                           "reference.force_n", "env.stiffness_n_per_m", "periods"}) {
    EXPECT_NE(d.find_param(name), nullptr) << name;
  }
  for (const auto& spec : d.params) EXPECT_EQ(spec.check(spec.default_value), "") << spec.name;
}

// P1 Fig 4: on a tilted surface Diff ends with a smaller error than Direct, and both beat the
// velocity-resolved reference, which lags. Six periods; seen: 0.065, 0.58 and 3.8 N, so a factor
// 2 between neighbours is a safe margin.
TEST(ForceAdapt, DiffBelowDirectBelowVelocityResolvedOnATiltedSurface) {
  const std::vector<std::string> sets{"surface.shape=tilted", "periods=6"};
  const MetricSet velocity = run_metrics("velocity-resolved", sets);
  const MetricSet direct = run_metrics("direct", sets);
  const MetricSet diff = run_metrics("diff", sets);
  EXPECT_LT(diff.get("force_rms_n"), 0.5 * direct.get("force_rms_n"));
  EXPECT_LT(direct.get("force_rms_n"), 0.5 * velocity.get("force_rms_n"));
  // P1 Fig 3: the velocity-resolved method shows a clear hysteresis up and down the slope (6 N
  // seen against < 0.05 N for the others).
  EXPECT_GT(velocity.get("hysteresis_n"), 5.0 * direct.get("hysteresis_n"));
  EXPECT_GT(velocity.get("hysteresis_n"), 5.0 * diff.get("hysteresis_n"));
  EXPECT_GT(velocity.get("hysteresis_n"), 1.0);
}

// P1 Fig 4: Diff also converges faster: after two periods its error is below Direct's.
TEST(ForceAdapt, DiffConvergesFasterThanDirect) {
  std::vector<MetricSet> direct;
  std::vector<MetricSet> diff;
  run_metrics("direct", {"periods=3"}, &direct);
  run_metrics("diff", {"periods=3"}, &diff);
  ASSERT_EQ(direct.size(), 3U);
  ASSERT_EQ(diff.size(), 3U);
  EXPECT_LT(diff[1].get("force_rms_n"), direct[1].get("force_rms_n"));
  EXPECT_LT(diff[2].get("force_rms_n"), direct[2].get("force_rms_n"));
}

// P1 Fig 5: Direct adaptation, no feedback term, learns to produce a sinusoidal force; the error
// falls to a small fraction of the first period's (0.49 to 0.08 N seen).
TEST(ForceAdapt, DirectLearnsASinusoidalReferenceForce) {
  std::vector<MetricSet> cycles;
  run_metrics("direct", {"surface.shape=flat", "reference.shape=sine", "periods=8"}, &cycles);
  ASSERT_EQ(cycles.size(), 8U);
  EXPECT_LT(cycles.back().get("force_rms_n"), 0.3 * cycles.front().get("force_rms_n"));
}

// The ordering beyond the default slope: 5 to 30 degrees, up or down (seen: Diff 0.03-0.2 N,
// Direct 0.2-1.6 N, velocity-resolved 1.9-11 N). The velocity-resolved hysteresis grows with the
// slope: the lag of its height behind the surface is proportional to the surface's rate.
TEST(ForceAdapt, OrderingHoldsOverSlopesAndHysteresisGrowsWithTheSlope) {
  double previous_hysteresis = 0.0;
  for (const char* slope : {"5", "15", "30"}) {
    const std::vector<std::string> sets{"surface.shape=tilted",
                                        std::string("surface.slope_deg=") + slope, "periods=6"};
    const MetricSet velocity = run_metrics("velocity-resolved", sets);
    const MetricSet direct = run_metrics("direct", sets);
    const MetricSet diff = run_metrics("diff", sets);
    EXPECT_LT(diff.get("force_rms_n"), direct.get("force_rms_n")) << slope;
    EXPECT_LT(direct.get("force_rms_n"), velocity.get("force_rms_n")) << slope;
    EXPECT_GT(velocity.get("hysteresis_n"), 1.5 * previous_hysteresis) << slope;
    previous_hysteresis = velocity.get("hysteresis_n");
  }
  const MetricSet down = run_metrics("diff", {"surface.shape=tilted", "surface.slope_deg=-15"});
  const MetricSet direct_down =
      run_metrics("direct", {"surface.shape=tilted", "surface.slope_deg=-15"});
  EXPECT_LT(down.get("force_rms_n"), direct_down.get("force_rms_n"));
}

// The goals: Diff on the default slope meets them; a stiff surface (5000 N/m) makes the
// Direct law bounce off it (contact lost over 80 % of a period), and the run says so, not ok.
TEST(ForceAdapt, StatusSaysWhetherContactAndForceGoalsWereMet) {
  const auto task = make_force_adapt_task();
  auto status = [&](std::string_view controller, const std::vector<std::string>& sets) {
    std::vector<ParamOverride> overrides;
    for (const auto& s : sets) overrides.push_back(parse_set_argument(s));
    return run_task(*task, controller, resolve_params(task->describe(), overrides), 1)
        .result.status;
  };
  EXPECT_EQ(status("diff", {}).to_string(), "ok");
  const Status stiff = status("direct", {"env.stiffness_n_per_m=5000"});
  EXPECT_EQ(stiff.kind, StatusKind::kFailed);
  EXPECT_EQ(stiff.reason.rfind("contact_lost_fraction ", 0), 0U) << stiff.reason;
  const Status lagging = status("velocity-resolved", {});
  EXPECT_EQ(lagging.kind, StatusKind::kFailed);
  EXPECT_EQ(lagging.reason.rfind("force_rms_n ", 0), 0U) << lagging.reason;
}

}  // namespace
}  // namespace tandem
