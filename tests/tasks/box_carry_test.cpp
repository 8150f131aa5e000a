// The `box-carry` task: ARMAR-III carries a box with two arms, each under its own controller,
// coupled only through the peer channel and learning the coupling over epochs with ILC (report
// 2.1, Fig 2.2). Uncoupled, the demonstrations' height offset tilts the box; the spring feedback
// alone leaves part of it; ILC levels the box within a few epochs, also over a late, lossy
// channel and for other boxes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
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

// What refusing a scenario says: the InputError's message, or "no error" when it runs.
std::string message(const std::map<std::string, std::string>& set) {
  try {
    run_box("ilc", set);
  } catch (const InputError& e) {
    return std::string(e.what());
  }
  return std::string("no error");
}

// Every epoch runs in a freshly built world, so an uncoupled controller, which learns nothing,
// repeats its first epoch exactly; the demonstrations' 16 cm height offset tilts the box by more
// than 5 degrees at the end of the carry (measured 6.68: the welds and the wrists' rotational
// stiffness take part of the offset), and their 2 cm distance offset strains it (the wrists read
// the hands pulling it apart, a negative squeeze; measured -14.1 N).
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
  EXPECT_LT(o.result.metrics.get("internal_force_n"), -10.0);
  EXPECT_EQ(o.result.metrics.get("epochs_to_converge"), 9.0);
  EXPECT_EQ(o.result.status.to_string().rfind("failed:tilt_deg", 0), 0U) << describe(o);
}

// ILC's first trial has nothing learned yet: it is the spring feedback alone, bit for bit. The
// feedback takes part of the tilt away but misses the goal; ILC reaches 1 degree within the 8
// epochs (measured: epoch 4), and after the second epoch the final tilt never climbs back above
// the second epoch's (measured 2.37, 1.44, 0.83, 0.48, 0.36, 0.25, 0.18 from epoch 2).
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
}

