#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "tandem/core/format.hpp"

namespace tandem {

/// A table of named columns, one row per control tick, time first. Columns are declared before
/// the first row; rows are appended with begin_row() and filled with set().
///
/// Two modes:
/// - in memory (the default): rows are kept in one contiguous row-major buffer and can be read
///   back (value(), to_csv()); with reserve() called up front, recording does not allocate;
/// - streamed (stream_to()): each finished row is printed into a fixed text buffer that is
///   written to `<path>.partial` whenever it fills, so memory stays bounded whatever the episode
///   length; commit() renames the file to `<path>` and discard() (or the destructor) removes it,
///   so no half-written trace is ever left under the final name.
/// With set_decimation(n) only every n-th begun row is kept (rows 0, n, 2n, ...); set() on a
/// skipped row does nothing.
class TraceRecorder {
 public:
  TraceRecorder() = default;
  ~TraceRecorder();
  TraceRecorder(TraceRecorder&& other) noexcept;
  TraceRecorder& operator=(TraceRecorder&& other) noexcept;
  TraceRecorder(const TraceRecorder&) = delete;
  TraceRecorder& operator=(const TraceRecorder&) = delete;

  /// Declares a column and returns its index (0-based, not counting time). Names must be unique
  /// and non-empty; throws InputError otherwise or when rows were already recorded.
  int add_column(std::string name);

  /// Index of a column by name, or -1.
  int find_column(std::string_view name) const;

  /// Keeps one row in `every` (>= 1; InputError otherwise). Call before the first row.
  void set_decimation(std::int64_t every);
  std::int64_t decimation() const { return every_; }

  /// Streams rows to `path` (see the class comment). Call before the first row; the file (and
  /// missing parent folders) is created at the first row; begin_row() throws InputError naming
  /// the path when it cannot be opened.
  void stream_to(const std::filesystem::path& path);
  bool streaming() const { return file_ != nullptr || stream_pending_; }
  /// Flushes the streamed rows and renames `<path>.partial` to `<path>`. Throws InputError on a
  /// write error. Does nothing in memory mode.
  void commit();
  /// Removes the partial file of a stream that is not committed.
  void discard();

  /// Reserves room for `rows` rows (in memory mode).
  void reserve(std::size_t rows);

  /// Starts a new row at `time_s`; its values are NaN until set. Returns whether the row is kept
  /// (false for rows skipped by the decimation).
  bool begin_row(double time_s);

  /// Sets `column` of the current row. Requires a row begun and a valid column.
  void set(int column, double value) {
    if (row_ != nullptr) row_[static_cast<std::size_t>(column)] = value;
  }

  /// Rows begun (kept or skipped).
  std::int64_t rows_begun() const { return begun_; }
  /// Rows kept: in memory (the open row included), or streamed.
  std::size_t rows() const { return static_cast<std::size_t>(kept_); }
  std::size_t columns() const { return names_.size(); }
  const std::vector<std::string>& names() const { return names_; }
  /// Reading back works in memory mode only.
  double time_s(std::size_t row) const;
  double value(std::size_t row, int column) const;

  /// All rows as CSV (memory mode): header `time_s,<names...>`, numbers printed by
  /// format_double.
  std::string to_csv() const;

  /// Writes to_csv() to `path` through write_file_atomically (memory mode).
  void write_csv(const std::filesystem::path& path) const;

 private:
  void finish_row();
  void open_stream();
  void flush_text();
  void append_number(double value);

  std::vector<std::string> names_;
  std::vector<double> times_s_;
  std::vector<double> values_;   // row-major, rows() x columns() (memory mode)
  std::vector<double> current_;  // the row being filled (streaming)
  double current_time_s_ = 0.0;
  double* row_ = nullptr;  // where set() writes: the open row, nullptr for a skipped row
  bool open_row_ = false;  // a streamed row waits to be printed
  std::int64_t every_ = 1;
  std::int64_t begun_ = 0;
  std::int64_t kept_ = 0;
  // Streaming.
  std::FILE* file_ = nullptr;
  bool stream_pending_ = false;  // stream_to() called, file opened at the first row
  std::filesystem::path path_;
  std::filesystem::path partial_path_;
  std::string text_;  // capacity kTextBuffer, reused
  bool write_failed_ = false;
};

}  // namespace tandem
