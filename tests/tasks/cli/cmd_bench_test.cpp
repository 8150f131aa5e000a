// `tandem bench` as a user runs it: both reports, claims checked (exit 1 naming a false one) with
// their levels (--strict: exit 1 on one that holds only on the mean), variants of a claims file
// as tables of their own, the same metrics and verdicts for any number of worker processes and
// with or without --record (which adds each run's recording.json), exit 2 for bad input; and
// `compare`'s Welch interval against a hand computation from its own runs.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_test_support.hpp"

namespace tandem {
namespace {

namespace fs = std::filesystem;
using cli_test::Result;
using cli_test::slurp;

class CmdBenchTest : public cli_test::CliTest {};

// Every run's metrics of a bench.json and every table's summary and claims with their verdicts,
// without timing (wall-clock varies run to run).
nlohmann::json metrics_of(const nlohmann::json& bench) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& task : bench["tasks"]) {
    for (const auto& run : task["runs"]) {
      // Its folder inside the bench's (the benches being compared have their own).
      const fs::path dir(run["dir"].get<std::string>());
      out.push_back({task["name"], run["controller"], run["seed"], run["status"], run["metrics"],
                     dir.lexically_relative(*dir.begin()).string()});
    }
    out.push_back(task["summary"]);
    out.push_back(task["claims"]);
    out.push_back(task["overrides"]);
  }
  out.push_back(bench["claims"]);
  return out;
}

// A data folder for TANDEM_DATA_DIR whose only file is tasks/claims/<task>.toml (the plant tasks
// read nothing else from it).
void write_claims(const fs::path& data, const std::string& task, const std::string& text) {
  fs::create_directories(data / "tasks" / "claims");
  std::ofstream(data / "tasks" / "claims" / (task + ".toml"), std::ios::binary) << text;
}

// moving-contact's claims and a variant that runs fb+ff alone on a stiffer environment, each
// claim true on the mean by construction whatever the numbers: a metric against itself (<=) and
// a non-negative rms (>= 0). fb has no noise (the same over seeds), fb+ff has.
const char* const kVariantClaims = R"(claims = [
  { lhs = "fb.force_rms_n", op = "<=", rhs = "fb.force_rms_n", why = "itself" },
  { lhs = "fb+ff.force_rms_n", op = "<=", rhs = "fb+ff.force_rms_n", why = "itself" },
]

[[variant]]
name = "stiff"
why = "a stiffer environment"
set = { env.stiffness_n_per_m = 800 }
claims = [ { lhs = "fb+ff.force_rms_n", op = ">=", rhs = 0.0 } ]
)";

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
    EXPECT_NE(claim["level"], "fails") << claim;
    EXPECT_TRUE(claim["interval"]["ci95"].is_array()) << claim;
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

