#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "tandem/core/format.hpp"

namespace tandem {

/// A table of named columns, one row per control tick, time first. Columns are declared before
/// the first row; rows are appended with begin_row() and filled with set(). Storage is one
/// contiguous row-major buffer: with reserve() called up front, recording does not allocate.
class TraceRecorder {
 public:
  /// Declares a column and returns its index (0-based, not counting time). Names must be unique
  /// and non-empty; throws InputError otherwise or when rows were already recorded.
  int add_column(std::string name);

  /// Index of a column by name, or -1.
  int find_column(std::string_view name) const;

  /// Reserves room for `rows` rows.
  void reserve(std::size_t rows);

  /// Starts a new row at `time_s`; its values are NaN until set.
  void begin_row(double time_s);

  /// Sets `column` of the current row. Requires a row begun and a valid column.
  void set(int column, double value);

  std::size_t rows() const { return times_s_.size(); }
  std::size_t columns() const { return names_.size(); }
  const std::vector<std::string>& names() const { return names_; }
  double time_s(std::size_t row) const { return times_s_[row]; }
  double value(std::size_t row, int column) const;

  /// All rows as CSV: header `time_s,<names...>`, numbers printed by format_double.
  std::string to_csv() const;

  /// Writes to_csv() to `path` through write_file_atomically.
  void write_csv(const std::filesystem::path& path) const;

 private:
  std::vector<std::string> names_;
  std::vector<double> times_s_;
  std::vector<double> values_;  // row-major, rows() x columns()
};

}  // namespace tandem
