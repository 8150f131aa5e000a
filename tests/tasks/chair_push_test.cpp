// The `chair-push` task: ARMAR-III pushes an office chair under a table in Bullet (report 2.2).
// The statechart picks a grasp and a base pose from the arms' reachability maps, approaches,
// grasps and pushes; the chair controller (report Fig 2.6) closes the push on the chair's
// measured pose.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/task_registry.hpp"

namespace tandem {
namespace {

using Settings = std::map<std::string, std::string>;

RunOutcome run_chair(const std::string& controller, const Settings& set = {},
                     std::uint64_t seed = 1) {
  const TaskRegistry registry = make_builtin_registry();
  const Task& task = registry.get("chair-push");
  std::vector<ParamOverride> overrides;
  for (const auto& [name, value] : set) overrides.push_back(parse_set_argument(name + "=" + value));
  return run_task(task, controller, resolve_params(task.describe(), overrides), seed);
}

std::string label(const RunOutcome& o, const std::string& name) {
  for (const auto& [key, value] : o.result.labels) {
    if (key == name) return value;
  }
  return "";
}

std::string describe(const RunOutcome& o) {
  const MetricSet& m = o.result.metrics;
  return o.result.status.to_string() + ", grasp " + label(o, "grasp") + ", final " +
         std::to_string(m.get("final_position_error_m")) + " m " +
         std::to_string(m.get("final_yaw_error_deg")) + " deg, lateral rms " +
         std::to_string(m.get("lateral_rms_m")) + " m, clearance " +
         std::to_string(m.get("min_obstacle_clearance_m")) + " m";
}

// Report Fig 2.7 over 5 seeds, with the caster friction and the vision noise of the defaults
// (localization 2 cm and 2 degrees, tracking 5 mm and 1 degree): pushing with one hand along a
// straight line, the chair controller keeps the chair on the line at most 0.3 times as far off
// it (rms across the line, mean over the seeds) as the open-loop push. Measured: 5.4 mm against
// 23.6 mm (0.23). Open loop the chair keeps the localization's offset and turns about the
// compliant grasp as the casters' friction pulls it (up to 7 degrees); closed, the controller
// removes both. The ratio holds for caster friction 0.04 to 0.15 (tested at 0.15 below).
void expect_chair_control_cuts_lateral_error(const Settings& extra, double max_ratio) {
  Settings set = {{"path.kind", "straight"}, {"grasp.hands", "right"}};
  for (const auto& [k, v] : extra) set[k] = v;
  double closed = 0.0;
  double open = 0.0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const RunOutcome c = run_chair("chair-control", set, seed);
    const RunOutcome o = run_chair("open-loop", set, seed);
    ASSERT_EQ(c.result.metrics.get("done"), 1.0) << describe(c);
    ASSERT_EQ(o.result.metrics.get("done"), 1.0) << describe(o);
    EXPECT_EQ(label(c, "grasp"), "right");
    // The chair controller also puts the chair in place.
    EXPECT_LE(c.result.metrics.get("final_position_error_m"), 0.05) << describe(c);
    closed += c.result.metrics.get("lateral_rms_m") / 5.0;
    open += o.result.metrics.get("lateral_rms_m") / 5.0;
  }
  EXPECT_GT(open, 0.01);  // the open-loop push does drift
  EXPECT_LE(closed, max_ratio * open) << closed << " m against " << open << " m";
}

TEST(ChairPush, ChairControlKeepsTheOneHandStraightPushOnItsLine) {
  expect_chair_control_cuts_lateral_error({}, 0.3);
}

// Stickier casters turn the chair further open loop (11 degrees); the chair controller holds the
// line as well as before (measured 6.5 mm against 38.5 mm).
TEST(ChairPush, ChairControlHoldsTheLineWithStickyCasters) {
  expect_chair_control_cuts_lateral_error({{"chair.caster_friction", "0.15"}}, 0.3);
}

// With the chair controller the chair ends under the table within 5 cm and 5 degrees of its
// target from start poses spread over the room (chair and robot anywhere, the chair facing
// anywhere, with and without obstacles), with no contact of robot or chair with an obstacle or
// a table leg (min_obstacle_clearance_m > 0, FCL distances over the run).
TEST(ChairPush, EndsUnderTheTableFromStartPosesAcrossTheRoom) {
  const std::vector<Settings> starts = {
      {},
      {{"chair.x_m", "-0.5"},
       {"chair.y_m", "-1.0"},
       {"chair.yaw_deg", "-30"},
       {"robot.x_m", "-2.0"},
       {"robot.y_m", "0.5"},
       {"robot.yaw_deg", "90"}},
      {{"chair.x_m", "0.0"},
       {"chair.y_m", "1.5"},
       {"chair.yaw_deg", "-60"},
       {"robot.x_m", "-1.5"},
       {"robot.y_m", "2.5"}},
      {{"chair.x_m", "-1.0"},
       {"chair.y_m", "0.0"},
       {"chair.yaw_deg", "0"},
       {"robot.x_m", "-2.5"},
       {"robot.y_m", "-1.5"},
       {"robot.yaw_deg", "45"},
       {"obstacle.layout", "front"}},
      {{"chair.x_m", "-0.8"},
       {"chair.y_m", "1.0"},
       {"chair.yaw_deg", "170"},
       {"robot.x_m", "-2.5"},
       {"robot.y_m", "0.0"}},
      {{"chair.x_m", "-1.5"},
       {"chair.y_m", "-2.0"},
       {"chair.yaw_deg", "90"},
       {"robot.x_m", "0.0"},
       {"robot.y_m", "-3.0"},
       {"robot.yaw_deg", "180"},
       {"obstacle.layout", "right"}},
  };
  for (const Settings& start : starts) {
    const RunOutcome o = run_chair("chair-control", start);
    EXPECT_TRUE(o.result.status.is_ok()) << describe(o);
    EXPECT_EQ(o.result.plant, Plant::kBullet);
    EXPECT_LE(o.result.metrics.get("final_position_error_m"), 0.05) << describe(o);
    EXPECT_LE(o.result.metrics.get("final_yaw_error_deg"), 5.0) << describe(o);
    EXPECT_GT(o.result.metrics.get("min_obstacle_clearance_m"), 0.0) << describe(o);
    // The statechart went through every state in order and ended Done.
    std::vector<std::string> names;
    for (const auto& s : o.result.states) names.push_back(s.name);
    EXPECT_EQ(names,
              (std::vector<std::string>{"LocalizeChair", "ComputeTargetRobotPose", "ApproachChair",
                                        "GraspChair", "PushChair", "Release", "Done"}));
    for (std::size_t i = 1; i < o.result.states.size(); ++i) {
      EXPECT_GE(o.result.states[i].enter_s, o.result.states[i - 1].exit_s - 1e-9);
    }
  }
}

// Report Fig 2.4 b-d: the grasp follows the obstacles. An obstacle behind the chair's left half
// leaves only the left hand (the robot stands behind the right half, from where the right hand
// would have to reach across its body); behind its right half only the right; none: both hands.
// Forcing a grasp the layout excludes ends `failed:no-feasible-grasp`.
TEST(ChairPush, TheGraspFollowsTheObstacles) {
  const std::map<std::string, std::string> chosen = {
      {"left", "left"}, {"right", "right"}, {"none", "both"}};
  for (const auto& [layout, grasp] : chosen) {
    const RunOutcome o = run_chair("chair-control", {{"obstacle.layout", layout}});
    EXPECT_EQ(label(o, "grasp"), grasp) << layout;
    EXPECT_TRUE(o.result.status.is_ok()) << layout << ": " << describe(o);
    for (const std::string other : {"left", "right", "both"}) {
      if (layout == "none" || other == grasp) continue;
      const RunOutcome forced =
          run_chair("chair-control", {{"obstacle.layout", layout}, {"grasp.hands", other}});
      EXPECT_EQ(forced.result.status.to_string(), "failed:no-feasible-grasp")
          << layout << " " << other;
    }
  }
}

// Obstacles behind both halves and further out: no grasp is feasible, and the run says so before
// any physics.
TEST(ChairPush, NoFeasibleGraspFailsBeforeAnyPhysics) {
  const RunOutcome o = run_chair("chair-control", {{"obstacle.layout", "blocked"}});
  EXPECT_EQ(o.result.status.to_string(), "failed:no-feasible-grasp");
  EXPECT_EQ(o.result.physics_steps, 0);
  ASSERT_FALSE(o.result.states.empty());
  EXPECT_EQ(o.result.states.back().name, "Failed");
}

// The weighted damped pseudo-inverse W = diag(100 I3, 10 I2, I7) moves the platform least: over
// a one-hand push the platform's joint motion (sum of |dq|, m and rad as W weighs them, measured
// in Bullet) is smaller than the arm's (measured 1.3 against 5.3).
TEST(ChairPush, TheWeightedIkMovesThePlatformLessThanTheArm) {
  const RunOutcome o = run_chair("chair-control", {{"grasp.hands", "right"}});
  ASSERT_TRUE(o.result.status.is_ok()) << describe(o);
  const MetricSet& m = o.result.metrics;
  EXPECT_GT(m.get("platform_motion"), 0.5);  // it did move: the push is 1.5 m
  EXPECT_LT(m.get("platform_motion"), m.get("arm_motion"));
  EXPECT_LT(m.get("platform_share"), 0.5);
}

// The weld holding the chair gives a little under the push's load (Bullet's constraint error:
// measured 5.9 mm at most with one hand, 3.4 mm with two), well inside the default
// `grasp.slip_m` of 3 cm; a hand that lets the chair move further has lost it, and the run says
// so in PushChair.
TEST(ChairPush, AGraspThatSlipsIsLost) {
  const RunOutcome held = run_chair("chair-control", {{"grasp.hands", "right"}});
  ASSERT_TRUE(held.result.status.is_ok()) << describe(held);
  EXPECT_GT(held.result.metrics.get("grasp_slip_max_m"), 0.0);
  EXPECT_LT(held.result.metrics.get("grasp_slip_max_m"), 0.01);
  const RunOutcome lost =
      run_chair("chair-control", {{"grasp.hands", "right"}, {"grasp.slip_m", "0.002"}});
  EXPECT_EQ(lost.result.status.to_string(), "failed:lost-grasp in PushChair");
  EXPECT_EQ(lost.result.states.back().name, "Failed");
}

// The wrists read the hands' contacts, not the simulation: while the hands reach over the
// chair's back (GraspChair, mostly in free air; the hands' own weight is compensated and their
// accelerations of at most about 1 m/s^2 give well under 1 N) each wrist's median reading stays
// under 5 N (measured 1.2 and 1.3 N). With the full rotational damping of the push (12 N m s/rad)
// on the empty hand, the explicit 1 ms step made ARMAR's light wrist chatter: 20 N median.
TEST(ChairPush, TheWristsReadLittleWhileTheHandsReach) {
  const RunOutcome o = run_chair("chair-control");
  ASSERT_TRUE(o.result.status.is_ok()) << describe(o);
  const int state = o.trace.find_column("state");
  ASSERT_GE(state, 0);
  for (const char* column : {"right_wrist_force_n", "left_wrist_force_n"}) {
    const int f = o.trace.find_column(column);
    ASSERT_GE(f, 0) << column;
    std::vector<double> reach;
    for (std::size_t row = 0; row < o.trace.rows(); ++row) {
      if (o.trace.value(row, state) == 3.0) reach.push_back(o.trace.value(row, f));
    }
    ASSERT_GT(reach.size(), 100U) << column;
    std::nth_element(reach.begin(), reach.begin() + static_cast<std::ptrdiff_t>(reach.size() / 2),
                     reach.end());
    EXPECT_LT(reach[reach.size() / 2], 5.0) << column;
  }
}

TEST(ChairPush, SameSeedSameTrace) {
  const RunOutcome a = run_chair("chair-control", {{"grasp.hands", "right"}}, 3);
  const RunOutcome b = run_chair("chair-control", {{"grasp.hands", "right"}}, 3);
  const RunOutcome c = run_chair("chair-control", {{"grasp.hands", "right"}}, 4);
  EXPECT_EQ(a.trace.to_csv(), b.trace.to_csv());
  EXPECT_NE(a.trace.to_csv(), c.trace.to_csv());  // the vision noise is seeded
}

// Explicit obstacle poses from a file; a malformed file is refused naming it, the place and what
// was expected.
TEST(ChairPush, ObstaclesFromAFile) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("tandem_chair_obstacles_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto good = dir / "obstacles.toml";
  std::ofstream(good) << "[[obstacle]]\nx_m = -0.5\ny_m = -0.2\n\n[[obstacle]]\nx_m = 1.0\n"
                         "y_m = 1.4\n";
  const RunOutcome o =
      run_chair("chair-control", {{"obstacle.layout", "file"}, {"obstacle.file", good.string()}});
  EXPECT_TRUE(o.result.status.is_ok()) << describe(o);
  EXPECT_GT(o.result.metrics.get("min_obstacle_clearance_m"), 0.0);
  const auto bad = dir / "bad.toml";
  std::ofstream(bad) << "[[obstacle]]\nx_m = \"near\"\ny_m = 0.0\n";
  try {
    run_chair("chair-control", {{"obstacle.layout", "file"}, {"obstacle.file", bad.string()}});
    ADD_FAILURE() << "a malformed obstacle file was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad.string() + ":1: obstacle 1: x_m must be a number"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(run_chair("chair-control", {{"obstacle.layout", "file"}}), InputError);
  const auto sized = dir / "sized.toml";
  std::ofstream(sized) << "[[obstacle]]\nx_m = 0.0\ny_m = 0.0\nsize_x_m = 0.01\n";
  try {
    run_chair("chair-control", {{"obstacle.layout", "file"}, {"obstacle.file", sized.string()}});
    ADD_FAILURE() << "a 1 cm obstacle was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(sized.string() +
                                         ":1: obstacle 1: size_x_m must be a number in [0.05, 4]"),
              std::string::npos)
        << e.what();
  }
  const auto unknown = dir / "unknown.toml";
  std::ofstream(unknown) << "[[obstacle]]\nx_m = 0.0\ny_m = 0.0\nyaw_deg = 10\n";
  try {
    run_chair("chair-control", {{"obstacle.layout", "file"}, {"obstacle.file", unknown.string()}});
    ADD_FAILURE() << "an unknown key was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown key 'yaw_deg'"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

// Two walls from a file box the robot in, east and north of its start (a 0.2 x 2 m wall and a
// 1.6 x 0.2 m one meeting at a corner): no single via point leads out, since the way to the
// chair goes west past the north wall's end, then north, then east (or south round the east
// wall). The planner's grid search finds it, the platform drives it (measured: out to x -3.0,
// then north to y 0), and the chair still ends under the table (measured 8 mm, 0.4 degrees).
TEST(ChairPush, TheApproachFindsItsWayOutOfACorner) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("tandem_chair_walls_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto walls = dir / "walls.toml";
  std::ofstream(walls) << "[[obstacle]]\nx_m = -0.6\ny_m = -1.8\nsize_x_m = 0.2\nsize_y_m = 2.0\n"
                          "[[obstacle]]\nx_m = -1.5\ny_m = -0.8\nsize_x_m = 1.6\nsize_y_m = 0.2\n";
  const RunOutcome o = run_chair(
      "chair-control",
      {{"obstacle.layout", "file"}, {"obstacle.file", walls.string()}, {"robot.y_m", "-1.7"}});
  std::filesystem::remove_all(dir);
  EXPECT_TRUE(o.result.status.is_ok()) << describe(o);
  EXPECT_GT(o.result.metrics.get("min_obstacle_clearance_m"), 0.0);
  EXPECT_LE(o.result.metrics.get("final_position_error_m"), 0.05);
  EXPECT_LE(o.result.metrics.get("final_yaw_error_deg"), 5.0);
  // The platform first goes west beyond the north wall's end (x -2.3 less the robot's 0.6 m
  // envelope), and only then north past that wall (y -0.7 plus the envelope) while still west of
  // the east wall.
  const int x = o.trace.find_column("platform_x_m");
  const int y = o.trace.find_column("platform_y_m");
  ASSERT_GE(x, 0);
  ASSERT_GE(y, 0);
  double west_at = -1.0;
  double north_at = -1.0;
  for (std::size_t row = 0; row < o.trace.rows(); ++row) {
    const double t = o.trace.time_s(row);
    if (west_at < 0.0 && o.trace.value(row, x) < -2.8) west_at = t;
    if (north_at < 0.0 && o.trace.value(row, y) > -0.1 && o.trace.value(row, x) < -1.5)
      north_at = t;
  }
  EXPECT_GT(west_at, 0.0) << "the platform never went west of the north wall";
  EXPECT_GT(north_at, west_at) << "it went north past the wall after going west";
}

TEST(ChairPush, RefusesAChairStandingInTheTable) {
  EXPECT_THROW(run_chair("chair-control", {{"chair.x_m", "1.9"}, {"chair.y_m", "0.0"}}),
               InputError);
  EXPECT_THROW(run_chair("chair-control", {{"robot.x_m", "0.3"}, {"robot.y_m", "0.5"}}),
               InputError);
}

// The scene recording (`--record`) carries the statechart's states as events ("state <name>" at
// each entry), in time order with the grasp and release, so that the replay shows them.
TEST(ChairPush, TheRecordingHoldsTheStatesAsEvents) {
  const TaskRegistry registry = make_builtin_registry();
  const Task& task = registry.get("chair-push");
  RunSettings settings;
  settings.record = true;
  const RunOutcome o = run_task(
      task, "chair-control",
      resolve_params(task.describe(), {parse_set_argument("grasp.hands=right")}), 1, settings);
  ASSERT_TRUE(o.result.status.is_ok()) << o.result.status.to_string();
  const auto events = nlohmann::json::parse(o.recording_json)["events"];
  std::vector<std::string> states;
  double last_s = 0.0;
  bool grasp_before_push = false;
  for (const auto& event : events) {
    const std::string text = event["text"];
    const double t = event["time_s"];
    EXPECT_GE(t, last_s) << text;
    last_s = t;
    if (text.rfind("state ", 0) == 0) states.push_back(text.substr(6));
    if (text.rfind("grasp ", 0) == 0) {
      grasp_before_push = !states.empty() && states.back() == "GraspChair";
    }
  }
  ASSERT_EQ(states.size(), o.result.states.size());
  for (std::size_t i = 0; i < states.size(); ++i) {
    EXPECT_EQ(states[i], o.result.states[i].name);
  }
  EXPECT_EQ(states.back(), "Done");
  EXPECT_TRUE(grasp_before_push);
}

}  // namespace
}  // namespace tandem
