// `tandem bench` as a user runs it: both reports, claims checked (exit 1 naming a false one),
// the same metrics for any number of worker processes and with or without --record (which adds
// each run's recording.json), exit 2 for bad input; and `compare`'s
// Welch interval against a hand computation from its own runs.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_test_support.hpp"

namespace tandem {
namespace {

namespace fs = std::filesystem;
using cli_test::Result;
using cli_test::slurp;

class CmdBenchTest : public cli_test::CliTest {};

// Every run's metrics of a bench.json, without timing (wall-clock varies run to run).
nlohmann::json metrics_of(const nlohmann::json& bench) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& task : bench["tasks"]) {
    for (const auto& run : task["runs"]) {
      out.push_back({task["task"], run["controller"], run["seed"], run["status"], run["metrics"]});
    }
    out.push_back(task["summary"]);
  }
  return out;
}

TEST_F(CmdBenchTest, TwoPlantTasksWriteBothReportsAndHoldTheirClaims) {
  const Result r = run("bench moving-contact force-adapt --seeds 2 --jobs 2 --out b");
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  const auto json = nlohmann::json::parse(slurp(dir_ / "b" / "bench.json"));
  ASSERT_EQ(json["tasks"].size(), 2U);
  EXPECT_EQ(json["tasks"][0]["task"], "moving-contact");
  EXPECT_EQ(json["tasks"][0]["runs"].size(), 4U);  // 2 controllers x 2 seeds
  EXPECT_EQ(json["tasks"][1]["runs"].size(), 6U);
  EXPECT_TRUE(json["build"].contains("bullet"));
  EXPECT_GT(json["claims"]["checked"].get<int>(), 0);
  EXPECT_EQ(json["claims"]["failed"], 0);
  for (const auto& claim : json["tasks"][0]["claims"]) {
    EXPECT_TRUE(claim["holds"]) << claim;
    // Its place in the data folder, not this machine's path to it.
    EXPECT_EQ(claim["origin"].get<std::string>().rfind("tasks/claims/moving-contact.toml:", 0), 0U)
        << claim;
  }
  const auto& s = json["tasks"][0]["summary"]["fb+ff"]["force_rms_n"];
  EXPECT_EQ(s["count"], 2);
  EXPECT_LE(s["ci95"][0].get<double>(), s["mean"].get<double>());
  EXPECT_GE(s["ci95"][1].get<double>(), s["mean"].get<double>());
  EXPECT_TRUE(json["tasks"][0]["runs"][0]["timing"].contains("real_time_factor"));
  const std::string md = slurp(dir_ / "b" / "bench.md");
  EXPECT_NE(md.find("## moving-contact (2 seeds)"), std::string::npos) << md;
  EXPECT_NE(md.find("| metric | better | fb | fb+ff |"), std::string::npos) << md;
  EXPECT_NE(md.find("| real-time factor |"), std::string::npos) << md;
  EXPECT_NE(md.find("`fb+ff.force_rms_n <= 0.1 * fb.force_rms_n`"), std::string::npos) << md;
  EXPECT_NE(r.out.find("## force-adapt"), std::string::npos) << r.out;  // tables printed
  EXPECT_NE(r.out.find("report: b/bench.md"), std::string::npos) << r.out;
}

// RC with epsilon 0.3 forgets most of what it learns: the ~24x claim fails, exit 1 naming it.
TEST_F(CmdBenchTest, AClaimMadeFalseBySetExitsOneNamingIt) {
  const Result r = run("bench moving-contact --seeds 2 --set rc.epsilon=0.3 --out b --quiet");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("claim failed: moving-contact: fb+ff.force_rms_n <= 0.1 * fb.force_rms_n"),
            std::string::npos)
      << r.err;
  const auto json = nlohmann::json::parse(slurp(dir_ / "b" / "bench.json"));
  EXPECT_GT(json["claims"]["failed"].get<int>(), 0);
  EXPECT_EQ(json["tasks"][0]["params"]["rc.epsilon"], 0.3);
}

TEST_F(CmdBenchTest, OneOrTwoWorkersGiveIdenticalMetrics) {
  ASSERT_EQ(run("bench moving-contact coaching --seeds 2 --jobs 1 --out j1 --quiet").status, 0);
  ASSERT_EQ(run("bench moving-contact coaching --seeds 2 --jobs 2 --out j2 --quiet").status, 0);
  const auto a = nlohmann::json::parse(slurp(dir_ / "j1" / "bench.json"));
  const auto b = nlohmann::json::parse(slurp(dir_ / "j2" / "bench.json"));
  EXPECT_EQ(metrics_of(a), metrics_of(b));
  EXPECT_EQ(slurp(dir_ / "j1" / "runs" / "moving-contact" / "fb+ff" / "seed-2" / "trace.csv"),
            slurp(dir_ / "j2" / "runs" / "moving-contact" / "fb+ff" / "seed-2" / "trace.csv"));
}

// Every run's metrics.json without its timing.
nlohmann::json untimed(const fs::path& metrics_json) {
  auto json = nlohmann::json::parse(slurp(metrics_json));
  json.erase("timing");
  return json;
}

