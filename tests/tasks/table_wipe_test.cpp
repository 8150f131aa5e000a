// The `table-wipe` task: a KUKA LWR in Bullet learns a wiping path from a generated periodic
// demonstration (frequency extracted by the adaptive oscillators, one period fitted as a periodic
// DMP), finds the table by touch and wipes it under one of P1's force adaptation laws, reading
// the force from its wrist sensor.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "input_error_message.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/tasks/dmp_file.hpp"
#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/task_registry.hpp"

namespace tandem {
namespace {

RunOutcome run_wipe(const std::string& controller,
                    const std::map<std::string, std::string>& set = {}, std::uint64_t seed = 1) {
  const TaskRegistry registry = make_builtin_registry();
  const Task& task = registry.get("table-wipe");
  std::vector<ParamOverride> overrides;
  for (const auto& [name, value] : set) overrides.push_back(parse_set_argument(name + "=" + value));
  return run_task(task, controller, resolve_params(task.describe(), overrides), seed);
}

std::string describe(const RunOutcome& o) {
  std::string s = o.result.status.to_string() + ", per period (force rms, contact):";
  for (const MetricSet& m : o.result.cycles) {
    s += " (" + std::to_string(m.get("force_rms_n")) + ", " +
         std::to_string(m.get("contact_fraction")) + ")";
  }
  return s;
}

// The base frequency of the noisy demonstration with two harmonics (12 periods) is found within
// 1 % by both oscillator methods at the default 0.25 Hz and at 0.4 and 0.5 Hz (measured: 0.53 %
// and 0.62 %, then 0.02 to 0.04 %). At 0.2 Hz the Fourier oscillator is 2.5 % off (the pool
// 0.18 %): not tested there.
TEST(TableWipe, ExtractsTheDemonstrationsFrequencyWithinOnePercent) {
  for (const char* frequency : {"0.25", "0.4", "0.5"}) {
    for (const char* method : {"afo-pool", "afo-fourier"}) {
      const RunOutcome o = run_wipe(
          "direct", {{"demo.frequency_hz", frequency}, {"freq.method", method}, {"periods", "1"}});
      SCOPED_TRACE(std::string(frequency) + " Hz, " + method);
      EXPECT_LT(o.result.metrics.get("frequency_error"), 0.01)
          << o.result.metrics.get("frequency_hz");
    }
  }
}

// After two periods every method keeps the pad on the table at least 95 % of the time, on the
// flat table, on tables tilted by 10 and 15 degrees and on the curved one (radius 0.5 m, a
// generated mesh); the robot is never told where the table is (it finds it by touch). On the
// curved table the force error stays above the 2 N goal (measured 2.1 to 2.4 N RMS).
TEST(TableWipe, EveryMethodKeepsContactAfterTwoPeriods) {
  for (const char* method : {"velocity-resolved", "direct", "diff"}) {
    for (const auto& set : std::vector<std::map<std::string, std::string>>{
             {},
             {{"surface.shape", "tilted"}},
             {{"surface.shape", "tilted"}, {"surface.slope_deg", "15"}},
             {{"surface.shape", "curved"}}}) {
      std::map<std::string, std::string> s = set;
      const RunOutcome o = run_wipe(method, s);
      SCOPED_TRACE(std::string(method) + (set.empty() ? " flat" : " " + set.at("surface.shape")));
      ASSERT_EQ(o.result.cycles.size(), 6U) << describe(o);
      for (std::size_t p = 2; p < o.result.cycles.size(); ++p) {
        EXPECT_GE(o.result.cycles[p].get("contact_fraction"), 0.95) << describe(o);
      }
    }
  }
}

// P1 Fig 4 on the tilted table: Diff, which learns the path's displacement, ends with the lowest
// force error and velocity-resolved adaptation, which integrates the error as it comes, with the
// highest (measured at 10 degrees: 0.07, 0.12 and 0.95 N; at 15: 0.07, 0.09 and 1.46 N).
TEST(TableWipe, OnTheTiltedTableDiffIsBestAndVelocityResolvedWorst) {
  for (const char* slope : {"10", "15"}) {
    const std::map<std::string, std::string> set{{"surface.shape", "tilted"},
                                                 {"surface.slope_deg", slope}};
    const double vr = run_wipe("velocity-resolved", set).result.metrics.get("force_rms_n");
    const double direct = run_wipe("direct", set).result.metrics.get("force_rms_n");
    const double diff = run_wipe("diff", set).result.metrics.get("force_rms_n");
    SCOPED_TRACE(std::string(slope) + " degrees");
    EXPECT_LT(diff, direct);
    EXPECT_LT(direct, vr);
  }
}

// The table's height is found, not given: tables 5 and 12 cm under the start are both found
// (later for the lower one) and wiped in contact.
TEST(TableWipe, FindsTablesAtOtherHeights) {
  const RunOutcome high = run_wipe("diff", {{"table.below_m", "0.05"}});
  const RunOutcome low = run_wipe("diff", {{"table.below_m", "0.12"}});
  EXPECT_LT(high.result.metrics.get("contact_time_s"), low.result.metrics.get("contact_time_s"));
  for (const RunOutcome* o : {&high, &low}) {
    EXPECT_GE(o->result.metrics.get("contact_fraction"), 0.95) << describe(*o);
    EXPECT_GT(o->result.metrics.get("wiped_area_m2"), 0.005);
  }
}

// A table below the arm's reach (here under the floor) is never wiped: the run fails, naming the
// pad's contact, and never reports ok.
TEST(TableWipe, ATableOutOfReachFails) {
  const RunOutcome o = run_wipe("direct", {{"table.below_m", "0.5"}});
  EXPECT_FALSE(o.result.status.is_ok());
  EXPECT_NE(o.result.status.to_string().find("contact"), std::string::npos) << describe(o);
}

// The same seed gives the same trace, byte for byte (the demonstration's noise included); another
// seed another demonstration.
TEST(TableWipe, SameSeedSameTrace) {
  const std::map<std::string, std::string> short_run{{"periods", "1"}};
  const RunOutcome a = run_wipe("diff", short_run, 7);
  const RunOutcome b = run_wipe("diff", short_run, 7);
  const RunOutcome c = run_wipe("diff", short_run, 8);
  EXPECT_EQ(a.trace.to_csv(), b.trace.to_csv());
  EXPECT_NE(a.trace.to_csv(), c.trace.to_csv());
}

// Transfer (report 2.1): the path the LWR learned and adapted with Diff (dmp.save) is replayed on
// ARMAR-III's right arm (dmp.from), whose table stands elsewhere in the world, at another height
// and under a tilted hand: the pad is on the table at least 95 % of each of the first three
// periods (measured 100 % in each, at every setting here), with Direct and velocity-resolved
// adaptation, flat at 8 cm (the default), 5 and 12 cm below the start, and tilted by 10 degrees.
// ARMAR's light wrist needs a 500 Hz control rate (at 100 Hz it chatters at 50 Hz in contact);
// Diff's default gain diverges on ARMAR (not tested).
TEST(TableWipe, APathLearnedOnTheLwrIsReplayedOnArmar) {
  const std::string saved = ::testing::TempDir() + "table_wipe_transfer.json";
  const RunOutcome lwr = run_wipe("diff", {{"dmp.save", saved}});
  ASSERT_TRUE(lwr.result.status.is_ok()) << describe(lwr);
  // The file holds the adapted DMP, not the fitted one: its height weights moved the path down
  // onto the table, relative to the table's centre.
  const DmpFile file = read_dmp_file(saved);
  EXPECT_EQ(file.columns, (std::vector<std::string>{"x_table_m", "z_table_m"}));
  ASSERT_TRUE(file.periodic_initial.has_value());
  EXPECT_LT(std::abs(file.periodic_initial->y[1]), 0.01);  // wiping began at the table's height
  for (const auto& set : std::vector<std::map<std::string, std::string>>{
           {{"controller", "direct"}},
           {{"controller", "direct"}, {"table.below_m", "0.05"}},
           {{"controller", "direct"}, {"table.below_m", "0.12"}},
           {{"controller", "direct"}, {"surface.shape", "tilted"}},
           {{"controller", "velocity-resolved"}}}) {
    std::map<std::string, std::string> s = set;
    const std::string controller = s.at("controller");
    s.erase("controller");
    s["robot"] = "armar3";
    s["control.rate_hz"] = "500";
    s["periods"] = "3";
    s["dmp.from"] = saved;
    const RunOutcome armar = run_wipe(controller, s);
    SCOPED_TRACE(controller + (set.size() > 1 ? " " + std::next(set.begin())->second : ""));
    ASSERT_EQ(armar.result.cycles.size(), 3U) << describe(armar);
    for (const MetricSet& period : armar.result.cycles) {
      EXPECT_GE(period.get("contact_fraction"), 0.95) << describe(armar);
    }
    EXPECT_TRUE(armar.result.status.is_ok()) << describe(armar);
  }
  std::filesystem::remove(saved);
}

// Diff's gain is given for a 100 Hz control and scaled by the control rate (its ILWR updates
// once per tick). ARMAR-III at its 500 Hz then keeps the table from the second period and the
// force error falls to a quarter of the first period's by the sixth (measured 3.47, 0.91, 0.51,
// 0.37, 0.30, 0.25 N); unscaled, five times the updates per second diverged (37 to 47 N).
TEST(TableWipe, DiffOnArmarAtItsControlRateConverges) {
  const RunOutcome o = run_wipe("diff", {{"robot", "armar3"}, {"control.rate_hz", "500"}});
  ASSERT_EQ(o.result.cycles.size(), 6U) << describe(o);
  EXPECT_TRUE(o.result.status.is_ok()) << describe(o);
  for (std::size_t p = 1; p < o.result.cycles.size(); ++p) {
    EXPECT_GE(o.result.cycles[p].get("contact_fraction"), 0.95) << describe(o);
  }
  EXPECT_LT(o.result.cycles.back().get("force_rms_n"),
            0.25 * o.result.cycles.front().get("force_rms_n"))
      << describe(o);
}

// dmp.from names the file and says what it expected when the file is missing, is not JSON, or
// holds another DMP; "" (the default) learns from the demonstration.
TEST(TableWipe, ABadStartDmpIsRefusedNamingTheFile) {
  const std::string missing = ::testing::TempDir() + "no_such_dmp.json";
  const std::string expected =
      "(expected a periodic DMP of x and z in the `tandem dmp` JSON format, as dmp.save writes)";
  EXPECT_EQ(test::message_of([&] {
              run_wipe("direct", {{"dmp.from", missing}});
            }),
            "dmp.from: " + missing + ": cannot open file " + expected);
  const std::string garbage = ::testing::TempDir() + "table_wipe_garbage.json";
  std::ofstream(garbage) << "{\"format\": \"tandem.dmp\", \"version\": 1,";
  const std::string message = test::message_of([&] {
    run_wipe("direct", {{"dmp.from", garbage}});
  });
  EXPECT_EQ(message.rfind("dmp.from: " + garbage + ":1:", 0), 0U) << message;
  EXPECT_NE(message.find(expected), std::string::npos) << message;
  std::filesystem::remove(garbage);
}

// A sinusoidal reference force whose trough reaches zero would need the tool to pull on the table,
// which no impedance in contact can: refused naming the parameter, before the run.
TEST(TableWipe, AReferenceThatPullsIsRefused) {
  EXPECT_EQ(test::message_of([] {
              run_wipe("direct", {{"reference.shape", "sine"}, {"reference.amplitude_n", "6"}});
            }),
            "reference.amplitude_n = 6 must be below reference.force_n = 6: the sine would ask "
            "the tool to pull on the table");
  const RunOutcome o = run_wipe(
      "direct", {{"reference.shape", "sine"}, {"reference.amplitude_n", "5.5"}, {"periods", "1"}});
  EXPECT_FALSE(o.result.status.is_diverged()) << describe(o);
}

// The held sponge mesh (meshes/sponge.stl, 100 x 70 mm) keeps contact from the second period with
// every method and wipes a wider band than the 40 mm pad (measured 0.0203 against 0.0095 m^2); its
// force error floor is higher on the flat table (about 1.5 N RMS against 0.2 to 0.5 N).
TEST(TableWipe, TheHeldSpongeWipesInContact) {
  for (const char* method : {"velocity-resolved", "direct", "diff"}) {
    const RunOutcome o = run_wipe(method, {{"sponge.mesh", "true"}, {"periods", "4"}});
    SCOPED_TRACE(method);
    ASSERT_EQ(o.result.cycles.size(), 4U) << describe(o);
    for (std::size_t p = 1; p < o.result.cycles.size(); ++p) {
      EXPECT_GE(o.result.cycles[p].get("contact_fraction"), 0.95) << describe(o);
    }
    EXPECT_GT(o.result.metrics.get("wiped_area_m2"), 0.015);
  }
}

// ARMAR-III holding the sponge (issue 10): the wrist reads the table, not its hand. Two causes made
// it read about 7 N before anything touched: the sponge's weight was tared once at tick 1, while
// the hand swung towards the path's first point, and the idle left arm's joint servo chattered
// (see arm_specs()), shaking the right hand. Now the sponge's mass is the arm's load data and the
// left arm is held stably. So the approach cannot find contact before the sponge can reach the
// table (its face is 35 mm above it at the start; at 0.04 m/s that takes 0.875 s, measured 0.936 s
// with the impedance's lag), a table out of reach is never found (the run fails instead of
// wiping the air), and with Direct the sponge stays on the table from the second period on
// (measured 100 % in every period, with velocity-resolved adaptation too). What does not hold:
// the force error stays above the 2 N goal (measured 3.3 to 4.0 N RMS with Direct, 3.2 N
// velocity-resolved: the sponge's contact itself chatters, its normal force jumping between 2 and
// 20 N from one step to the next as its contact points come and go; the LWR's sponge 1.1 to 1.3
// N), and Diff at its default gain presses at about 45 N (at adapt.k_diff = 2e-4: 100 % contact
// and 3.4 N RMS); both are left out here.
TEST(TableWipe, ArmarHoldingTheSpongeFindsTheTableByTouch) {
  const std::map<std::string, std::string> armar{
      {"robot", "armar3"}, {"sponge.mesh", "true"}, {"control.rate_hz", "500"}, {"periods", "4"}};
  const RunOutcome o = run_wipe("direct", armar);
  ASSERT_EQ(o.result.cycles.size(), 4U) << describe(o);
  EXPECT_GT(o.result.metrics.get("contact_time_s"), 0.8 * 0.035 / 0.04);
  for (std::size_t p = 1; p < o.result.cycles.size(); ++p) {
    EXPECT_GE(o.result.cycles[p].get("contact_fraction"), 0.95) << describe(o);
  }
  std::map<std::string, std::string> air = armar;
  air["table.below_m"] = "0.5";
  air["periods"] = "1";
  const RunOutcome in_air = run_wipe("direct", air);
  EXPECT_NE(in_air.result.status.to_string().find("table_out_of_reach"), std::string::npos)
      << describe(in_air);
}

// The transfer with the sponge: the path the LWR learned (with its pad, Diff) replayed on ARMAR-III
// holding the sponge keeps it on the table at least 95 % of each of the first three periods
// (measured 100 % with Direct and velocity-resolved adaptation; the force error is the sponge's,
// above: 3.3 to 6.8 N RMS per period).
TEST(TableWipe, APathLearnedOnTheLwrIsReplayedOnArmarHoldingTheSponge) {
  const std::string saved = ::testing::TempDir() + "table_wipe_sponge_transfer.json";
  ASSERT_TRUE(run_wipe("diff", {{"dmp.save", saved}}).result.status.is_ok());
  for (const char* controller : {"direct", "velocity-resolved"}) {
    const RunOutcome armar = run_wipe(controller, {{"robot", "armar3"},
                                                   {"sponge.mesh", "true"},
                                                   {"control.rate_hz", "500"},
                                                   {"periods", "3"},
                                                   {"dmp.from", saved}});
    SCOPED_TRACE(controller);
    ASSERT_EQ(armar.result.cycles.size(), 3U) << describe(armar);
    for (const MetricSet& period : armar.result.cycles) {
      EXPECT_GE(period.get("contact_fraction"), 0.95) << describe(armar);
    }
  }
  std::filesystem::remove(saved);
}

// The run's controller of a coaching setting ("direct" unless it names one), taken out of it.
std::string take_controller(std::map<std::string, std::string>& set) {
  const std::string controller = set.contains("controller") ? set.at("controller") : "direct";
  set.erase("controller");
  return controller;
}

// "what k=v ..." for a failure's trace.
std::string settings_text(std::string what, const std::map<std::string, std::string>& set) {
  for (const auto& [k, v] : set) what += " " + k + "=" + v;
  return what;
}

// The settings the coaching claims are checked at: the default window, another window, 50 and
// 15 kernels, the tilted table and Diff ("controller" names the run's controller).
std::vector<std::map<std::string, std::string>> coaching_settings() {
  return {{},
          {{"coach.center_deg", "270"}, {"coach.width_deg", "90"}},
          {{"dmp.kernels", "50"}},
          {{"dmp.kernels", "15"}},
          {{"surface.shape", "tilted"}},
          {{"controller", "diff"}}};
}

// Coaching (P1 V) along x, by the tutor's push (felt only by the wrist sensor) and by the marker's
// gesture field: the learned path (the DMP's command) moves at least 5 mm inside the coached window
// (60 degrees around 90 by default; measured 11.2 mm pushed, 9.3 mm by gesture) between the period
// before coaching and the last one, and at most 10 % of that outside it beyond a guard of one
// kernel spacing (measured 5.2 % and 3.4 % at the default kernel overlap 0.6, 2.9 % and 1.9 % at
// 0.5). Beyond the defaults: another window (270 +- 45 degrees), 50 and 15 kernels (the guard is
// one spacing of each), the tilted table and Diff adaptation. The TCP's own path moves too (at
// least 5 mm inside), but it spreads past the window by the impedance's lag and ringing (measured
// 16 to 19 % outside): not asserted.
TEST(TableWipe, CoachingChangesThePathOnlyInsideTheCoachedWindow) {
  for (const char* mode : {"force", "gesture"}) {
    for (const auto& set : coaching_settings()) {
      std::map<std::string, std::string> s = set;
      const std::string controller = take_controller(s);
      s["coach.mode"] = mode;
      const RunOutcome o = run_wipe(controller, s);
      SCOPED_TRACE(settings_text(std::string(mode) + " " + controller, s));
      ASSERT_TRUE(o.result.status.is_ok()) << describe(o);
      const double inside = o.result.metrics.get("path_change_inside_m");
      const double outside = o.result.metrics.get("path_change_outside_m");
      EXPECT_GT(inside, 0.005);
      EXPECT_LE(outside, 0.1 * inside) << inside << " " << outside;
      EXPECT_GT(o.result.metrics.get("tcp_path_change_inside_m"), 0.005);
    }
  }
}

// The mean of the force coaching sensed along x over the tutor's push, relative to the push, at
// the ticks the push is above 5 N (the cos^2 bump's upper part, where friction's 1.8 N and the
// sensing's noise weigh least).
double sensed_share_of_push(const RunOutcome& o) {
  const int push = o.trace.find_column("tutor_force_x_n");
  const int sensed = o.trace.find_column("sensed_force_x_n");
  double sum = 0.0;
  int count = 0;
  for (std::size_t row = 0; row < o.trace.rows(); ++row) {
    const double p = o.trace.value(row, push);
    if (p > 5.0) {
      sum += o.trace.value(row, sensed) / p;
      ++count;
    }
  }
  return count > 0 ? sum / count : 0.0;
}

// Coaching through the joint torques (issue 10: the tutor's force "sensed only through the
// joint-torque residual or the wrist sensor"). The tutor pushes the LWR's forearm (lwr_link_4, the
// elbow, proximal to the wrist sensor) instead of its tool; with coach.sensing = torque the arm
// feels it as the TCP force that best explains its joint-torque residual and the learned path
// moves inside the coached window (measured 5.2 mm at the defaults, against 11.2 mm for the same
// push on the tool: the TCP feels 61 % of a forearm push, its dead zone takes 3 N of it) and at
// most 10 % of that outside beyond the guard (measured 3.9 % at the defaults; 0.5 to 9.0 %, the
// last with 15 kernels; 4.2 to 6.1 mm inside), over the same
// settings as the wrist's claim above. With coach.sensing = wrist the same push is not felt: the
// path moves 0.2 um inside (the metric's interpolation, below WithoutCoachingThePathRepeats' 2e-5
// m), so it is the residual that senses it. Gesture coaching does not sense forces: coach.sensing
// is refused there (below).
TEST(TableWipe, CoachingByAPushOnTheForearmIsFeltThroughTheJointTorques) {
  for (const auto& set : coaching_settings()) {
    std::map<std::string, std::string> s = set;
    const std::string controller = take_controller(s);
    s["coach.mode"] = "force";
    s["coach.push_link"] = "forearm";
    s["coach.sensing"] = "torque";
    const RunOutcome o = run_wipe(controller, s);
    SCOPED_TRACE(settings_text(controller, s));
    ASSERT_TRUE(o.result.status.is_ok()) << describe(o);
    const double inside = o.result.metrics.get("path_change_inside_m");
    const double outside = o.result.metrics.get("path_change_outside_m");
    EXPECT_GT(inside, 0.003);
    EXPECT_LE(outside, 0.1 * inside) << inside << " " << outside;
    if (set.empty()) {
      s["coach.sensing"] = "wrist";
      const RunOutcome blind = run_wipe(controller, s);
      ASSERT_TRUE(blind.result.status.is_ok()) << describe(blind);
      EXPECT_LT(blind.result.metrics.get("path_change_inside_m"), 2e-5);
      EXPECT_LT(blind.result.metrics.get("path_change_inside_m"), 0.01 * inside);
    }
  }
}

// What coaching senses of the tutor's push along x, against the push (the trace's
// sensed_force_x_n over tutor_force_x_n where the push exceeds 5 N). A push on the tool: the wrist
// and the joint torques both read it whole (measured 1.02 and 1.01; the wrist reads the tool's
// inertia too, the residual does not, so both carry the table's friction, 0.3 x 6 N at most,
// about 0.1 of the push there: +-0.1). On the forearm: the joint torques give 61 % of it (the J^T
// least squares maps an elbow push to a force along the forearm, 72 % along x at the start
// posture, dynamics_test; the wiping postures and the friction move it: +-0.1 around the
// measured 0.61); the wrist 3 % (the tool's inertia as the arm is shoved; below 0.1). The paths
// agree: for a push on the tool the two sensings move the path inside the window alike (11.1 and
// 11.2 mm, within 5 %).
TEST(TableWipe, TheJointTorquesFeelAForearmPushTheWristDoesNot) {
  std::map<std::string, double> share;
  std::map<std::string, double> inside;
  for (const char* sensing : {"wrist", "torque"}) {
    for (const char* link : {"tool", "forearm"}) {
      const RunOutcome o = run_wipe(
          "direct",
          {{"coach.mode", "force"}, {"coach.sensing", sensing}, {"coach.push_link", link}});
      ASSERT_TRUE(o.result.status.is_ok()) << describe(o);
      const std::string key = std::string(sensing) + " " + link;
      share[key] = sensed_share_of_push(o);
      inside[key] = o.result.metrics.get("path_change_inside_m");
    }
  }
  EXPECT_NEAR(share["wrist tool"], 1.0, 0.1);
  EXPECT_NEAR(share["torque tool"], 1.0, 0.1);
  EXPECT_NEAR(share["torque forearm"], 0.61, 0.1);
  EXPECT_LT(std::abs(share["wrist forearm"]), 0.1);
  EXPECT_NEAR(inside["torque tool"], inside["wrist tool"], 0.05 * inside["wrist tool"]);
  for (const auto& [key, value] : share) {
    std::printf("%s: sensed %.3f of the push, path moved %.4f m inside\n", key.c_str(), value,
                inside[key]);
  }
}

// On ARMAR-III (its right forearm, right_underarm_link, pushed at its centre of mass; 500 Hz
// control) the joint torques feel the push too (measured 1.05 of it along x: the TCP's least-
// squares equivalent of a push on ARMAR's forearm is about the push) and the wrist does not (the
// path moves 0.04 um). What does not hold at the default 3 N dead zone: after the window, as the
// pushed arm swings back, the residual reads 3 to 4 N of the hand's contact along x where the
// wrist reads less, and the path moves 12.6 % of its inside change outside (5.0 % with the wrist
// and a push on the tool). A 4 N dead zone holds it: measured 42 mm inside, 8.3 % outside.
TEST(TableWipe, ArmarFeelsAPushOnItsForearmThroughItsJointTorques) {
  std::map<std::string, std::string> s{{"robot", "armar3"},         {"control.rate_hz", "500"},
                                       {"coach.mode", "force"},     {"coach.push_link", "forearm"},
                                       {"coach.sensing", "torque"}, {"coach.dead_zone_n", "4"}};
  const RunOutcome o = run_wipe("direct", s);
  ASSERT_TRUE(o.result.status.is_ok()) << describe(o);
  const double inside = o.result.metrics.get("path_change_inside_m");
  EXPECT_GT(inside, 0.005);
  EXPECT_LE(o.result.metrics.get("path_change_outside_m"), 0.1 * inside);
  s["coach.sensing"] = "wrist";
  const RunOutcome blind = run_wipe("direct", s);
  ASSERT_TRUE(blind.result.status.is_ok()) << describe(blind);
  EXPECT_LT(blind.result.metrics.get("path_change_inside_m"), 2e-5);
}

// coach.sensing and coach.push_link belong to the tutor's push: set without it, they are refused
// naming themselves.
TEST(TableWipe, PushSettingsWithoutAPushAreRefused) {
  EXPECT_EQ(test::message_of([] {
              run_wipe("direct", {{"coach.mode", "gesture"}, {"coach.sensing", "torque"}});
            }),
            "coach.sensing = torque senses the tutor's push of coach.mode = force; got "
            "coach.mode = gesture");
  EXPECT_EQ(test::message_of([] {
              run_wipe("direct", {{"coach.push_link", "forearm"}});
            }),
            "coach.push_link = forearm places the tutor's push of coach.mode = force; got "
            "coach.mode = none");
  const std::string message = test::message_of([] {
    run_wipe("direct", {{"coach.sensing", "joints"}});
  });
  EXPECT_NE(message.find("coach.sensing"), std::string::npos) << message;
}

// Without a tutor the learned path along x does not change (only the height adapts): the x weights
// are untouched and the DMP repeats its period. What is left is the metric's linear interpolation
// of the path between 10 ms samples at the phase bins' centres, at most A (3 Omega)^2 dt^2 / 8 =
// 2e-5 m for the third harmonic (measured 0.8 um). The TCP's path repeats within 0.5 mm (measured
// 0.18 mm: friction and the height's adaptation).
TEST(TableWipe, WithoutCoachingThePathRepeats) {
  const RunOutcome o = run_wipe("direct");
  EXPECT_LT(o.result.metrics.get("path_change_inside_m"), 2e-5);
  EXPECT_LT(o.result.metrics.get("path_change_outside_m"), 2e-5);
  EXPECT_LT(o.result.metrics.get("tcp_path_change_outside_m"), 5e-4);
}

// Coaching needs the period before it (the reference) and an uncoached last period; the guard band
// of the metric is at most one kernel spacing.
TEST(TableWipe, CoachingWithoutAnUncoachedLastPeriodIsRefused) {
  EXPECT_EQ(test::message_of([] {
              run_wipe(
                  "direct",
                  {{"coach.mode", "force"}, {"coach.first_period", "3"}, {"coach.periods", "3"}});
            }),
            "coach.first_period = 3 and coach.periods = 3 must leave the last of periods = 6 "
            "uncoached (the path's change is measured there)");
  const std::string message = test::message_of([] {
    run_wipe("direct", {{"coach.mode", "gesture"}, {"metric.guard_kernels", "1.5"}});
  });
  EXPECT_NE(message.find("metric.guard_kernels"), std::string::npos) << message;
}

// The moving marker and the tutor's pushes, wrist-sensed or through the joint torques, are as
// deterministic as the rest: the same seed gives the same trace.
TEST(TableWipe, CoachedRunsRepeatByteForByte) {
  for (const char* mode : {"force", "gesture", "torque"}) {
    std::map<std::string, std::string> set{{"coach.mode", mode},
                                           {"periods", "3"},
                                           {"coach.first_period", "1"},
                                           {"coach.periods", "1"}};
    if (std::string_view(mode) == "torque") {
      set["coach.mode"] = "force";
      set["coach.sensing"] = "torque";
      set["coach.push_link"] = "forearm";
    }
    EXPECT_EQ(run_wipe("direct", set, 3).trace.to_csv(), run_wipe("direct", set, 3).trace.to_csv());
  }
}

// A sinusoidal reference (P1 Fig 5) at the default 25 kernels: Direct tracks it with an RMS error
// below 20 % of its amplitude (measured 0.17 N whatever the amplitude and frequency: 1.5, 2, 3 N
// on 6 N, 4 N on 10 N, 2 N at 0.2, 0.3 and 0.4 Hz, seeds 1 and 2: 4 to 12 %). What is left is a
// floor that does not depend on the reference: the learned x path's basis ripple at N Omega (25
// kernels x 0.25 Hz = 6.2 Hz) shakes the pad on the table. The kernels' overlap `dmp.overlap`
// (0.6, where neighbours cross) sets it: at 0.5 it was 0.43 N (21 % of 2 N), at 0.7 0.05 N, but
// wider kernels spread Direct's and Diff's adaptation over more of the path and at 0.7 Diff is no
// longer the best on the tilted table (0.045 against Direct's 0.038 N at 10 degrees). Where it
// stops holding: amplitudes below about 0.9 N (1 N: 0.18 N, 18 %).
TEST(TableWipe, DirectTracksASinusoidalReferenceAtTheDefaultKernels) {
  for (const auto& [amplitude, force, frequency] :
       std::vector<std::tuple<const char*, const char*, const char*>>{{"2", "6", "0.25"},
                                                                      {"1.5", "6", "0.25"},
                                                                      {"3", "6", "0.25"},
                                                                      {"4", "10", "0.25"},
                                                                      {"2", "6", "0.2"},
                                                                      {"2", "6", "0.4"},
                                                                      {"1", "6", "0.25"}}) {
    const RunOutcome o = run_wipe("direct", {{"reference.shape", "sine"},
                                             {"reference.amplitude_n", amplitude},
                                             {"reference.force_n", force},
                                             {"demo.frequency_hz", frequency}});
    SCOPED_TRACE(std::string(amplitude) + " N on " + force + " N at " + frequency + " Hz");
    ASSERT_TRUE(o.result.status.is_ok()) << describe(o);
    EXPECT_LT(o.result.metrics.get("force_rms_n"), 0.2 * std::stod(amplitude)) << describe(o);
  }
}

// The cause of the floor, shown at the narrower kernels of overlap 0.5 where it is largest: it
// halves with the path's amplitude (the ripple is a fixed fraction of the path), it is there with
// a constant reference too, and wider kernels (the default 0.6) lower it.
TEST(TableWipe, TheForceFloorScalesWithThePathsAmplitude) {
  const std::map<std::string, std::string> sine{{"reference.shape", "sine"},
                                                {"dmp.overlap", "0.5"}};
  std::map<std::string, std::string> half = sine;
  half["demo.amplitude_m"] = "0.04";
  std::map<std::string, std::string> constant = sine;
  constant.erase("reference.shape");
  const double full_n = run_wipe("direct", sine).result.metrics.get("force_rms_n");
  const double half_n = run_wipe("direct", half).result.metrics.get("force_rms_n");
  const double constant_n = run_wipe("direct", constant).result.metrics.get("force_rms_n");
  // Measured 0.43, 0.21 and 0.46 N: a ratio of 0.48; 0.35 to 0.65 leaves room for the
  // harmonics, which do not scale exactly.
  EXPECT_GT(half_n / full_n, 0.35);
  EXPECT_LT(half_n / full_n, 0.65);
  EXPECT_NEAR(constant_n, full_n, 0.15 * full_n);
  // Measured 0.17 N at the default overlap.
  const double wider_n =
      run_wipe("direct", {{"reference.shape", "sine"}}).result.metrics.get("force_rms_n");
  EXPECT_LT(wider_n, 0.6 * full_n);
}

}  // namespace
}  // namespace tandem
