// The `carpet-carry` task: two ARMAR-IIIs carry a soft carpet runner from a side table to a
// target table, each robot under its own controller, coupled only through the peer channel by
// virtual springs on the hands' distance and height (report 2.1). Uncoupled, the second robot's
// demonstration lets the carpet sag and tilt while it is carried; the springs' feedback takes
// most of that away and ILC the rest over epochs, and the carpet lands on its target.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/task_registry.hpp"

namespace tandem {
namespace {

RunOutcome run_carpet(const std::string& controller,
                      const std::map<std::string, std::string>& set = {}, std::uint64_t seed = 1) {
  const TaskRegistry registry = make_builtin_registry();
  const Task& task = registry.get("carpet-carry");
  std::vector<ParamOverride> overrides;
  for (const auto& [name, value] : set) overrides.push_back(parse_set_argument(name + "=" + value));
  return run_task(task, controller, resolve_params(task.describe(), overrides), seed);
}

// One epoch of a controller (an uncoupled or feedback controller learns nothing: every epoch
// repeats the first), run once for the tests that share it.
const RunOutcome& one_epoch(const std::string& controller) {
  static std::map<std::string, RunOutcome> runs;
  auto it = runs.find(controller);
  if (it == runs.end())
    it = runs.emplace(controller, run_carpet(controller, {{"epochs", "1"}})).first;
  return it->second;
}

std::string describe(const RunOutcome& o) {
  std::string s =
      o.result.status.to_string() + ", per epoch (placement m, yaw deg, distance rms m):";
  for (const MetricSet& m : o.result.cycles) {
    s.append(" (")
        .append(std::to_string(m.get("placement_error_m")))
        .append(", ")
        .append(std::to_string(m.get("yaw_error_deg")))
        .append(", ")
        .append(std::to_string(m.get("distance_error_rms_m")))
        .append(")");
  }
  return s;
}

// ILC over 4 epochs: every epoch grasps both ends, keeps the carpet off the floor and sets it
// down within the goal's 3 cm and 3 degrees of the target (measured: 4 mm and 0.5 degrees; the
// carpet's centre is the mean of its nodes, the lowered hands land it flat). The learned coupling
// cuts the hands' distance error to under a quarter of the first epoch's, which is the springs'
// feedback alone (measured 0.034 m to 0.0033 m), monotonically.
TEST(CarpetCarry, IlcPlacesTheCarpetWithinGoalAndNeverTouchesTheFloor) {
  const RunOutcome o = run_carpet("ilc", {{"epochs", "4"}});
  ASSERT_EQ(o.result.cycles.size(), 4U) << describe(o);
  EXPECT_EQ(o.result.plant, Plant::kBullet);
  EXPECT_TRUE(o.result.status.is_ok()) << describe(o);
  for (const MetricSet& m : o.result.cycles) {
    EXPECT_EQ(m.get("grasped"), 1.0);
    EXPECT_EQ(m.get("carpet_touched_floor"), 0.0);
    EXPECT_LE(m.get("placement_error_m"), 0.03) << describe(o);
    EXPECT_LE(m.get("yaw_error_deg"), 3.0) << describe(o);
    // Carried, the carpet's lowest node stays above the tables' height (0.75 m).
    EXPECT_GT(m.get("min_clearance_m"), 0.75);
  }
  EXPECT_EQ(o.result.metrics.get("carpet_touched_floor"), 0.0);
  const double first = o.result.cycles.front().get("distance_error_rms_m");
  EXPECT_LT(o.result.metrics.get("distance_error_rms_m"), 0.25 * first) << describe(o);
  for (std::size_t e = 1; e < o.result.cycles.size(); ++e) {
    EXPECT_LT(o.result.cycles[e].get("distance_error_rms_m"),
              o.result.cycles[e - 1].get("distance_error_rms_m"))
        << describe(o);
  }
  // Learned, the hands fight each other less through the carpet: the height difference and the
  // peak force at the carpet's ends fall too (measured 0.019 m to 0.0029 m, 59 N to 36 N).
  EXPECT_LT(o.result.metrics.get("height_diff_rms_m"),
            0.5 * o.result.cycles.front().get("height_diff_rms_m"));
  EXPECT_LT(o.result.metrics.get("peak_anchor_force_n"),
            o.result.cycles.front().get("peak_anchor_force_n"));
  // ILC's first trial has nothing learned yet: it is the springs' feedback, bit for bit.
  EXPECT_EQ(o.result.cycles.front().get("distance_error_rms_m"),
            one_epoch("fb").result.metrics.get("distance_error_rms_m"));
}

// Uncoupled, the second robot's demonstration holds its end 12 cm closer and 8 cm higher during
// the carry: the hands' distance misses the springs' rest by more than 3 times what the springs'
// feedback leaves (measured 0.108 m against 0.031 m, 3.45 times), and the uncoupled run misses the
// distance goal while the coupled one meets it.
TEST(CarpetCarry, UncoupledHasThreeTimesTheDistanceErrorOfFeedback) {
  const RunOutcome& uncoupled = one_epoch("uncoupled");
  const RunOutcome& fb = one_epoch("fb");
  const double u = uncoupled.result.metrics.get("distance_error_rms_m");
  const double f = fb.result.metrics.get("distance_error_rms_m");
  EXPECT_GE(u, 3.0 * f) << describe(uncoupled) << " / " << describe(fb);
  EXPECT_GT(uncoupled.result.metrics.get("height_diff_rms_m"),
            3.0 * fb.result.metrics.get("height_diff_rms_m"));
  EXPECT_EQ(uncoupled.result.status.to_string().rfind("failed:distance_error_rms_m", 0), 0U)
      << describe(uncoupled);
  EXPECT_TRUE(fb.result.status.is_ok()) << describe(fb);
}

// The same seed gives the same trace, byte for byte, the channel's drops included.
TEST(CarpetCarry, SameSeedSameTrace) {
  const std::map<std::string, std::string> set{{"epochs", "1"}, {"channel.drop_rate", "0.1"}};
  const RunOutcome a = run_carpet("ilc", set, 3);
  const RunOutcome b = run_carpet("ilc", set, 3);
  EXPECT_GT(a.trace.rows(), 0U);
  EXPECT_EQ(a.trace.to_csv(), b.trace.to_csv());
}

// 20 ms of latency and one message in ten lost: the controllers extrapolate the peer's hand over
// the message's age, and ILC still places the carpet and cuts the distance error below half of
// the first epoch's within 3 epochs (measured 0.034 m to 0.0062 m).
TEST(CarpetCarry, IlcPlacesTheCarpetOverALateLossyChannel) {
  const RunOutcome o = run_carpet(
      "ilc", {{"epochs", "3"}, {"channel.latency_s", "0.02"}, {"channel.drop_rate", "0.1"}});
  EXPECT_TRUE(o.result.status.is_ok()) << describe(o);
  EXPECT_LE(o.result.metrics.get("placement_error_m"), 0.03) << describe(o);
  EXPECT_LT(o.result.metrics.get("distance_error_rms_m"),
            0.5 * o.result.cycles.front().get("distance_error_rms_m"))
      << describe(o);
}

// A side table too low for the hands (0.4 m): the hands never reach their bars, the carpet stays
// where it lay, and the run ends failed, naming the grasp, without a crash.
TEST(CarpetCarry, BarsOutOfTheHandsReachEndFailedNamingTheGrasp) {
  const RunOutcome o = run_carpet("ilc", {{"epochs", "1"}, {"table.height_m", "0.4"}});
  EXPECT_EQ(o.result.status.to_string(), "failed:grasped 0 < 1 (grasp.tolerance_m)") << describe(o);
  EXPECT_EQ(o.result.metrics.get("carpet_touched_floor"), 0.0);
}

// object=table: the two robots carry the 15 kg table (meshes/table.obj) from where it stands to
// its target pose on the floor. With ILC every epoch sets it within the goal's 3 cm and 3 degrees
// and standing (measured, seed 1: 1.4, 1.6, 1.2, 2.4 cm; 1.97, 2.54, 0.91, 0.95 degrees; the
// learned height coupling moves the placement by up to 2 cm, so the margin is thinnest there).
TEST(CarpetCarry, IlcSetsTheTableAtItsTargetPose) {
  const RunOutcome o = run_carpet("ilc", {{"object", "table"}, {"epochs", "4"}});
  ASSERT_EQ(o.result.cycles.size(), 4U);
  EXPECT_TRUE(o.result.status.is_ok()) << o.result.status.to_string();
  for (const MetricSet& m : o.result.cycles) {
    EXPECT_EQ(m.get("grasped"), 1.0);
    EXPECT_LE(m.get("placement_error_m"), 0.03);
    EXPECT_LE(m.get("placement_yaw_error_deg"), 3.0);
    // Set down on its legs: its top level to a tenth of a degree.
    EXPECT_LE(m.get("table_tilt_deg"), 0.1);
    EXPECT_FALSE(m.contains("yaw_error_deg"));
  }
}

// A table target beyond the platforms' 5 m range is refused before the run, naming the target
// parameters and the limit (no carpet length: there is no carpet).
TEST(CarpetCarry, OutOfReachTableTargetIsRefusedNamingTheLimit) {
  std::string message = "no InputError";
  try {
    run_carpet("ilc", {{"object", "table"}, {"target.x_m", "5"}});
  } catch (const InputError& e) {
    message = e.what();
  }
  EXPECT_EQ(message.rfind("target out of reach: a platform would drive to (", 0), 0U) << message;
  EXPECT_NE(message.find("beyond its joints' range of 5 m (target.x_m 5, target.y_m 1.5)"),
            std::string::npos)
      << message;
}

std::string describe_human(const RunOutcome& o) {
  std::string s = o.result.status.to_string() + ", per epoch (placement m, interaction rms N):";
  for (const MetricSet& m : o.result.cycles) {
    s.append(" (")
        .append(std::to_string(m.get("placement_error_m")))
        .append(", ")
        .append(std::to_string(m.get("interaction_force_rms_n")))
        .append(")");
  }
  return s;
}

// partner=human: a simulated person holds the second end (0.3 s late, carrying in 3.6 s instead
// of the robot's 4 s, 2 mm of tremor); the robot hears nothing and yields to its wrist's
// interaction force by admittance, learning it over epochs. The interaction force falls (measured
// 8.3, 5.4, 4.9, 4.1 N: the tremor and the carpet's real tension, which its planned sag does
// not give exactly, are what is left) and every epoch places the carpet within the 5 cm goal
// (measured 3.5 to 3.9 cm: the learned offset holds the carpet tauter than planned).
TEST(CarpetCarry, WithAPersonTheInteractionForceFallsAndTheCarpetIsPlaced) {
  const RunOutcome o = run_carpet("ilc", {{"partner", "human"}, {"epochs", "4"}});
  ASSERT_EQ(o.result.cycles.size(), 4U) << describe_human(o);
  EXPECT_TRUE(o.result.status.is_ok()) << describe_human(o);
  for (std::size_t e = 1; e < o.result.cycles.size(); ++e) {
    EXPECT_LT(o.result.cycles[e].get("interaction_force_rms_n"),
              o.result.cycles[e - 1].get("interaction_force_rms_n"))
        << describe_human(o);
  }
  EXPECT_LT(o.result.metrics.get("interaction_force_rms_n"),
            0.6 * o.result.cycles.front().get("interaction_force_rms_n"))
      << describe_human(o);
  for (const MetricSet& m : o.result.cycles) {
    EXPECT_LE(m.get("placement_error_m"), 0.05) << describe_human(o);
    EXPECT_EQ(m.get("carpet_touched_floor"), 0.0);
  }
}

// The table with a person: set within the 5 cm goal in every epoch (measured 1.2 to 1.8 cm, within
// 1.9 degrees), and the interaction force falls over the epochs (measured 27.3, 25.7, 23.9, 15.9
// N); so it does with the person 0.6 s late (25.3, 17.0, 11.8, 8.4 N) and with a 10 kg table
// (16.0, 13.8, 10.4, 7.8 N). Before the arms had their null-space posture term the elbows
// wandered into their limits and the force did not fall (13.5 to 17.7 N).
TEST(CarpetCarry, WithAPersonTheTableIsSetAndTheInteractionForceFalls) {
  for (const auto& [name, value] : std::vector<std::pair<std::string, std::string>>{
           {"human.delay_s", "0.3"}, {"human.delay_s", "0.6"}, {"table.mass_kg", "10"}}) {
    const RunOutcome o = run_carpet(
        "ilc", {{"partner", "human"}, {"object", "table"}, {"epochs", "4"}, {name, value}});
    EXPECT_TRUE(o.result.status.is_ok()) << name << " " << value << ": " << describe_human(o);
    for (std::size_t e = 0; e < o.result.cycles.size(); ++e) {
      const MetricSet& m = o.result.cycles[e];
      EXPECT_LE(m.get("placement_error_m"), 0.05)
          << name << " " << value << ": " << describe_human(o);
      EXPECT_LE(m.get("placement_yaw_error_deg"), 3.0) << describe_human(o);
      EXPECT_GT(m.get("min_clearance_m"), 0.05) << describe_human(o);
      if (e > 0) {
        EXPECT_LT(m.get("interaction_force_rms_n"),
                  o.result.cycles[e - 1].get("interaction_force_rms_n"))
            << name << " " << value << ": " << describe_human(o);
      }
    }
  }
}

// The table's mass, 5 to 25 kg, with a robot partner: every epoch sets it within 3 cm and 3
// degrees (measured at 5 / 10 / 25 kg: at most 0.4 / 1.2 / 1.9 cm and 0.94 / 2.05 / 0.50
// degrees). Where it stops: at 30 kg the first epochs miss by 4.1 and 4.7 cm, and from 20 kg on
// the arms no longer lift the table's legs off the floor (`min_clearance_m` about 0: it is
// dragged), which no goal checks yet (README).
TEST(CarpetCarry, IlcSetsTheTableForMassesFromFiveToTwentyFiveKilograms) {
  for (const char* mass : {"5", "10", "25"}) {
    const RunOutcome o =
        run_carpet("ilc", {{"object", "table"}, {"epochs", "4"}, {"table.mass_kg", mass}});
    EXPECT_TRUE(o.result.status.is_ok()) << mass << " kg: " << o.result.status.to_string();
    for (const MetricSet& m : o.result.cycles) {
      EXPECT_LE(m.get("placement_error_m"), 0.03) << mass << " kg";
      EXPECT_LE(m.get("placement_yaw_error_deg"), 3.0) << mass << " kg";
      EXPECT_LE(m.get("table_tilt_deg"), 0.1) << mass << " kg";
    }
  }
}

// The person's tremor comes from the run's seed: the same seed gives the same trace byte for
// byte, another seed another one.
TEST(CarpetCarry, WithAPersonSameSeedSameTraceOtherSeedOtherTrace) {
  const std::map<std::string, std::string> set{{"epochs", "1"}, {"partner", "human"}};
  const RunOutcome a = run_carpet("ilc", set, 3);
  const RunOutcome b = run_carpet("ilc", set, 3);
  const RunOutcome other = run_carpet("ilc", set, 4);
  EXPECT_GT(a.trace.rows(), 0U);
  EXPECT_EQ(a.trace.to_csv(), b.trace.to_csv());
  EXPECT_NE(a.trace.to_csv(), other.trace.to_csv());
}

std::string refusal(const std::map<std::string, std::string>& set) {
  try {
    run_carpet("ilc", set);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

// A carpet longer than the robots can hold and a target table beyond the platforms' reach are
// refused before the run, naming the parameter and its limit.
TEST(CarpetCarry, OutOfReachScenariosAreRefusedNamingTheLimit) {
  // Lifted 0.3 m and held 0.03 m short, a carpet may sag 0.225 m: L <= 8 sag^2 / (3 slack).
  EXPECT_EQ(refusal({{"carpet.length_m", "6"}}),
            "carpet.length_m must be at most 4.5 m, got 6: longer than the robots can hold (held "
            "0.03 m slack (spring.slack_m) and lifted 0.3 m (demo.lift_m), its middle would sag "
            "onto the tables)");
  const std::string target = refusal({{"target.x_m", "5"}});
  EXPECT_EQ(target.rfind("target out of reach: a platform would drive to (", 0), 0U) << target;
  EXPECT_NE(target.find("beyond its joints' range of 5 m (target.x_m 5"), std::string::npos)
      << target;
  // 3 m along x in the 4 s carry: the first robot's platform would need 1.48 m/s on an axis
  // limited to 1 m/s.
  EXPECT_EQ(refusal({{"target.x_m", "3"}}),
            "phase.carry_s must be at least 6.6 s for this target, got 4: robot 'armar_a' would "
            "drive platform_x at 1.48 m/s, beyond 90 % of its limit of 1 m/s (target.x_m 3, "
            "target.y_m 1.5, target.yaw_deg -15)");
  // A quarter turn sweeps the first robot through the side table's end.
  const std::string path = refusal({{"target.yaw_deg", "90"}, {"phase.carry_s", "7"}});
  EXPECT_EQ(path.rfind("target out of reach: robot 'armar_a' would drive its platform into the "
                       "side table on the way",
                       0),
            0U)
      << path;
}

}  // namespace
}  // namespace tandem
