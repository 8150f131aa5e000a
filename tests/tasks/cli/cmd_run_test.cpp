// `tandem list`, `tandem run` and `tandem compare` run as a user runs them: exit codes, error
// messages, the files written and byte-identical reruns.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_test_support.hpp"

namespace tandem {
namespace {

namespace fs = std::filesystem;
using cli_test::Result;
using cli_test::slurp;

nlohmann::json without_timing(const fs::path& path) {
  auto json = nlohmann::json::parse(slurp(path));
  json.erase("timing");
  return json;
}

class CmdRunTest : public cli_test::CliTest {};

// Short runs keep the suite fast: 4 s is two periods of the default object, too few for RC to
// reach the default goal, so the goal is loosened to what two periods of fb+ff give.
const std::string kShort = " --set duration_s=4 --set goal.force_rms_n=4";

TEST_F(CmdRunTest, ListShowsEveryTaskWithItsControllers) {
  const Result r = run("list");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("moving-contact  fb,fb+ff"), std::string::npos) << r.out;
  const Result params = run("list moving-contact");
  EXPECT_EQ(params.status, 0) << params.err;
  EXPECT_NE(params.out.find("rc.epsilon = 0.95  real (0, 1]"), std::string::npos) << params.out;
  // The shipped scenario files are what `list TASK --toml` prints.
  for (const char* task : {"moving-contact", "force-adapt", "coaching", "lwr-pair"}) {
    const Result toml = run(std::string("list ") + task + " --toml");
    EXPECT_EQ(toml.status, 0) << toml.err;
    EXPECT_EQ(toml.out, slurp(fs::path(TANDEM_SOURCE_DIR) / "tasks" / "scenarios" /
                              (std::string(task) + ".toml")))
        << task;
  }
}

// The Bullet example task finds its robots from any working directory (the test's scratch folder
// holds none) and says which plant ran.
TEST_F(CmdRunTest, ABulletTaskRunsFromAnyFolderAndSaysSo) {
  const Result r = run("run lwr-pair --quiet --out o");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto json = nlohmann::json::parse(slurp(dir_ / "o" / "metrics.json"));
  EXPECT_EQ(json["plant"], "bullet");
  EXPECT_EQ(json["status"], "ok");
  EXPECT_GT(json["timing"]["physics_steps"].get<double>(), 0.0);
  // The shares of wall time of the loop's parts: each in [0, 1], together at most the whole, and
  // physics, sensing and control each took some time (the recording none: not recorded).
  double sum = 0.0;
  for (const char* share :
       {"physics_share", "sensing_share", "control_share", "task_share", "recording_share"}) {
    const double value = json["timing"][share].get<double>();
    EXPECT_GE(value, 0.0) << share;
    EXPECT_LE(value, 1.0) << share;
    sum += value;
  }
  EXPECT_LE(sum, 1.0);
  for (const char* share : {"physics_share", "sensing_share", "control_share"}) {
    EXPECT_GT(json["timing"][share].get<double>(), 0.0) << share;
  }
  EXPECT_EQ(json["timing"]["recording_share"].get<double>(), 0.0);
}

// A data folder without robots: exit 2, a message naming the asset and what chose the folder,
// and no output folder.
TEST_F(CmdRunTest, AnEmptyDataFolderNamesTheMissingAsset) {
  fs::create_directories(dir_ / "empty");
  const Result r = run("run lwr-pair --quiet --out o", "TANDEM_DATA_DIR=empty");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("robots/lwr/lwr.urdf"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("TANDEM_DATA_DIR"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o")) << r.err;
}

// A scene file that is not there: exit 2 naming the robot, the file and the data folder.
TEST_F(CmdRunTest, AMissingRobotFileIsNamed) {
  const Result r = run("run lwr-pair --quiet --out o --set left.urdf=robots/nope.urdf");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("robot 'left'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("robots/nope.urdf"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o")) << r.err;
}

TEST_F(CmdRunTest, RunWritesMetricsAndTraceAndASummary) {
  const Result r = run("run moving-contact --controller fb+ff --seed 3 --out o" + kShort);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("force_rms_n"), std::string::npos) << r.out;
  // Not a terminal: one line per finished run on stderr.
  EXPECT_NE(r.err.find("moving-contact fb+ff seed 3: ok"), std::string::npos) << r.err;
  const auto json = nlohmann::json::parse(slurp(dir_ / "o" / "metrics.json"));
  EXPECT_EQ(json["task"], "moving-contact");
  EXPECT_EQ(json["controller"], "fb+ff");
  EXPECT_EQ(json["seed"], 3);
  EXPECT_EQ(json["status"], "ok");
  EXPECT_EQ(json["params"]["duration_s"], 4.0);
  EXPECT_EQ(json["params"]["object.waveform"], "sine");
  EXPECT_EQ(json["cycles"].size(), 2U);
  const std::string trace = slurp(dir_ / "o" / "trace.csv");
  EXPECT_EQ(trace.rfind("time_s,object_m,robot_m,force_n,", 0), 0U);
  EXPECT_EQ(std::count(trace.begin(), trace.end(), '\n'), 4001);  // header + 4000 ticks
}

TEST_F(CmdRunTest, SameCommandTwiceIsByteIdenticalAndTheSeedMatters) {
  const std::string noisy = kShort + " --set noise.position_m=0.01 --quiet";
  ASSERT_EQ(run("run moving-contact --controller fb+ff --out a" + noisy).status, 0);
  ASSERT_EQ(run("run moving-contact --controller fb+ff --out b" + noisy).status, 0);
  ASSERT_EQ(run("run moving-contact --controller fb+ff --seed 2 --out c" + noisy).status, 0);
  EXPECT_EQ(slurp(dir_ / "a" / "trace.csv"), slurp(dir_ / "b" / "trace.csv"));
  EXPECT_EQ(without_timing(dir_ / "a" / "metrics.json"),
            without_timing(dir_ / "b" / "metrics.json"));
  EXPECT_NE(slurp(dir_ / "a" / "trace.csv"), slurp(dir_ / "c" / "trace.csv"));
}

TEST_F(CmdRunTest, AResultCanBeRepeatedFromItsOwnParams) {
  ASSERT_EQ(run("run moving-contact --out a --quiet" + kShort + " --set rc.epsilon=0.9").status, 0);
  const auto params = nlohmann::json::parse(slurp(dir_ / "a" / "metrics.json"))["params"];
  std::string sets;
  for (const auto& [name, value] : params.items()) {
    sets += " --set " + name + "=" + (value.is_string() ? value.get<std::string>() : value.dump());
  }
  ASSERT_EQ(run("run moving-contact --out b --quiet" + sets).status, 0);
  EXPECT_EQ(slurp(dir_ / "a" / "trace.csv"), slurp(dir_ / "b" / "trace.csv"));
}

TEST_F(CmdRunTest, BadInputExitsTwoNamingTheProblem) {
  Result r = run("run no-such-task");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("tandem: unknown task 'no-such-task' (known: moving-contact", 0), 0U)
      << r.err;
  r = run("run moving-contact --controller ff");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "tandem: unknown controller 'ff' for task 'moving-contact' (known: fb, fb+ff)\n");
  r = run("run moving-contact --set rc.epsilon=1.7");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "tandem: --set rc.epsilon=1.7: 'rc.epsilon' must be in (0, 1], got 1.7\n");
  r = run("run moving-contact --set rc.epsilon=high");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "tandem: --set rc.epsilon=high: 'rc.epsilon' expects a number, got 'high'\n");
  r = run("run moving-contact --set rc.gain=1");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("tandem: --set rc.gain=1: unknown parameter 'rc.gain' for task "
                        "'moving-contact'",
                        0),
            0U)
      << r.err;
  r = run("compare moving-contact --controllers fb,nope");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown controller 'nope'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));  // nothing written on bad input
}