// One seed gives no interval: every claim that holds holds on the mean only, named on stderr;
// the exit status is 0, and 1 under --strict.
TEST_F(CmdBenchTest, StrictExitsOneWhenAClaimHoldsOnlyOnTheMean) {
  const Result r = run("bench moving-contact --seeds 1 --out b --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  auto json = nlohmann::json::parse(slurp(dir_ / "b" / "bench.json"));
  const int checked = json["claims"]["checked"].get<int>();
  ASSERT_GT(checked, 0);
  EXPECT_EQ(json["claims"]["failed"], 0);
  EXPECT_EQ(json["claims"]["holds"], 0);
  EXPECT_EQ(json["claims"]["holds_on_mean"], checked);
  EXPECT_EQ(json["claims"]["strict"], false);
  for (const auto& claim : json["tasks"][0]["claims"]) {
    EXPECT_EQ(claim["level"], "holds on the mean") << claim;
    EXPECT_EQ(claim["reason"], "1 seed: no interval") << claim;
    EXPECT_EQ(claim["interval"]["kind"], "none") << claim;
    EXPECT_TRUE(claim["interval"]["ci95"][0].is_null()) << claim;
  }
  EXPECT_NE(r.err.find("claim holds only on the mean: moving-contact: fb+ff.force_rms_n <= 0.1 * "
                       "fb.force_rms_n (1 seed: no interval; "),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("claim failed"), std::string::npos) << r.err;
  const std::string md = slurp(dir_ / "b" / "bench.md");
  EXPECT_NE(md.find("| none (1 seed) | holds on the mean |"), std::string::npos) << md;

  const Result strict = run("bench moving-contact --seeds 1 --strict --out s --quiet");
  EXPECT_EQ(strict.status, 1) << strict.err;
  EXPECT_NE(strict.err.find("claim holds only on the mean (fails under --strict): moving-contact"),
            std::string::npos)
      << strict.err;
  json = nlohmann::json::parse(slurp(dir_ / "s" / "bench.json"));
  EXPECT_EQ(json["claims"]["strict"], true);
  EXPECT_EQ(json["claims"]["failed"], 0);  // failed counts the mean rule's failures only
}

// A claim of a metric against itself holds on the mean (equal means); when the seeds spread it
// (fb+ff) its Welch interval is centred on 0 and reaches over it: holds on the mean, and
// --strict makes that exit 1; without spread (fb) the interval is the point 0: holds. The
// variant's claim (rms >= 0) holds; its table has fb+ff only.
TEST_F(CmdBenchTest, VariantsRunAsTablesOfTheirOwn) {
  write_claims(dir_ / "data", "moving-contact", kVariantClaims);
  const std::string env = "TANDEM_DATA_DIR=data";
  const Result r = run("bench moving-contact --seeds 2 --jobs 2 --out b --quiet", env);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto json = nlohmann::json::parse(slurp(dir_ / "b" / "bench.json"));
  ASSERT_EQ(json["tasks"].size(), 2U);
  const auto& base = json["tasks"][0];
  const auto& stiff = json["tasks"][1];
  EXPECT_EQ(base["name"], "moving-contact");
  EXPECT_TRUE(base["variant"].is_null());
  EXPECT_EQ(stiff["task"], "moving-contact");
  EXPECT_EQ(stiff["name"], "moving-contact[stiff]");
  EXPECT_EQ(stiff["variant"], "stiff");
  EXPECT_EQ(stiff["variant_why"], "a stiffer environment");
  EXPECT_EQ(stiff["controllers"], nlohmann::json::array({"fb+ff"}));
  EXPECT_EQ(stiff["overrides"], nlohmann::json::array({"env.stiffness_n_per_m=800"}));
  EXPECT_EQ(stiff["params"]["env.stiffness_n_per_m"], 800.0);
  EXPECT_EQ(base["params"]["env.stiffness_n_per_m"], 500.0);
  ASSERT_EQ(stiff["runs"].size(), 2U);  // fb+ff x 2 seeds
  for (const auto& run : stiff["runs"]) {
    EXPECT_EQ(run["controller"], "fb+ff");
    const fs::path folder = dir_ / "b" / "runs" / "moving-contact[stiff]" / "fb+ff" /
                            ("seed-" + std::to_string(run["seed"].get<int>()));
    EXPECT_TRUE(fs::exists(folder / "metrics.json")) << folder;
  }
  ASSERT_EQ(stiff["claims"].size(), 1U);
  EXPECT_EQ(stiff["claims"][0]["origin"], "tasks/claims/moving-contact.toml:10:12");
  EXPECT_TRUE(stiff["claims"][0]["holds"]);
  // The stiffer environment changes the result (else the variant would test nothing).
  EXPECT_NE(stiff["summary"]["fb+ff"]["force_rms_n"]["mean"],
            base["summary"]["fb+ff"]["force_rms_n"]["mean"]);

  const auto& point = base["claims"][0];
  EXPECT_EQ(point["interval"]["kind"], "point");
  EXPECT_EQ(point["interval"]["ci95"], nlohmann::json::array({0.0, 0.0}));
  EXPECT_EQ(point["level"], "holds");
  const auto& self = base["claims"][1];
  EXPECT_TRUE(self["holds"]);
  EXPECT_EQ(self["interval"]["kind"], "welch");
  EXPECT_EQ(self["interval"]["of"], "fb+ff.force_rms_n - fb+ff.force_rms_n");
  EXPECT_EQ(self["interval"]["against"], 0.0);
  const double low = self["interval"]["ci95"][0].get<double>();
  const double high = self["interval"]["ci95"][1].get<double>();
  EXPECT_NEAR(low, -high, 1e-12 * std::abs(high));
  ASSERT_GT(high, 0.0) << "the seeds must spread fb.force_rms_n for this test";
  EXPECT_EQ(self["level"], "holds on the mean");

  const std::string md = slurp(dir_ / "b" / "bench.md");
  EXPECT_NE(md.find("## moving-contact[stiff] (2 seeds)"), std::string::npos) << md;
  EXPECT_NE(md.find("Variant `stiff` of moving-contact: a stiffer environment."), std::string::npos)
      << md;
  EXPECT_NE(md.find("| metric | better | fb+ff |"), std::string::npos) << md;
  EXPECT_NE(md.find("3 claims checked: 2 hold, 1 hold on the mean only, 0 failed."),
            std::string::npos)
      << md;
  EXPECT_NE(r.err.find("claim holds only on the mean: moving-contact: fb+ff.force_rms_n <= "
                       "fb+ff.force_rms_n (lhs - bound: 95 % interval ["),
            std::string::npos)
      << r.err;

  EXPECT_EQ(run("bench moving-contact --seeds 2 --strict --out s --quiet", env).status, 1);
  // --set applies to the variant too, after its own set.
  const Result set =
      run("bench moving-contact --seeds 1 --set env.stiffness_n_per_m=900 --out set --quiet", env);
  ASSERT_EQ(set.status, 0) << set.err;
  const auto set_json = nlohmann::json::parse(slurp(dir_ / "set" / "bench.json"));
  EXPECT_EQ(set_json["tasks"][1]["params"]["env.stiffness_n_per_m"], 900.0);
}

TEST_F(CmdBenchTest, ABadVariantExitsTwoNamingItsPlace) {
  write_claims(dir_ / "data", "moving-contact",
               "[[variant]]\nname = \"x\"\nset = { rc.nope = 1 }\n"
               "claims = [ { lhs = \"fb.force_rms_n\", op = \"<\", rhs = 1 } ]\n");
  const Result r = run("bench moving-contact --out b --quiet", "TANDEM_DATA_DIR=data");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("tasks/claims/moving-contact.toml:3:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("unknown parameter 'rc.nope'"), std::string::npos) << r.err;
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

// The same with a variant (its runs in the same pool, after the task's): identical metrics,
// verdicts and traces, and the same bench.md but for its timing.
TEST_F(CmdBenchTest, OneOrTwoWorkersGiveIdenticalVariants) {
  write_claims(dir_ / "data", "moving-contact", kVariantClaims);
  const std::string env = "TANDEM_DATA_DIR=data";
  ASSERT_EQ(run("bench moving-contact coaching --seeds 2 --jobs 1 --out j1 --quiet", env).status,
            0);
  ASSERT_EQ(run("bench moving-contact coaching --seeds 2 --jobs 2 --out j2 --quiet", env).status,
            0);
  const auto a = nlohmann::json::parse(slurp(dir_ / "j1" / "bench.json"));
  const auto b = nlohmann::json::parse(slurp(dir_ / "j2" / "bench.json"));
  ASSERT_EQ(a["tasks"].size(), 3U);
  EXPECT_EQ(a["tasks"][1]["name"], "moving-contact[stiff]");
  EXPECT_EQ(metrics_of(a), metrics_of(b));
  const fs::path trace =
      fs::path("runs") / "moving-contact[stiff]" / "fb+ff" / "seed-2" / "trace.csv";
  EXPECT_FALSE(slurp(dir_ / "j1" / trace).empty());
  EXPECT_EQ(slurp(dir_ / "j1" / trace), slurp(dir_ / "j2" / trace));
  // bench.md without its timing: the header line and the timing rows.
  const auto untimed_md = [](const std::string& md) {
    std::string out;
    std::istringstream in(md);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("Bench: ", 0) == 0 || line.find("real-time factor") != std::string::npos ||
          line.find("share of wall time") != std::string::npos) {
        continue;
      }
      out += line + "\n";
    }
    return out;
  };
  EXPECT_EQ(untimed_md(slurp(dir_ / "j1" / "bench.md")),
            untimed_md(slurp(dir_ / "j2" / "bench.md")));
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
