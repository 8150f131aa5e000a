// `tandem report` as a user runs it: the page of a run with and without a recording, of a
// comparison and of a bench, byte-identical when made twice, and clear errors for folders it
// cannot read.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_test_support.hpp"

namespace tandem {
namespace {

namespace fs = std::filesystem;
using cli_test::Result;
using cli_test::slurp;

class CmdReportTest : public cli_test::CliTest {};

TEST_F(CmdReportTest, ARunWithItsRecordingGivesOneSelfContainedPage) {
  ASSERT_EQ(run("run lwr-pair --record --quiet --out r").status, 0);
  ASSERT_TRUE(fs::exists(dir_ / "r" / "recording.json"));
  const Result r = run("report r");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = slurp(dir_ / "r" / "report.html");
  EXPECT_EQ(html.rfind("<!doctype html>", 0), 0U);
  EXPECT_NE(html.find("<title>tandem report: lwr-pair coupled seed 1</title>"), std::string::npos);
  EXPECT_NE(html.find("\"format\":\"tandem-recording\""), std::string::npos);
  // Offline: no script or style is fetched from anywhere.
  EXPECT_EQ(html.find("<script src="), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  // The data element cannot be closed early by the data: one "</script>" per script element.
  std::size_t closes = 0;
  for (std::size_t at = html.find("</script>"); at != std::string::npos;
       at = html.find("</script>", at + 1)) {
    ++closes;
  }
  EXPECT_EQ(closes, 2U);
  // The same folder gives the same bytes.
  ASSERT_EQ(run("report r --out again.html").status, 0);
  EXPECT_EQ(slurp(dir_ / "again.html"), html);
}

TEST_F(CmdReportTest, APlantRunWithoutRecordingStillGetsItsPlots) {
  ASSERT_EQ(run("run force-adapt --set periods=2 --quiet --out f").status, 0);
  ASSERT_FALSE(fs::exists(dir_ / "f" / "recording.json"));
  const Result r = run("report f");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = slurp(dir_ / "f" / "report.html");
  EXPECT_NE(html.find("\"recording\":null"), std::string::npos);
  EXPECT_NE(html.find("\"columns\":[\"time_s\",\"tool_x_m\""), std::string::npos);
}

// The page's DATA element, parsed.
nlohmann::json page_data(const std::string& html) {
  const std::string open = "id=\"tandem-data\">";
  const std::size_t begin = html.find(open) + open.size();
  return nlohmann::json::parse(html.substr(begin, html.find("</script>", begin) - begin));
}

// Past 20000 rows the page keeps every k-th row of the trace, k = ceil(rows / 20000), the rows
// the viewer draws: 25000 rows give k = 2 and rows 0, 2, 4, ... of trace.csv.
TEST_F(CmdReportTest, ALongTraceIsThinnedToTheRowsTheViewerDraws) {
  ASSERT_EQ(run("run moving-contact --controller fb+ff --set duration_s=25 --quiet --out m").status,
            0);
  ASSERT_EQ(run("report m").status, 0);
  const auto trace = page_data(slurp(dir_ / "m" / "report.html"))["run"]["trace"];
  EXPECT_EQ(trace["rows"], 25000);
  EXPECT_EQ(trace["decimation"], 2);
  ASSERT_EQ(trace["data"][0].size(), 12500U);
  std::istringstream csv(slurp(dir_ / "m" / "trace.csv"));
  std::string line;
  std::getline(csv, line);  // header
  for (int row = 0; row < 5; ++row) {
    std::getline(csv, line);
    if (row % 2 == 0) {
      EXPECT_EQ(trace["data"][0][row / 2].get<double>(), std::stod(line.substr(0, line.find(','))))
          << "row " << row;
    }
  }
  const std::string short_run = "run moving-contact --set duration_s=4 --quiet --out s";
  ASSERT_EQ(run(short_run).status, 0);
  ASSERT_EQ(run("report s").status, 0);
  const auto whole = page_data(slurp(dir_ / "s" / "report.html"))["run"]["trace"];
  EXPECT_EQ(whole["decimation"], 1);
  EXPECT_EQ(whole["data"][0].size(), whole["rows"].get<std::size_t>());
}

TEST_F(CmdReportTest, AComparisonGetsOnePage) {
  ASSERT_EQ(run("compare lwr-pair --controllers coupled,uncoupled --quiet --out c").status, 0);
  const Result r = run("report c");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = slurp(dir_ / "c" / "report.html");
  EXPECT_NE(html.find("{\"kind\":\"compare\""), std::string::npos);
  EXPECT_NE(html.find("\"controller\":\"uncoupled\""), std::string::npos);
}

TEST_F(CmdReportTest, CompareRecordsEveryRunWhenAsked) {
  ASSERT_EQ(run("compare lwr-pair --controllers coupled,uncoupled --record --quiet --out c").status,
            0);
  EXPECT_TRUE(fs::exists(dir_ / "c" / "coupled" / "seed-1" / "recording.json"));
  EXPECT_TRUE(fs::exists(dir_ / "c" / "uncoupled" / "seed-1" / "recording.json"));
  ASSERT_EQ(run("compare lwr-pair --controllers coupled --quiet --out d").status, 0);
  EXPECT_FALSE(fs::exists(dir_ / "d" / "coupled" / "seed-1" / "recording.json"));
}

// A bench folder: bench.json as it is, and of each run folder its per-cycle metrics and whether
// it holds a recording (the one run recorded here).
TEST_F(CmdReportTest, ABenchGetsOnePageWithItsRunsCycles) {
  ASSERT_EQ(run("bench lwr-pair --seeds 1 --record --out b --quiet").status, 0);
  fs::remove(dir_ / "b" / "runs" / "lwr-pair" / "uncoupled" / "seed-1" / "recording.json");
  const Result r = run("report b");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = slurp(dir_ / "b" / "report.html");
  EXPECT_NE(html.find("<title>tandem report: bench: lwr-pair</title>"), std::string::npos);
  EXPECT_NE(html.find("{\"kind\":\"bench\""), std::string::npos);
  EXPECT_NE(html.find("\"claims_file\""), std::string::npos);  // bench.json itself
  EXPECT_NE(html.find("{\"task\":\"lwr-pair\",\"controller\":\"coupled\",\"seed\":1,\"cycles\":"),
            std::string::npos);
  EXPECT_NE(html.find("\"controller\":\"coupled\",\"seed\":1,\"cycles\":[],\"recording\":true"),
            std::string::npos);
  EXPECT_NE(html.find("\"controller\":\"uncoupled\",\"seed\":1,\"cycles\":[],\"recording\":false"),
            std::string::npos);
  ASSERT_EQ(run("report b --out again.html").status, 0);
  EXPECT_EQ(slurp(dir_ / "again.html"), html);
  // bench.json alone (the run folders gone): the tables and claims, no learning curves.
  fs::remove_all(dir_ / "b" / "runs");
  ASSERT_EQ(run("report b").status, 0);
  EXPECT_NE(slurp(dir_ / "b" / "report.html")
                .find("\"controller\":\"coupled\",\"seed\":1,\"cycles\":null,\"recording\":false"),
            std::string::npos);
}

// A bench.json that is not one, and a run's broken metrics.json, are errors naming the file; no
// page is written.
TEST_F(CmdReportTest, ABrokenBenchFolderIsAnErrorNamingTheFile) {
  fs::create_directories(dir_ / "notbench");
  write("notbench/bench.json", "{\"runs\": []}");
  const Result r = run("report notbench");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("report: notbench/bench.json is not a bench.json (expected an object "
                       "with a 'tasks' array)"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "notbench" / "report.html"));
  write("notbench/bench.json", "{\"tasks\": [{\"task\": \"t\", \"runs\": [{\"seed\": 1}]}]}");
  const Result seedless = run("report notbench");
  EXPECT_EQ(seedless.status, 2);
  EXPECT_NE(seedless.err.find("a run of task 't' lacks its 'controller' or 'seed'"),
            std::string::npos)
      << seedless.err;

  ASSERT_EQ(run("bench moving-contact --seeds 1 --out b --quiet").status, 0);
  write("b/runs/moving-contact/fb/seed-1/metrics.json", "{ not json");
  const Result broken = run("report b");
  EXPECT_EQ(broken.status, 2);
  EXPECT_NE(broken.err.find("b/runs/moving-contact/fb/seed-1/metrics.json is not JSON"),
            std::string::npos)
      << broken.err;
  EXPECT_FALSE(fs::exists(dir_ / "b" / "report.html"));
}

TEST_F(CmdReportTest, FoldersItCannotReadAreErrorsNamingThem) {
  fs::create_directories(dir_ / "empty");
  const Result empty = run("report empty");
  EXPECT_EQ(empty.status, 2);
  EXPECT_NE(empty.err.find("report: empty holds no metrics.json (a `tandem run` folder), "
                           "compare.json (a `tandem compare` folder) or bench.json (a `tandem "
                           "bench` folder)"),
            std::string::npos)
      << empty.err;
  EXPECT_FALSE(fs::exists(dir_ / "empty" / "report.html"));
  const Result missing = run("report nowhere");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("nowhere is not a folder"), std::string::npos) << missing.err;
  fs::create_directories(dir_ / "bad");
  write("bad/metrics.json", "{ not json");
  const Result bad = run("report bad");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("bad/metrics.json is not JSON"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace tandem