// RRILC learns within the epoch as well (P3: recursive regression updates every sample), so it
// levels the box in fewer epochs than ILC (measured: epoch 2 against 4) and stays level.
TEST(BoxCarry, RrilcConvergesInFewerEpochsThanIlc) {
  const RunOutcome& ilc = default_run("ilc");
  const RunOutcome& rrilc = default_run("rrilc");
  EXPECT_TRUE(rrilc.result.status.is_ok()) << describe(rrilc);
  EXPECT_LT(rrilc.result.metrics.get("epochs_to_converge"),
            ilc.result.metrics.get("epochs_to_converge"))
      << describe(rrilc) << " / " << describe(ilc);
  // Learning within the first epoch already takes part of the feedback's tilt away.
  EXPECT_LT(rrilc.result.cycles.front().get("tilt_deg"), ilc.result.cycles.front().get("tilt_deg"));
  EXPECT_EQ(rrilc.result.metrics.get("box_dropped_any_epoch"), 0.0);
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

// ILC assumes each trial starts alike. Placed again by hand each epoch, up to 5 mm off along x
// and y (uniform, seeded), the box still behaves as the claims say over seeds 1 to 3: uncoupled
// it tilts (measured 6.64 +- 0.10 degrees over seeds 1-5), ILC reaches 1 degree at epoch 4 with
// the final tilt never above the second epoch's, RRILC at epoch 2, none drops it. Where it stops
// holding (README): the bowl's ILC is no longer monotone and the friction grasp of a 0.26 m box
// turns in the palms.
TEST(BoxCarry, TheClaimsHoldWithTheBoxPlacedAgainEachEpoch) {
  for (const std::uint64_t seed : {1U, 2U, 3U}) {
    const std::map<std::string, std::string> noise = {{"box.place_noise_m", "0.005"}};
    const RunOutcome uncoupled = run_box("uncoupled", noise, seed);
    const RunOutcome ilc = run_box("ilc", noise, seed);
    const RunOutcome rrilc = run_box("rrilc", noise, seed);
    const std::string what = "seed " + std::to_string(seed) + ": ";
    for (const MetricSet& m : uncoupled.result.cycles) EXPECT_GE(m.get("tilt_deg"), 5.0) << what;
    EXPECT_LE(ilc.result.metrics.get("epochs_to_converge"), 8.0) << what << describe(ilc);
    const std::vector<double> t = tilts(ilc);
    for (std::size_t e = 2; e < t.size(); ++e) EXPECT_LE(t[e], t[1]) << what << describe(ilc);
    EXPECT_LT(rrilc.result.metrics.get("epochs_to_converge"),
              ilc.result.metrics.get("epochs_to_converge"))
        << what << describe(rrilc);
    EXPECT_EQ(ilc.result.metrics.get("box_dropped_any_epoch"), 0.0) << what;
    EXPECT_EQ(rrilc.result.metrics.get("box_dropped_any_epoch"), 0.0) << what;
    // The placements differ from seed to seed and from epoch to epoch.
    EXPECT_NE(uncoupled.result.cycles[0].get("tilt_deg"),
              uncoupled.result.cycles[1].get("tilt_deg"))
        << what;
  }
}

// 20 ms of latency and one message in ten lost: the controllers extrapolate the peer's hand
// and ILC (measured: epoch 4) and RRILC (epoch 2) still level the box within 10 epochs.
TEST(BoxCarry, LearnersConvergeOverALateLossyChannel) {
  for (const char* controller : {"ilc", "rrilc"}) {
    const RunOutcome o =
        run_box(controller,
                {{"channel.latency_s", "0.02"}, {"channel.drop_rate", "0.1"}, {"epochs", "10"}});
    SCOPED_TRACE(controller);
    EXPECT_TRUE(o.result.status.is_ok()) << describe(o);
    EXPECT_LE(o.result.metrics.get("epochs_to_converge"), 10.0) << describe(o);
    EXPECT_EQ(o.result.metrics.get("box_dropped_any_epoch"), 0.0);
  }
}

// Narrower and wider boxes than the default 0.30 m, between the library's widths (0.24, 0.30,
// 0.40), and a heavier one (3.5 kg instead of 2): the Gaussian process over the library gives
// the DMPs, and ILC still levels the box within the 8 epochs without dropping it (measured:
// converged at epochs 5, 3 and 4).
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

// The library's Gaussian process generalizes: at a width it was not fitted on (0.34 m, between
// 0.30 and 0.40), its DMPs roll out within 5 mm of DMPs fitted to that width's own
// demonstration (uncoupled, the desired TCP is the DMP's rollout alone). The grasp points of the
// two widths are 2 x 2 cm apart; a process that ignored the width would miss by 2 cm.
TEST(BoxCarry, LibraryDmpsMatchDmpsFittedForTheWidth) {
  const std::map<std::string, std::string> one{{"box.width_m", "0.34"}, {"epochs", "1"}};
  std::map<std::string, std::string> fit = one;
  fit["dmp.source"] = "fit";
  const RunOutcome library = run_box("uncoupled", one);
  const RunOutcome fitted = run_box("uncoupled", fit);
  ASSERT_EQ(library.trace.rows(), fitted.trace.rows());
  double worst_m = 0.0;
  for (const char* column : {"right_desired_x_m", "right_desired_y_m", "right_desired_z_m",
                             "left_desired_x_m", "left_desired_y_m", "left_desired_z_m"}) {
    const int a = library.trace.find_column(column);
    const int b = fitted.trace.find_column(column);
    ASSERT_GE(a, 0);
    for (std::size_t row = 0; row < library.trace.rows(); ++row) {
      worst_m =
          std::max(worst_m, std::abs(library.trace.value(row, a) - fitted.trace.value(row, b)));
    }
  }
  EXPECT_LT(worst_m, 0.005);
}

// Squeezed between the palms (no weld), the box is held by friction alone: palm (1.0) and box
// (0.6) grip at 0.6 (Bullet multiplies them) and each palm presses twice what friction needs for
// the weight, at least 30 N. A friction grasp only holds while both palms lie flat on the sides,
// and ARMAR-III cannot keep its right palm flat beyond a 0.144 m sideways carry, so the friction
// scenarios carry 0.1 m. Uncoupled, the second arm's demonstration lifts its hand 16 cm higher:
// far more shear than friction can take, so the box turns in the palms (measured 30 degrees; with
// a 3 cm squeeze it fell out, on its side). The epoch ends failed, never ok.
std::map<std::string, std::string> friction(std::map<std::string, std::string> set = {}) {
  set.emplace("grasp.mode", "friction");
  set.emplace("carry.y_m", "0.1");
  return set;
}

TEST(BoxCarry, UncoupledArmsShearTheBoxInAFrictionGrasp) {
  const RunOutcome o = run_box("uncoupled", friction({{"epochs", "1"}}));
  EXPECT_FALSE(o.result.status.is_ok()) << describe(o);
  EXPECT_TRUE(o.result.metrics.get("box_dropped") == 1.0 || o.result.metrics.get("tilt_deg") > 5.0)
      << describe(o);
  const int z = o.trace.find_column("box_z_m");
  ASSERT_GE(z, 0);
  const double start_z = o.trace.value(0, z);
  double top_z = start_z;
  for (std::size_t row = 0; row < o.trace.rows(); ++row) {
    top_z = std::max(top_z, o.trace.value(row, z));
  }
  EXPECT_GT(top_z - start_z, 0.03) << "the palms lifted the box";
}

// Coupled, the spring brings the hands level and ILC learns it over the epochs (the springs act
// on the hands, so they learn also from an epoch in which the box turns in the palms): the first
// epoch tilts the box in the palms (measured 10 to 35 degrees), from the third on the box stays
// within 1 degree and is never dropped, for light and heavy boxes (the grip scales with the
// weight) and a narrow one. Measured, tilt from epoch 3: at most 0.86 (2 kg), 0.21 (0.5 kg), 0.87
// (3.5 kg), 0.98 (0.26 m wide). Where it stops holding: at a 0.14 m carry, near the right palm's
// reach, the box turns 72 degrees from epoch 3.
TEST(BoxCarry, IlcLevelsAFrictionGraspWithoutDroppingIt) {
  const std::map<std::string, std::string> cases[] = {
      {}, {{"box.mass_kg", "0.5"}}, {{"box.mass_kg", "3.5"}}, {{"box.width_m", "0.26"}}};
  for (const auto& set : cases) {
    const RunOutcome o = run_box("ilc", friction(set));
    const std::string what =
        (set.empty() ? std::string("default") : set.begin()->first + "=" + set.begin()->second) +
        ": " + describe(o);
    EXPECT_TRUE(o.result.status.is_ok()) << what;
    EXPECT_EQ(o.result.metrics.get("box_dropped_any_epoch"), 0.0) << what;
    EXPECT_LE(o.result.metrics.get("epochs_to_converge"), 3.0) << what;
    const std::vector<double> t = tilts(o);
    ASSERT_EQ(t.size(), 8U) << what;
    EXPECT_GT(t[0], 5.0) << what << " (the first epoch turns the box in the palms)";
    for (std::size_t e = 2; e < t.size(); ++e) EXPECT_LE(t[e], 1.0) << what;
  }
}

// A friction grasp that cannot hold is refused before the run: no friction at all, a weight the
// impedance cannot press against, and a carry where the right palm cannot stay flat.
TEST(BoxCarry, FrictionGraspsThatCannotHoldAreRefused) {
  const std::string none = message(friction({{"box.friction", "0"}}));
  EXPECT_NE(none.find("hand.friction * box.friction = 0"), std::string::npos) << none;
  const std::string heavy = message(friction({{"box.mass_kg", "15"}}));
  EXPECT_NE(heavy.find("needs 245 N per palm"), std::string::npos) << heavy;
  EXPECT_NE(heavy.find("impedance.stiffness_xy_n_per_m"), std::string::npos) << heavy;
  const std::string far = message(friction({{"carry.y_m", "0.2"}}));
  EXPECT_NE(far.find("carry.y_m = 0.2 is out of reach"), std::string::npos) << far;
  EXPECT_NE(far.find("palm flat on the object"), std::string::npos) << far;
  // The weld holds the palm whatever its angle: the same carry runs.
  EXPECT_EQ(message({{"carry.y_m", "0.2"}, {"epochs", "1"}}), "no error");
}

// The salad bowl (meshes/bowl.obj, 1 kg, held at its rim) tilts uncoupled as the box does
// (measured 7.33 degrees), and ILC levels it within the 8 epochs (measured: epoch 6, tilts 6.06,
// 4.56, 3.18, 2.19, 1.31, 0.88, 0.47, 0.54) without the final tilt growing back above the second
// epoch's or dropping it.
const RunOutcome& bowl_run(const std::string& controller) {
  static std::map<std::string, RunOutcome> runs;
  auto it = runs.find(controller);
  if (it == runs.end())
    it = runs.emplace(controller, run_box(controller, {{"object", "bowl"}})).first;
  return it->second;
}

TEST(BoxCarry, TheBowlTiltsUncoupledAndIlcLevelsIt) {
  const RunOutcome uncoupled = run_box("uncoupled", {{"object", "bowl"}, {"epochs", "1"}});
  EXPECT_GE(uncoupled.result.metrics.get("tilt_deg"), 5.0) << describe(uncoupled);
  EXPECT_EQ(uncoupled.result.metrics.get("grasped"), 1.0);
  const RunOutcome& ilc = bowl_run("ilc");
  EXPECT_TRUE(ilc.result.status.is_ok()) << describe(ilc);
  EXPECT_LE(ilc.result.metrics.get("epochs_to_converge"), 8.0) << describe(ilc);
  const std::vector<double> t = tilts(ilc);
  for (std::size_t e = 2; e < t.size(); ++e) EXPECT_LE(t[e], t[1]) << describe(ilc);
  EXPECT_EQ(ilc.result.metrics.get("box_dropped_any_epoch"), 0.0);
}

// On the bowl too RRILC levels first (measured: epoch 3 against ILC's 6; tilts 5.32, 1.62, 0.39,
// 0.39, 0.57, 0.59, 0.54, 0.69) and stays level: no epoch after it converged is above 1 degree.
// Without the arms' null-space posture term (impedance.nullspace_nm_per_rad = 0) it drifted
// back to 2.65 degrees by epoch 8, the elbows wandering towards their limits.
TEST(BoxCarry, OnTheBowlRrilcLevelsBeforeIlcAndStaysLevel) {
  const RunOutcome& rrilc = bowl_run("rrilc");
  const RunOutcome& ilc = bowl_run("ilc");
  EXPECT_TRUE(rrilc.result.status.is_ok()) << describe(rrilc);
  const double converged = rrilc.result.metrics.get("epochs_to_converge");
  EXPECT_LT(converged, ilc.result.metrics.get("epochs_to_converge")) << describe(rrilc);
  const std::vector<double> t = tilts(rrilc);
  // epochs_to_converge counts from 1.
  for (std::size_t e = static_cast<std::size_t>(converged) - 1; e < t.size(); ++e) {
    EXPECT_LE(t[e], 1.0) << describe(rrilc);
  }
  EXPECT_EQ(rrilc.result.metrics.get("box_dropped_any_epoch"), 0.0);
}

// Scenarios the hands cannot reach are refused before the run, naming the parameter and the
// limit found by inverse kinematics; a width outside the demonstration library is refused too.
TEST(BoxCarry, OutOfReachScenariosAreRefusedNamingTheLimit) {
  const std::string carry = message({{"carry.y_m", "0.4"}});
  EXPECT_NE(carry.find("carry.y_m = 0.4 is out of reach"), std::string::npos) << carry;
  EXPECT_NE(carry.find("a carry of at most"), std::string::npos) << carry;
  const std::string wide = message({{"box.width_m", "0.8"}, {"dmp.source", "fit"}});
  EXPECT_NE(wide.find("box.width_m = 0.8 is out of reach"), std::string::npos) << wide;
  EXPECT_NE(wide.find("span objects up to"), std::string::npos) << wide;
  const std::string hip = message({{"carry.hip_yaw_deg", "55"}});
  EXPECT_NE(hip.find("carry.hip_yaw_deg = 55 turns the hip beyond its joint limits"),
            std::string::npos)
      << hip;
  const std::string library = message({{"box.width_m", "0.6"}});
  EXPECT_NE(library.find("outside the demonstration library"), std::string::npos) << library;
}

// The sensed distance of a welded box cannot change, so the distance spring on the sensed TCPs
// barely sees the pull of the demonstrations' 2 cm distance offset (the wrists read -16 N after
// ILC). Acting between the hand positions the DMPs command, it sees it: ILC still levels the
// box within 8 epochs and the strain falls to less than half (measured -6.1 N; epoch 4).
TEST(BoxCarry, DistanceSpringOnTheCommandedHandsRelievesTheStrain) {
  const RunOutcome& sensed = default_run("ilc");
  const RunOutcome commanded = run_box("ilc", {{"coupling.distance_on", "desired"}});
  EXPECT_TRUE(commanded.result.status.is_ok()) << describe(commanded);
  EXPECT_LE(commanded.result.metrics.get("epochs_to_converge"), 8.0) << describe(commanded);
  EXPECT_LT(std::abs(commanded.result.metrics.get("internal_force_n")),
            0.5 * std::abs(sensed.result.metrics.get("internal_force_n")));
}

// The torso's turn extends the reach: a 0.4 m carry, refused with the torso still, is accepted
// with a 30 degree hip turn during the carry (its joint servo follows the task's profile), and
// the box goes at least 0.3 m sideways without being dropped (measured 0.34 m; the hands reach
// the edge of their workspace there, and ILC does not level the box reliably: at box.side_m =
// -0.15 and a 25 degree turn measured 8.9 down to 0.6 degrees over 8 epochs, not monotone).
TEST(BoxCarry, HipTurnExtendsTheCarry) {
  const RunOutcome o =
      run_box("fb", {{"carry.y_m", "0.4"}, {"carry.hip_yaw_deg", "30"}, {"epochs", "1"}});
  EXPECT_EQ(o.result.metrics.get("box_dropped"), 0.0) << describe(o);
  const int y = o.trace.find_column("box_y_m");
  ASSERT_GE(y, 0);
  const std::size_t last = o.trace.rows() - 1;
  EXPECT_GT(o.trace.value(last, y) - o.trace.value(0, y), 0.3);
}

// A recording follows the epochs: each epoch's world is recorded in turn on the episode's clock,
// with each epoch's grasp events.
TEST(BoxCarry, RecordingCoversEveryEpoch) {
  const TaskRegistry registry = make_builtin_registry();
  const Task& task = registry.get("box-carry");
  RunSettings settings;
  settings.record = true;
  const RunOutcome o = run_task(
      task, "ilc", resolve_params(task.describe(), {parse_set_argument("epochs=2")}), 1, settings);
  const nlohmann::json recording = nlohmann::json::parse(o.recording_json);
  const auto& times = recording["frames"]["time_s"];
  ASSERT_GT(times.size(), 2U);
  EXPECT_NEAR(times.back().get<double>(), o.result.sim_time_s, 0.05);  // one 50 Hz frame
  for (std::size_t i = 1; i < times.size(); ++i) {
    EXPECT_GT(times[i].get<double>(), times[i - 1].get<double>());
  }
  int grasps = 0;
  for (const auto& event : recording["events"]) {
    if (event["text"].get<std::string>().rfind("grasp armar.right_hand", 0) == 0) ++grasps;
  }
  EXPECT_EQ(grasps, 2);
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
