#include "tandem/engine/trace_recorder.hpp"

#include <cassert>
#include <charconv>
#include <cmath>
#include <limits>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/atomic_file.hpp"

namespace tandem {

int TraceRecorder::add_column(std::string name) {
  if (!times_s_.empty()) {
    throw InputError("trace: column '" + name + "' added after the first row");
  }
  if (name.empty() || name == "time_s") {
    throw InputError("trace: column name must be non-empty and not 'time_s', got '" + name + "'");
  }
  if (name.find_first_of(",\"\n\r") != std::string::npos) {
    throw InputError("trace: column name '" + name + "' contains a comma, quote or newline");
  }
  if (find_column(name) >= 0) {
    throw InputError("trace: duplicate column '" + name + "'");
  }
  names_.push_back(std::move(name));
  return static_cast<int>(names_.size()) - 1;
}

int TraceRecorder::find_column(std::string_view name) const {
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

void TraceRecorder::reserve(std::size_t rows) {
  times_s_.reserve(rows);
  values_.reserve(rows * names_.size());
}

void TraceRecorder::begin_row(double time_s) {
  times_s_.push_back(time_s);
  values_.resize(values_.size() + names_.size(), std::numeric_limits<double>::quiet_NaN());
}

void TraceRecorder::set(int column, double value) {
  assert(!times_s_.empty());
  assert(column >= 0 && static_cast<std::size_t>(column) < names_.size());
  values_[(times_s_.size() - 1) * names_.size() + static_cast<std::size_t>(column)] = value;
}

double TraceRecorder::value(std::size_t row, int column) const {
  assert(row < rows());
  assert(column >= 0 && static_cast<std::size_t>(column) < names_.size());
  return values_[row * names_.size() + static_cast<std::size_t>(column)];
}

std::string TraceRecorder::to_csv() const {
  std::string out = "time_s";
  for (const auto& name : names_) {
    out += ',';
    out += name;
  }
  out += '\n';
  out.reserve(out.size() + rows() * (names_.size() + 1) * 12);
  for (std::size_t r = 0; r < rows(); ++r) {
    out += format_double(times_s_[r]);
    for (std::size_t c = 0; c < names_.size(); ++c) {
      out += ',';
      out += format_double(values_[r * names_.size() + c]);
    }
    out += '\n';
  }
  return out;
}

void TraceRecorder::write_csv(const std::filesystem::path& path) const {
  write_file_atomically(path, to_csv());
}

}  // namespace tandem