TEST_F(CmdRunTest, ScenarioFileErrorsNameFileLineAndColumn) {
  write("s.toml", "task = \"moving-contact\"\n\n[rc]\nepsilon = 1.7\n");
  Result r = run("run moving-contact --scenario s.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "tandem: s.toml:4:11: 'rc.epsilon' must be in (0, 1], got 1.7\n");
  write("t.toml", "[object]\nwaveform = 3\n");
  r = run("run moving-contact --scenario t.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "tandem: t.toml:2:12: 'object.waveform' expects one of 'sine' or 'complex', got 3\n");
  write("u.toml", "task = \"force-adapt-typo\"\n");
  r = run("run moving-contact --scenario u.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "tandem: u.toml:1:1: scenario is for task 'force-adapt-typo', not 'moving-contact'\n");
  write("w.toml", "\ncontroller = \"ilc\"\n");
  r = run("run moving-contact --scenario w.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "tandem: w.toml:2:1: unknown controller 'ilc' for task 'moving-contact' (known: fb, "
            "fb+ff)\n");
  r = run("run moving-contact --scenario missing.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "tandem: missing.toml: --scenario expects a TOML file, got no such file\n");
  // A folder is not a scenario (it used to run as an empty one).
  fs::create_directories(dir_ / "folder.toml");
  r = run("run moving-contact --scenario folder.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "tandem: folder.toml: --scenario expects a TOML file, got a folder\n");
  // A good scenario file with a --set on top: the --set wins.
  write("v.toml", "controller = \"fb\"\nduration_s = 4\n[rc]\nepsilon = 0.5\n");
  r = run("run moving-contact --scenario v.toml --set rc.epsilon=0.6 --out v --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto json = nlohmann::json::parse(slurp(dir_ / "v" / "metrics.json"));
  EXPECT_EQ(json["controller"], "fb");
  EXPECT_EQ(json["params"]["rc.epsilon"], 0.6);
}

TEST_F(CmdRunTest, BadSeedsInfinitiesAndRepeatedControllersAreErrors) {
  const std::pair<const char*, const char*> cases[] = {
      {"run moving-contact --seed -1",
       "tandem: --seed: expected an integer in [0, 9223372036854775807], got '-1'\n"},
      {"run moving-contact --seed 99999999999999999999999",
       "tandem: --seed: expected an integer in [0, 9223372036854775807], got "
       "'99999999999999999999999'\n"},
      {"run moving-contact --seed 1e3",
       "tandem: --seed: expected an integer in [0, 9223372036854775807], got '1e3'\n"},
      {"run moving-contact --trace-every 0",
       "tandem: --trace-every: expected an integer in [1, 1000000000], got '0'\n"},
      {"run moving-contact --set fb.k=inf",
       "tandem: --set fb.k=inf: 'fb.k' must be a finite number in [0, inf), got inf\n"},
      {"run moving-contact --set duration_s=nan",
       "tandem: --set duration_s=nan: 'duration_s' must be a finite number in (0, 3600], got "
       "nan\n"},
      {"compare moving-contact --controllers fb,fb",
       "tandem: --controllers: 'fb' is listed twice (each controller runs once per seed)\n"},
      {"compare moving-contact --controllers fb --seeds 0",
       "tandem: --seeds: expected an integer in [1, 1000000], got '0'\n"},
  };
  for (const auto& [command, message] : cases) {
    const Result r = run(std::string(command) + " --out bad");
    EXPECT_EQ(r.status, 2) << command;
    EXPECT_EQ(r.err, message) << command;
  }
  EXPECT_FALSE(fs::exists(dir_ / "bad")) << "nothing is written for bad input";
}

// The trace is written as it is produced; --trace-every keeps one row in N, and the metrics do
// not depend on it (they are accumulated in the loop, not read back from the trace).
TEST_F(CmdRunTest, TraceEveryDecimatesTheStreamedTraceAndLeavesMetricsAlone) {
  ASSERT_EQ(run("run moving-contact --out full --quiet" + kShort).status, 0);
  ASSERT_EQ(run("run moving-contact --out tenth --trace-every 10 --quiet" + kShort).status, 0);
  const std::string full = slurp(dir_ / "full" / "trace.csv");
  const std::string tenth = slurp(dir_ / "tenth" / "trace.csv");
  EXPECT_EQ(std::count(full.begin(), full.end(), '\n'), 4001);
  EXPECT_EQ(std::count(tenth.begin(), tenth.end(), '\n'), 401);  // ticks 0, 10, ..., 3990
  // Row k of the decimated trace is row 10 k of the full one.
  auto lines = [](const std::string& text) {
    std::vector<std::string> rows;
    std::size_t begin = 0;
    for (std::size_t end; (end = text.find('\n', begin)) != std::string::npos; begin = end + 1) {
      rows.push_back(text.substr(begin, end - begin));
    }
    return rows;
  };
  const std::vector<std::string> full_rows = lines(full);
  const std::vector<std::string> tenth_rows = lines(tenth);
  for (std::size_t k = 0; k < tenth_rows.size(); ++k) {
    ASSERT_EQ(tenth_rows[k], full_rows[k == 0 ? 0 : 10 * (k - 1) + 1]) << k;
  }
  const auto a = nlohmann::json::parse(slurp(dir_ / "full" / "metrics.json"));
  const auto b = nlohmann::json::parse(slurp(dir_ / "tenth" / "metrics.json"));
  EXPECT_EQ(a["metrics"], b["metrics"]);
  EXPECT_EQ(a["cycles"], b["cycles"]);
  EXPECT_EQ(b["timing"]["trace_rows"], 400);
  EXPECT_FALSE(fs::exists(dir_ / "tenth" / "trace.csv.partial"));
}

TEST_F(CmdRunTest, ADivergedRunExitsThree) {
  // A feedback gain far beyond the explicit integrator's limit at 1 kHz.
  const Result r = run("run moving-contact --controller fb --set fb.k=50 --out d --quiet" + kShort);
  EXPECT_EQ(r.status, 3) << r.err;
  const auto json = nlohmann::json::parse(slurp(dir_ / "d" / "metrics.json"));
  EXPECT_EQ(json["status"].get<std::string>().rfind("diverged:", 0), 0U) << json["status"];
}

TEST_F(CmdRunTest, CompareWritesCompareJsonAndPrintsOneTable) {
  const Result r =
      run("compare moving-contact --controllers fb,fb+ff --seeds 2 --out cmp" + kShort);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.rfind("| controller | status |", 0), 0U) << r.out;
  EXPECT_NE(r.out.find("force_rms_n |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| fb+ff      | 2/2 ok |"), std::string::npos) << r.out;
  const auto json = nlohmann::json::parse(slurp(dir_ / "cmp" / "compare.json"));
  EXPECT_EQ(json["controllers"], nlohmann::json({"fb", "fb+ff"}));
  EXPECT_EQ(json["runs"].size(), 4U);
  EXPECT_LT(json["summary"]["fb+ff"]["force_rms_n"]["mean"].get<double>(),
            json["summary"]["fb"]["force_rms_n"]["mean"].get<double>());
  EXPECT_TRUE(fs::exists(dir_ / "cmp" / "fb+ff" / "seed-2" / "trace.csv"));
}

}  // namespace
}  // namespace tandem
