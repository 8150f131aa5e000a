// `tandem report DIR`: one self-contained HTML file (DIR/report.html) for a run, a comparison or
// a bench: the data as JSON and the viewer's JavaScript bundle (report/, built with the binary
// and linked into it), so that the page opens from disk without a network.
#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "commands.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/engine/atomic_file.hpp"

// The bundle, linked in by report_bundle.cpp.
extern "C" const char tandem_report_bundle_begin[];
extern "C" const char tandem_report_bundle_end[];

namespace tandem::cli {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("report: cannot read " + path.string());
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

Json read_json(const fs::path& path) {
  try {
    return Json::parse(read_text(path));
  } catch (const Json::parse_error& e) {
    throw InputError("report: " + path.string() + " is not JSON: " + e.what());
  }
}

// The viewer draws at most this many rows of a trace (report/src/plots.js, kMaxPlotRows).
constexpr std::size_t kMaxPlotRows = 20000;

// trace.csv, column-major: `time_s` and every column; nan and inf cells become null. Past
// kMaxPlotRows rows only every k-th row is kept, k = ceil(rows / kMaxPlotRows), as the viewer
// would draw them: the page stays small and shows the same plots.
Json read_trace(const fs::path& path, std::int64_t every) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return nullptr;
  std::string line;
  if (!std::getline(in, line)) throw InputError("report: " + path.string() + " is empty");
  std::vector<std::string> names;
  {
    std::stringstream header(line);
    std::string name;
    while (std::getline(header, name, ',')) names.push_back(name);
  }
  if (names.empty() || names.front() != "time_s") {
    throw InputError("report: " + path.string() + ":1: expected a header starting with time_s");
  }
  std::vector<std::vector<double>> columns(names.size());
  std::size_t rows = 0;
  for (std::size_t line_no = 2; std::getline(in, line); ++line_no) {
    if (line.empty()) continue;
    std::size_t column = 0;
    std::size_t start = 0;
    while (start <= line.size()) {
      const std::size_t end = std::min(line.find(',', start), line.size());
      if (column >= names.size()) {
        throw InputError("report: " + path.string() + ":" + std::to_string(line_no) +
                         ": more cells than the header's " + std::to_string(names.size()));
      }
      const std::string_view cell(line.data() + start, end - start);
      double value = 0.0;
      const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
      if (ec != std::errc() || ptr != cell.data() + cell.size()) {
        if (cell == "nan" || cell == "inf" || cell == "-inf") {
          value = std::numeric_limits<double>::quiet_NaN();
        } else {
          throw InputError("report: " + path.string() + ":" + std::to_string(line_no) +
                           ": column '" + names[column] + "' expects a number, got '" +
                           std::string(cell) + "'");
        }
      }
      columns[column].push_back(value);
      ++column;
      start = end + 1;
    }
    if (column != names.size()) {
      throw InputError("report: " + path.string() + ":" + std::to_string(line_no) + ": " +
                       std::to_string(column) + " cells, the header has " +
                       std::to_string(names.size()));
    }
    ++rows;
  }
  const std::size_t k = rows > kMaxPlotRows ? (rows + kMaxPlotRows - 1) / kMaxPlotRows : 1;
  Json data = Json::array();
  for (const auto& column : columns) {
    Json kept = Json::array();
    for (std::size_t i = 0; i < column.size(); i += k) {
      kept.push_back(std::isfinite(column[i]) ? Json(column[i]) : Json(nullptr));
    }
    data.push_back(std::move(kept));
  }
  Json trace = Json::object();
  trace["columns"] = names;
  trace["rows"] = rows;
  trace["every"] = every;
  trace["decimation"] = k;
  trace["data"] = std::move(data);
  return trace;
}

std::int64_t trace_every(const Json& metrics) {
  const auto timing = metrics.find("timing");
  if (timing == metrics.end()) return 1;
  const auto every = timing->find("trace_every");
  return every != timing->end() && every->is_number_integer() ? every->get<std::int64_t>() : 1;
}

Json run_data(const fs::path& dir, bool with_trace) {
  Json run = Json::object();
  run["metrics"] = read_json(dir / "metrics.json");
  run["trace"] = with_trace ? read_trace(dir / "trace.csv", trace_every(run["metrics"])) : nullptr;
  run["recording"] =
      fs::exists(dir / "recording.json") ? read_json(dir / "recording.json") : Json(nullptr);
  return run;
}

std::string html_escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string label_of(const Json& metrics) {
  std::string label = metrics.value("task", std::string("run"));
  if (metrics.contains("controller")) label += " " + metrics["controller"].get<std::string>();
  if (metrics.contains("seed")) label += " seed " + std::to_string(metrics["seed"].get<long>());
  return label;
}

// A bench table's name: its task's, or `task[variant]` for a variant (the folder of its runs);
// a bench.json from before variants has only `task`.
std::string table_name(const Json& task) {
  if (task.contains("name") && task["name"].is_string()) return task["name"].get<std::string>();
  return task["task"].get<std::string>();
}