// --record puts each run's recording.json beside its trace.csv and changes no result: the same
// metrics, traces and bench summary as a bench without it, here also with another --jobs.
TEST_F(CmdBenchTest, RecordWritesEachRunsSceneAndChangesNoResult) {
  ASSERT_EQ(run("bench lwr-pair --seeds 2 --jobs 1 --out plain --quiet").status, 0);
  const Result r = run("bench lwr-pair --seeds 2 --jobs 2 --record --out rec --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto a = nlohmann::json::parse(slurp(dir_ / "plain" / "bench.json"));
  const auto b = nlohmann::json::parse(slurp(dir_ / "rec" / "bench.json"));
  EXPECT_EQ(metrics_of(a), metrics_of(b));
  ASSERT_EQ(b["tasks"][0]["runs"].size(), 4U);  // 2 controllers x 2 seeds
  for (const auto& run : b["tasks"][0]["runs"]) {
    const fs::path folder = fs::path("runs") / "lwr-pair" / run["controller"].get<std::string>() /
                            ("seed-" + std::to_string(run["seed"].get<int>()));
    const std::string recording = slurp(dir_ / "rec" / folder / "recording.json");
    EXPECT_NE(recording.find("tandem-recording"), std::string::npos) << folder;
    EXPECT_FALSE(fs::exists(dir_ / "plain" / folder / "recording.json")) << folder;
    EXPECT_EQ(slurp(dir_ / "plain" / folder / "trace.csv"),
              slurp(dir_ / "rec" / folder / "trace.csv"))
        << folder;
    EXPECT_EQ(untimed(dir_ / "plain" / folder / "metrics.json"),
              untimed(dir_ / "rec" / folder / "metrics.json"))
        << folder;
  }
}

TEST_F(CmdBenchTest, ABaselineAddsAChangeColumn) {
  ASSERT_EQ(run("bench moving-contact --seeds 2 --out old --quiet").status, 0);
  const Result r =
      run("bench moving-contact --seeds 2 --set rc.epsilon=0.9 --baseline old/bench.json --out b");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("| metric | better | fb | change | fb+ff | change |"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("**!**"), std::string::npos) << r.out;  // fb+ff moved outside its interval
}

TEST_F(CmdBenchTest, BadInputExitsTwoNamingIt) {
  struct Case {
    std::string args;
    std::string message;
  };
  const std::vector<Case> cases{
      {"bench nope", "unknown task 'nope'"},
      {"bench moving-contact --seeds 0", "--seeds: expected an integer in [1, 1000], got '0'"},
      {"bench moving-contact --jobs x", "--jobs: expected an integer"},
      {"bench moving-contact --set rc.nope=1", "--set rc.nope=1: unknown parameter 'rc.nope'"},
      {"bench --set rc.epsilon=0.5", "--set applies to the named tasks"},
      {"bench moving-contact --baseline missing.json", "--baseline missing.json: no such file"},
  };
  for (const auto& c : cases) {
    const Result r = run(c.args + " --out b --quiet");
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
  }
  write("bad.json", "{\"nope\": 1}");
  const Result r = run("bench moving-contact --baseline bad.json --out b --quiet");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("not a bench.json"), std::string::npos) << r.err;
}

// compare.json's difference of fb+ff against fb, recomputed by hand from its own runs with the
// table's t quantile for its Welch dof (within 1e-9 of it: dof is checked too).
TEST_F(CmdBenchTest, CompareWelchIntervalMatchesAHandComputation) {
  const Result r =
      run("compare moving-contact --controllers fb,fb+ff --seeds 3 --out c --quiet --set "
          "duration_s=4 --set goal.force_rms_n=4");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("| force_rms_n | lower |"), std::string::npos) << r.out;
  const auto json = nlohmann::json::parse(slurp(dir_ / "c" / "compare.json"));
  std::vector<double> a;
  std::vector<double> b;
  for (const auto& run : json["runs"]) {
    (run["controller"] == "fb" ? a : b).push_back(run["metrics"]["force_rms_n"].get<double>());
  }
  ASSERT_EQ(a.size(), 3U);
  ASSERT_EQ(b.size(), 3U);
  auto mean = [](const std::vector<double>& v) { return (v[0] + v[1] + v[2]) / 3.0; };
  auto var_n = [&](const std::vector<double>& v) {
    const double m = mean(v);
    return ((v[0] - m) * (v[0] - m) + (v[1] - m) * (v[1] - m) + (v[2] - m) * (v[2] - m)) / 2.0 /
           3.0;
  };
  const double va = var_n(a);
  const double vb = var_n(b);
  const double se = std::sqrt(va + vb);
  const double dof = (va + vb) * (va + vb) / (va * va / 2.0 + vb * vb / 2.0);
  const auto& d = json["differences"]["fb+ff"]["force_rms_n"];
  EXPECT_NEAR(d["difference"].get<double>(), mean(b) - mean(a), 1e-12);
  EXPECT_NEAR(d["standard_error"].get<double>(), se, 1e-12);
  EXPECT_NEAR(d["dof"].get<double>(), dof, 1e-9);
  // Between 2 and 4 dof (two samples of 3): the half width lies between the table's t(0.975, 4)
  // = 2.776445 and t(0.975, 2) = 4.302653 standard errors.
  const double half = d["ci95"][1].get<double>() - d["difference"].get<double>();
  EXPECT_GE(half, 2.776445 * se * (1 - 1e-9));
  EXPECT_LE(half, 4.302653 * se * (1 + 1e-9));
  EXPECT_NEAR(d["difference"].get<double>() - d["ci95"][0].get<double>(), half, 1e-12);
  EXPECT_EQ(d["better"], "fb+ff");
  EXPECT_EQ(json["summary"]["fb"]["force_rms_n"]["direction"], "lower");
}

}  // namespace
}  // namespace tandem
