#include "tandem/tasks/csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

struct Cell {
  std::string_view text;
  int col = 1;  // 1-based character column of the cell's first character
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::vector<Cell> split_cells(std::string_view line) {
  std::vector<Cell> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::string_view raw = line.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    std::size_t lead = 0;
    while (lead < raw.size() && (raw[lead] == ' ' || raw[lead] == '\t')) ++lead;
    cells.push_back({trim(raw), static_cast<int>(start + lead) + 1});
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

[[noreturn]] void fail(const std::filesystem::path& path, int line, int col,
                       const std::string& what) {
  std::ostringstream message;
  message << path.string() << ':' << line;
  if (col > 0) message << ':' << col;
  message << ": " << what;
  throw InputError(message.str());
}

}  // namespace

std::vector<std::string> split_names(std::string_view list, std::string_view what) {
  std::vector<std::string> names;
  for (const Cell& cell : split_cells(list)) {
    if (cell.text.empty()) {
      throw InputError(std::string(what) + ": empty name in list '" + std::string(list) + "'");
    }
    names.emplace_back(cell.text);
  }
  return names;
}

SampledCsv read_sampled_csv(const std::filesystem::path& path, const CsvReadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, 0, 0, "cannot open file");
  // `path:0` reads oddly; errors about the whole file name the path alone.
  const auto fail_file = [&](const std::string& what) {
    throw InputError(path.string() + ": " + what);
  };

  std::string line;
  int line_number = 0;
  if (!std::getline(in, line))
    fail_file("empty file, expected a header row starting with 'time_s'");
  ++line_number;
  if (line.size() >= 3 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);  // UTF-8 BOM
  const std::vector<Cell> header = split_cells(line);
  if (header.front().text != "time_s") {
    fail(path, 1, header.front().col,
         "expected the first header cell to be 'time_s', got '" + std::string(header.front().text) +
             "'");
  }
  std::vector<std::string> header_names;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i].text.empty()) fail(path, 1, header[i].col, "empty column name in header");
    for (std::size_t j = 0; j < i; ++j) {
      if (header_names[j] == header[i].text) {
        fail(path, 1, header[i].col, "duplicate column '" + std::string(header[i].text) + "'");
      }
    }
    header_names.emplace_back(header[i].text);
  }
  if (header_names.size() < 2) fail(path, 1, 0, "expected at least one data column after 'time_s'");

  SampledCsv table;
  table.path = path;
  std::vector<int> selected;  // field index of each kept column
  if (options.columns.empty()) {
    for (std::size_t i = 1; i < header_names.size(); ++i) {
      selected.push_back(static_cast<int>(i));
      table.columns.push_back(header_names[i]);
    }
  } else {
    for (const std::string& name : options.columns) {
      int found = -1;
      for (std::size_t i = 1; i < header_names.size(); ++i) {
        if (header_names[i] == name) found = static_cast<int>(i);
      }
      if (found < 0) {
        std::string have;
        for (std::size_t i = 1; i < header_names.size(); ++i) {
          have += (i > 1 ? ", " : "") + header_names[i];
        }
        fail(path, 1, 0, "missing column '" + name + "' (the header has: " + have + ")");
      }
      selected.push_back(found);
      table.columns.push_back(name);
    }
  }

  std::vector<double> times;
  std::vector<double> values;
  std::vector<int> line_of_row;
  bool blank_seen = false;
  int blank_line = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (trim(line).empty()) {
      if (!blank_seen) blank_line = line_number;
      blank_seen = true;
      continue;
    }
    if (blank_seen) fail(path, blank_line, 0, "empty line inside the data");
    const std::vector<Cell> cells = split_cells(line);
    if (cells.size() != header.size()) {
      fail(path, line_number, 0,
           "expected " + std::to_string(header.size()) + " cells as in the header, got " +
               std::to_string(cells.size()));
    }
    const auto parse = [&](std::size_t field) {
      const Cell& cell = cells[field];
      double value = 0.0;
      const char* first = cell.text.data();
      const char* last = first + cell.text.size();
      if (!cell.text.empty() && *first == '+') ++first;
      const auto [ptr, ec] = std::from_chars(first, last, value);
      if (cell.text.empty() || ec != std::errc() || ptr != last || !std::isfinite(value)) {
        fail(path, line_number, cell.col,
             "column '" + header_names[field] + "': expected a finite number, got '" +
                 std::string(cell.text) + "'");
      }
      return value;
    };
    times.push_back(parse(0));
    for (int field : selected) values.push_back(parse(static_cast<std::size_t>(field)));
    line_of_row.push_back(line_number);
  }

  const auto rows = static_cast<Eigen::Index>(times.size());
  if (rows < options.min_rows) {
    fail_file("too short: expected at least " + std::to_string(options.min_rows) +
              " data rows, got " + std::to_string(rows));
  }
  if (rows >= 2) {
    // The median step is the reference, so the message points at the odd step, not a neighbour.
    std::vector<double> steps(times.size() - 1);
    for (std::size_t i = 1; i < times.size(); ++i) steps[i - 1] = times[i] - times[i - 1];
    for (std::size_t i = 0; i < steps.size(); ++i) {
      if (!(steps[i] > 0.0))
        fail(path, line_of_row[i + 1], 1, "column 'time_s': time must increase");
    }
    std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2),
                     steps.end());
    const double dt = steps[steps.size() / 2];
    for (Eigen::Index i = 1; i < rows; ++i) {
      const double step =
          times[static_cast<std::size_t>(i)] - times[static_cast<std::size_t>(i - 1)];
      if (std::abs(step - dt) > options.time_tolerance * dt) {
        std::ostringstream what;
        what.precision(9);
        what << "column 'time_s': expected uniform sampling with step " << dt
             << " s, got a step of " << step << " s";
        fail(path, line_of_row[static_cast<std::size_t>(i)], 1, what.str());
      }
    }
    table.dt_s = (times.back() - times.front()) / static_cast<double>(rows - 1);
  }
  table.time_s = Eigen::Map<const Eigen::VectorXd>(times.data(), rows);
  table.values =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          values.data(), rows, static_cast<Eigen::Index>(selected.size()));
  return table;
}

}  // namespace tandem