// A `tandem bench` folder: bench.json and, per run, what the page needs of its folder
// (runs/<name>/<controller>/seed-<N>/, name as table_name): the per-cycle metrics and whether it
// has a recording.
Json bench_data(const fs::path& dir) {
  const fs::path bench_path = dir / "bench.json";
  Json bench = read_json(bench_path);
  if (!bench.is_object() || !bench.contains("tasks") || !bench["tasks"].is_array()) {
    throw InputError("report: " + bench_path.string() +
                     " is not a bench.json (expected an object with a 'tasks' array)");
  }
  Json runs = Json::array();
  for (const Json& task : bench["tasks"]) {
    const auto runs_of_task = task.find("runs");
    if (!task.is_object() || !task.contains("task") || !task["task"].is_string() ||
        runs_of_task == task.end() || !runs_of_task->is_array()) {
      throw InputError("report: " + bench_path.string() +
                       ": every entry of 'tasks' needs a 'task' name and a 'runs' array");
    }
    const std::string name = table_name(task);
    for (const Json& entry : *runs_of_task) {
      if (!entry.is_object() || !entry.contains("controller") || !entry["controller"].is_string() ||
          !entry.contains("seed") || !entry["seed"].is_number_integer()) {
        throw InputError("report: " + bench_path.string() + ": a run of task '" + name +
                         "' lacks its 'controller' or 'seed'");
      }
      const std::string controller = entry["controller"].get<std::string>();
      const long seed = entry["seed"].get<long>();
      const fs::path run_dir = dir / "runs" / name / controller / ("seed-" + std::to_string(seed));
      Json run = Json::object();
      run["task"] = name;
      run["controller"] = controller;
      run["seed"] = seed;
      run["cycles"] = nullptr;
      if (fs::exists(run_dir / "metrics.json")) {
        const Json metrics = read_json(run_dir / "metrics.json");
        if (metrics.contains("cycles")) run["cycles"] = metrics["cycles"];
      }
      run["recording"] = fs::exists(run_dir / "recording.json");
      runs.push_back(std::move(run));
    }
  }
  return Json{{"bench", std::move(bench)}, {"runs", std::move(runs)}};
}

}  // namespace

std::string report_html(const fs::path& dir) {
  Json data = Json::object();
  std::string title;
  if (fs::exists(dir / "metrics.json")) {
    data["kind"] = "run";
    Json run = run_data(dir, true);
    title = label_of(run["metrics"]);
    data["title"] = title;
    data["run"] = std::move(run);
  } else if (fs::exists(dir / "compare.json")) {
    data["kind"] = "compare";
    Json compare = read_json(dir / "compare.json");
    Json runs = Json::array();
    for (const Json& entry : compare.value("runs", Json::array())) {
      const std::string controller = entry.value("controller", std::string());
      const long seed = entry.value("seed", 0L);
      const fs::path run_dir = dir / controller / ("seed-" + std::to_string(seed));
      Json run = Json::object();
      run["controller"] = controller;
      run["seed"] = seed;
      run["metrics"] =
          fs::exists(run_dir / "metrics.json") ? read_json(run_dir / "metrics.json") : entry;
      run["trace"] = nullptr;
      runs.push_back(std::move(run));
    }
    title = compare.value("task", std::string("compare")) + " compare";
    data["title"] = title;
    data["compare"] = Json{{"compare", std::move(compare)}, {"runs", std::move(runs)}};
  } else if (fs::exists(dir / "bench.json")) {
    data["kind"] = "bench";
    Json bench = bench_data(dir);
    std::string names;
    for (const Json& task : bench["bench"]["tasks"]) {
      names += (names.empty() ? "" : ", ") + table_name(task);
    }
    title =
        std::string(bench["bench"].value("quick", false) ? "quick bench" : "bench") + ": " + names;
    data["title"] = title;
    data["bench"] = std::move(bench);
  } else {
    throw InputError("report: " + dir.string() +
                     " holds no metrics.json (a `tandem run` folder), compare.json (a `tandem "
                     "compare` folder) or bench.json (a `tandem bench` folder)");
  }
  std::string json = data.dump();
  // No "</script>" inside the data element: every '<' as its JSON escape.
  std::string safe;
  safe.reserve(json.size());
  for (const char c : json) {
    if (c == '<') {
      safe += "\\u003c";
    } else {
      safe += c;
    }
  }
  const std::string_view bundle(
      tandem_report_bundle_begin,
      static_cast<std::size_t>(tandem_report_bundle_end - tandem_report_bundle_begin));
  std::string html;
  html.reserve(safe.size() + bundle.size() + 512);
  html += "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>tandem report: ";
  html += html_escape(title);
  html += "</title></head>\n<body><div id=\"tandem-app\"></div>\n";
  html += "<script type=\"application/json\" id=\"tandem-data\">";
  html += safe;
  html += "</script>\n<script>";
  html += bundle;
  html += "</script>\n</body></html>\n";
  return html;
}

void add_report_commands(CLI::App& app, int& /*exit_code*/) {
  auto* report = app.add_subcommand(
      "report",
      "Write DIR/report.html: plots, tables and the 3D replay of a run, a comparison or a bench");
  auto dir = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  report
      ->add_option("dir", *dir, "The folder of a `tandem run`, `tandem compare` or `tandem bench`")
      ->required();
  report->add_option("--out", *out, "The HTML file to write (default DIR/report.html)");
  report->callback([dir, out]() {
    const fs::path folder(*dir);
    if (!fs::is_directory(folder)) {
      throw InputError("report: " + folder.string() + " is not a folder");
    }
    const fs::path target = out->empty() ? folder / "report.html" : fs::path(*out);
    const std::string html = report_html(folder);
    write_file_atomically(target, html);
    std::printf("wrote %s (%.1f MB)\n", target.string().c_str(),
                static_cast<double>(html.size()) / 1e6);
  });
}

}  // namespace tandem::cli
