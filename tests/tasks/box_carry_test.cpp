// The `box-carry` task: ARMAR-III carries a box with two arms, each under its own controller,
// coupled only through the peer channel and learning the coupling over epochs with ILC (report
// 2.1, Fig 2.2). Uncoupled, the demonstrations' height offset tilts the box; the spring feedback
// alone leaves part of it; ILC levels the box within a few epochs, also over a late, lossy
// channel and for other boxes.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "tandem/engine/trace_recorder.hpp"
#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/task_registry.hpp"

namespace tandem {
namespace {

RunOutcome run_box(const std::string& controller,
                   const std::map<std::string, std::string>& set = {}, std::uint64_t seed = 1) {
  const TaskRegistry registry = make_builtin_registry();
  const Task& task = registry.get("box-carry");
  std::vector<ParamOverride> overrides;
  for (const auto& [name, value] : set) overrides.push_back(parse_set_argument(name + "=" + value));
  return run_task(task, controller, resolve_params(task.describe(), overrides), seed);
}

// The default runs of a controller, run once for the tests that share them.
const RunOutcome& default_run(const std::string& controller) {
  static std::map<std::string, RunOutcome> runs;
  auto it = runs.find(controller);
  if (it == runs.end()) it = runs.emplace(controller, run_box(controller)).first;
  return it->second;
}

std::vector<double> tilts(const RunOutcome& o) {
  std::vector<double> t;
  for (const MetricSet& m : o.result.cycles) t.push_back(m.get("tilt_deg"));
  return t;
}

std::string describe(const RunOutcome& o) {
  std::string s = o.result.status.to_string() + ", tilt per epoch:";
  for (double t : tilts(o)) s.append(" ").append(std::to_string(t));
  return s;
}

// Every epoch runs in a freshly built world, so an uncoupled controller, which learns nothing,
// repeats its first epoch exactly; the demonstrations' 12 cm offset tilts the box by more than
// 5 degrees at the end of the carry (measured 5.4: the welds and the wrists' rotational
// stiffness take part of the offset).
TEST(BoxCarry, UncoupledArmsEndWithTheBoxTilted) {
  const RunOutcome& o = default_run("uncoupled");
  ASSERT_EQ(o.result.cycles.size(), 8U);
  EXPECT_EQ(o.result.plant, Plant::kBullet);
  for (const MetricSet& m : o.result.cycles) {
    EXPECT_EQ(m.get("tilt_deg"), o.result.cycles.front().get("tilt_deg"));
    EXPECT_EQ(m.get("grasped"), 1.0);
  }
  EXPECT_GE(o.result.metrics.get("tilt_deg"), 5.0) << describe(o);
  EXPECT_GT(o.result.metrics.get("height_diff_m"), 0.03);
  EXPECT_EQ(o.result.metrics.get("epochs_to_converge"), 9.0);
  EXPECT_EQ(o.result.status.to_string().rfind("failed:tilt_deg", 0), 0U) << describe(o);
}

// ILC's first trial has nothing learned yet: it is the spring feedback alone, bit for bit. The
// feedback takes part of the tilt away but misses the goal; ILC reaches 1 degree within the 8
// epochs, and after the second epoch the final tilt never climbs back above the second epoch's
// (it is not monotone: measured 0.17 degrees at epoch 5 rising to 0.5 at epoch 8, the box's
// pitch about the hand-to-hand axis, which the height spring does not see).
TEST(BoxCarry, IlcLevelsTheBoxWithinEightEpochsAndFeedbackAloneDoesNot) {
  const RunOutcome& uncoupled = default_run("uncoupled");
  const RunOutcome& fb = default_run("fb");
  const RunOutcome& ilc = default_run("ilc");
  ASSERT_EQ(ilc.result.cycles.size(), 8U);
  EXPECT_EQ(ilc.result.cycles.front().get("tilt_deg"), fb.result.cycles.front().get("tilt_deg"));
  EXPECT_LT(fb.result.metrics.get("tilt_deg"), uncoupled.result.metrics.get("tilt_deg"));
  EXPECT_GT(fb.result.metrics.get("tilt_deg"), 1.0) << describe(fb);
  EXPECT_TRUE(ilc.result.status.is_ok()) << describe(ilc);
  EXPECT_LE(ilc.result.metrics.get("epochs_to_converge"), 8.0) << describe(ilc);
  EXPECT_LE(ilc.result.metrics.get("tilt_deg"), 1.0) << describe(ilc);
  const std::vector<double> t = tilts(ilc);
  for (std::size_t e = 2; e < t.size(); ++e) EXPECT_LE(t[e], t[1]) << describe(ilc);
  // The hands end level to a few millimetres (measured < 1 mm).
  EXPECT_LT(ilc.result.metrics.get("height_diff_m"), 0.005);
}

// The box is never dropped: in every epoch it ends on the table near its target.
TEST(BoxCarry, IlcNeverDropsTheBox) {
  const RunOutcome& o = default_run("ilc");
  for (const MetricSet& m : o.result.cycles) {
    EXPECT_EQ(m.get("box_dropped"), 0.0);
    EXPECT_EQ(m.get("grasped"), 1.0);
    EXPECT_LT(m.get("box_target_error_m"), 0.05);
  }
  EXPECT_EQ(o.result.metrics.get("box_dropped_any_epoch"), 0.0);
}

// 20 ms of latency and one message in ten lost: the controllers extrapolate the peer's height
// and ILC still levels the box within 10 epochs.
TEST(BoxCarry, IlcConvergesOverALateLossyChannel) {
  const RunOutcome o = run_box(
      "ilc", {{"channel.latency_s", "0.02"}, {"channel.drop_rate", "0.1"}, {"epochs", "10"}});
  EXPECT_TRUE(o.result.status.is_ok()) << describe(o);
  EXPECT_LE(o.result.metrics.get("epochs_to_converge"), 10.0) << describe(o);
  EXPECT_EQ(o.result.metrics.get("box_dropped_any_epoch"), 0.0);
}

// Narrower and wider boxes than the default 0.30 m and a heavier one (3.5 kg instead of 2): the
// hands' grasp points follow the box, and ILC still levels it within the 8 epochs without
// dropping it (measured: converged at epochs 3, 2 and 3).
TEST(BoxCarry, IlcLevelsOtherBoxes) {
  for (const auto& [name, value] : std::vector<std::pair<std::string, std::string>>{
           {"box.width_m", "0.26"}, {"box.width_m", "0.38"}, {"box.mass_kg", "3.5"}}) {
    const RunOutcome o = run_box("ilc", {{name, value}});
    SCOPED_TRACE(std::string(name).append("=").append(value));
    EXPECT_TRUE(o.result.status.is_ok()) << describe(o);
    EXPECT_LE(o.result.metrics.get("epochs_to_converge"), 8.0) << describe(o);
    EXPECT_EQ(o.result.metrics.get("box_dropped_any_epoch"), 0.0);
  }
}

// The same seed gives the same trace, byte for byte, drops of the channel included.
TEST(BoxCarry, SameSeedSameTrace) {
  const std::map<std::string, std::string> set{{"epochs", "2"}, {"channel.drop_rate", "0.1"}};
  const RunOutcome a = run_box("ilc", set, 7);
  const RunOutcome b = run_box("ilc", set, 7);
  EXPECT_EQ(a.trace.to_csv(), b.trace.to_csv());
  EXPECT_GT(a.trace.rows(), 0U);
}

}  // namespace
}  // namespace tandem
