// The example Bullet task `lwr-pair`: two arms whose controllers talk only through the peer
// channel. A channel that drops everything must give exactly the uncoupled run; latency must not
// break the coupling; the coupled steady state must match the closed form of the DMPs' fixed
// point with the spring of P2 eq 10.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "tandem/engine/trace_recorder.hpp"
#include "tandem/tasks/assets.hpp"
#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/task_registry.hpp"

namespace tandem {
namespace {

RunOutcome run_pair(const std::string& controller, const std::map<std::string, std::string>& set) {
  const TaskRegistry registry = make_builtin_registry();
  const Task& task = registry.get("lwr-pair");
  std::vector<ParamOverride> overrides;
  for (const auto& [name, value] : set) overrides.push_back(parse_set_argument(name + "=" + value));
  return run_task(task, controller, resolve_params(task.describe(), overrides), 1);
}

double metric(const RunOutcome& o, const std::string& name) { return o.result.metrics.get(name); }

TEST(LwrPair, RunsInBulletAndCountsTicksAndStepsApart) {
  const RunOutcome o = run_pair("coupled", {{"control.rate_hz", "250"}});
  EXPECT_EQ(o.result.plant, Plant::kBullet);
  // 3.5 s at 250 Hz control and 1 kHz physics.
  EXPECT_EQ(o.result.control_ticks, 875);
  EXPECT_EQ(o.result.physics_steps, 3500);
}

// Runs given the process's cache read the robot once: one URDF and its model for both robots of
// the first run, nothing more for the next.
TEST(LwrPair, RunsShareTheProcessAssets) {
  const TaskRegistry registry = make_builtin_registry();
  const Task& task = registry.get("lwr-pair");
  const ParamSet params(task.describe().params);
  AssetCache assets;
  RunSettings settings;
  settings.assets = &assets;
  EXPECT_EQ(assets.loads(), 0);
  run_task(task, "coupled", params, 1, settings);
  EXPECT_EQ(assets.loads(), 2);
  run_task(task, "uncoupled", params, 2, settings);
  EXPECT_EQ(assets.loads(), 2);
}

TEST(LwrPair, ADroppedChannelGivesExactlyTheUncoupledTrace) {
  const RunOutcome dropped = run_pair("coupled", {{"channel.drop_rate", "1"}});
  const RunOutcome uncoupled = run_pair("uncoupled", {});
  EXPECT_EQ(metric(dropped, "peer_messages"), 0.0);
  EXPECT_EQ(dropped.trace.to_csv(), uncoupled.trace.to_csv());
  EXPECT_EQ(metric(dropped, "height_gap_m"), metric(uncoupled, "height_gap_m"));
  // And the coupling does act when messages arrive: the same run coupled ends another way.
  const RunOutcome coupled = run_pair("coupled", {});
  EXPECT_GT(metric(coupled, "peer_messages"), 0.0);
  EXPECT_NE(coupled.trace.to_csv(), uncoupled.trace.to_csv());
}

TEST(LwrPair, UncoupledArmsMissTheGoalAndCoupledOnesMeetIt) {
  const RunOutcome uncoupled = run_pair("uncoupled", {});
  // Uncoupled, the hands end as far apart as the demonstrations (6 cm), within tracking error.
  EXPECT_NEAR(metric(uncoupled, "height_gap_m"), 0.06, 0.005);
  EXPECT_EQ(uncoupled.result.status.kind, StatusKind::kFailed);
  EXPECT_EQ(uncoupled.result.status.to_string().rfind("failed:height_gap_m", 0), 0U)
      << uncoupled.result.status.to_string();
  const RunOutcome coupled = run_pair("coupled", {});
  EXPECT_TRUE(coupled.result.status.is_ok()) << coupled.result.status.to_string();
  EXPECT_LT(metric(coupled, "height_gap_m"), 0.01);
}

// Each controller extrapolates its peer's height over the message's age with the velocity the
// peer sent: with it 20 ms of latency still meet the goal; without it the delayed spring makes
// the hands ring and end further apart (at the default gain it misses the goal).
TEST(LwrPair, TwentyMillisecondsOfLatencyStillMeetTheGoal) {
  for (const char* latency : {"0.005", "0.01", "0.02"}) {
    const RunOutcome late = run_pair("coupled", {{"channel.latency_s", latency}});
    EXPECT_TRUE(late.result.status.is_ok()) << latency << ": " << late.result.status.to_string();
    EXPECT_GT(metric(late, "peer_messages"), 0.0);
  }
  const RunOutcome predicted = run_pair("coupled", {{"channel.latency_s", "0.02"}});
  const RunOutcome raw =
      run_pair("coupled", {{"channel.latency_s", "0.02"}, {"coupling.predict", "false"}});
  EXPECT_GT(metric(raw, "height_gap_m"), 2.0 * metric(predicted, "height_gap_m"));
}

// The robots' files and base poses are scenario parameters: the right robot moved across to face
// the left one reaches from elsewhere and the pair still ends level.
TEST(LwrPair, TheSceneComesFromTheScenario) {
  const RunOutcome moved =
      run_pair("coupled",
               {{"right.base_x_m", "0.9"}, {"right.base_y_m", "0"}, {"right.base_yaw_deg", "180"}});
  const RunOutcome standard = run_pair("coupled", {});
  EXPECT_TRUE(moved.result.status.is_ok()) << moved.result.status.to_string();
  const int x = moved.trace.find_column("right_tcp_x_m");
  // The same joint angles from a base turned the other way: the TCP starts elsewhere.
  EXPECT_GT(std::abs(moved.trace.value(0, x) - standard.trace.value(0, x)), 0.1);
}

// At rest the DMP of arm i satisfies beta_z (g_i - y_i) = -C_i with C_i = gain k (y_peer - y_i)
// (eq 10, rest distance 0), so the gap e = y_2 - y_1 of goals Delta apart settles at
//   e = Delta / (1 + 2 gain k / beta_z),
// beta_z = 12. Checked over offsets, spring stiffnesses, gains and control rates the defaults
// were not chosen on; the tolerance (10 % + 1 mm) covers the impedance's tracking error at the
// end of the run (the TCP still moving by < 1 mm/s) and joint friction.
TEST(LwrPair, CoupledGapFollowsTheFixedPointOverARange) {
  struct Case {
    const char* offset;
    const char* stiffness;
    const char* gain;
    const char* rate;
  };
  for (const Case& c : {Case{"0.06", "1000", "0.06", "500"}, Case{"-0.08", "1000", "0.06", "500"},
                        Case{"0.10", "500", "0.06", "1000"}, Case{"0.04", "2000", "0.03", "250"},
                        Case{"0.06", "1000", "0.012", "500"}}) {
    const RunOutcome o = run_pair("coupled", {{"demo.height_offset_m", c.offset},
                                              {"spring.stiffness_n_per_m", c.stiffness},
                                              {"coupling.gain_m_per_n", c.gain},
                                              {"control.rate_hz", c.rate},
                                              {"duration_s", "5"}});
    const double delta = std::abs(std::stod(c.offset));
    const double loop = std::stod(c.gain) * std::stod(c.stiffness);
    const double expected = delta / (1.0 + 2.0 * loop / 12.0);
    SCOPED_TRACE(std::string("offset ") + c.offset + " k " + c.stiffness + " gain " + c.gain +
                 " rate " + c.rate);
    ASSERT_FALSE(o.result.status.is_diverged()) << o.result.status.to_string();
    EXPECT_NEAR(metric(o, "height_gap_m"), expected, 0.1 * expected + 1e-3);
    EXPECT_LT(metric(o, "position_error_m"), 0.02);
  }
}

}  // namespace
}  // namespace tandem
