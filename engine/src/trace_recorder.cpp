#include "tandem/engine/trace_recorder.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <system_error>
#include <utility>

#include "tandem/core/check.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/engine/atomic_file.hpp"

namespace tandem {

namespace {

constexpr std::size_t kTextBuffer = std::size_t{1} << 20;  // flushed when this full
constexpr std::size_t kMaxNumberChars = 32;

std::string header_line(const std::vector<std::string>& names) {
  std::string out = "time_s";
  for (const auto& name : names) {
    out += ',';
    out += name;
  }
  out += '\n';
  return out;
}

}  // namespace

TraceRecorder::~TraceRecorder() { discard(); }

TraceRecorder::TraceRecorder(TraceRecorder&& other) noexcept { *this = std::move(other); }

TraceRecorder& TraceRecorder::operator=(TraceRecorder&& other) noexcept {
  if (this == &other) return *this;
  discard();
  names_ = std::move(other.names_);
  times_s_ = std::move(other.times_s_);
  values_ = std::move(other.values_);
  current_ = std::move(other.current_);
  current_time_s_ = other.current_time_s_;
  row_ = std::exchange(other.row_, nullptr);
  open_row_ = other.open_row_;
  every_ = other.every_;
  begun_ = other.begun_;
  kept_ = other.kept_;
  file_ = std::exchange(other.file_, nullptr);
  stream_pending_ = std::exchange(other.stream_pending_, false);
  path_ = std::move(other.path_);
  partial_path_ = std::move(other.partial_path_);
  text_ = std::move(other.text_);
  write_failed_ = other.write_failed_;
  return *this;
}

int TraceRecorder::add_column(std::string name) {
  if (begun_ > 0) {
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
  current_.assign(names_.size(), std::numeric_limits<double>::quiet_NaN());
  return static_cast<int>(names_.size()) - 1;
}

int TraceRecorder::find_column(std::string_view name) const {
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

void TraceRecorder::set_decimation(std::int64_t every) {
  if (every < 1) {
    throw InputError("trace: decimation must be at least 1, got " + std::to_string(every));
  }
  TANDEM_CHECK(begun_ == 0, "decimation is set before the first row");
  every_ = every;
}

void TraceRecorder::stream_to(const std::filesystem::path& path) {
  TANDEM_CHECK(begun_ == 0 && !streaming(), "a trace streams from its first row, once");
  path_ = path;
  partial_path_ = path;
  partial_path_ += ".partial";
  stream_pending_ = true;
}

// Opens the stream at the first row, so that a run that fails before it leaves no file.
void TraceRecorder::open_stream() {
  namespace fs = std::filesystem;
  stream_pending_ = false;
  std::error_code ec;
  if (!path_.parent_path().empty()) {
    fs::create_directories(path_.parent_path(), ec);
    if (ec) {
      throw InputError(path_.string() + ": cannot create folder '" + path_.parent_path().string() +
                       "': " + ec.message());
    }
  }
  file_ = std::fopen(partial_path_.c_str(), "wb");
  if (file_ == nullptr) {
    throw InputError(path_.string() + ": cannot open for writing: " + std::strerror(errno));
  }
  // The text buffer is the only buffer: stdio's own would be allocated at the first write.
  std::setvbuf(file_, nullptr, _IONBF, 0);
  text_.clear();
  text_.reserve(kTextBuffer + kMaxNumberChars * (names_.size() + 2));
  text_ += header_line(names_);  // appended: an assignment would drop the reserved buffer
}

void TraceRecorder::reserve(std::size_t rows) {
  if (streaming()) return;
  times_s_.reserve(rows);
  values_.reserve(rows * names_.size());
}

bool TraceRecorder::begin_row(double time_s) {
  if (stream_pending_) open_stream();
  if (open_row_) finish_row();
  const bool keep = begun_ % every_ == 0;
  ++begun_;
  row_ = nullptr;
  if (!keep) return false;
  ++kept_;
  if (!streaming()) {
    times_s_.push_back(time_s);
    values_.resize(values_.size() + names_.size(), std::numeric_limits<double>::quiet_NaN());
    row_ = values_.data() + (times_s_.size() - 1) * names_.size();
    return true;
  }
  open_row_ = true;
  current_time_s_ = time_s;
  std::fill(current_.begin(), current_.end(), std::numeric_limits<double>::quiet_NaN());
  row_ = current_.data();
  return true;
}

// Prints the open streamed row into the text buffer.
void TraceRecorder::finish_row() {
  open_row_ = false;
  append_number(current_time_s_);
  for (const double v : current_) {
    text_.push_back(',');
    append_number(v);
  }
  text_.push_back('\n');
  if (text_.size() >= kTextBuffer) flush_text();
}

void TraceRecorder::append_number(double value) {
  if (std::isnan(value)) {
    text_ += "nan";
  } else if (std::isinf(value)) {
    text_ += value > 0 ? "inf" : "-inf";
  } else {
    char buffer[kMaxNumberChars];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    TANDEM_CHECK(result.ec == std::errc(), "a double fits in 32 characters");
    text_.append(buffer, result.ptr);
  }
}

void TraceRecorder::flush_text() {
  if (text_.empty() || file_ == nullptr) return;
  if (std::fwrite(text_.data(), 1, text_.size(), file_) != text_.size()) write_failed_ = true;
  text_.clear();
}

void TraceRecorder::commit() {
  if (stream_pending_) open_stream();  // a run without rows still writes its header
  if (!streaming()) return;
  if (open_row_) finish_row();
  row_ = nullptr;
  flush_text();
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  std::error_code ec;
  if (write_failed_ || !closed) {
    std::filesystem::remove(partial_path_, ec);
    throw InputError(path_.string() + ": write failed");
  }
  std::filesystem::rename(partial_path_, path_, ec);
  if (ec) {
    std::filesystem::remove(partial_path_, ec);
    throw InputError(path_.string() + ": cannot replace file: " + ec.message());
  }
}

void TraceRecorder::discard() {
  stream_pending_ = false;
  if (file_ == nullptr) return;
  std::fclose(file_);
  file_ = nullptr;
  std::error_code ec;
  std::filesystem::remove(partial_path_, ec);
}

double TraceRecorder::time_s(std::size_t row) const {
  TANDEM_CHECK(!streaming() && row < times_s_.size(), "a kept row of an in-memory trace");
  return times_s_[row];
}

double TraceRecorder::value(std::size_t row, int column) const {
  TANDEM_CHECK(!streaming() && row < times_s_.size(), "a kept row of an in-memory trace");
  TANDEM_CHECK(column >= 0 && static_cast<std::size_t>(column) < names_.size(), "a trace column");
  return values_[row * names_.size() + static_cast<std::size_t>(column)];
}

std::string TraceRecorder::to_csv() const {
  TANDEM_CHECK(!streaming(), "to_csv reads an in-memory trace");
  std::string out = header_line(names_);
  out.reserve(out.size() + times_s_.size() * (names_.size() + 1) * 12);
  auto row_text = [&](double t, const double* values) {
    out += format_double(t);
    for (std::size_t c = 0; c < names_.size(); ++c) {
      out += ',';
      out += format_double(values[c]);
    }
    out += '\n';
  };
  for (std::size_t r = 0; r < times_s_.size(); ++r) {
    row_text(times_s_[r], values_.data() + r * names_.size());
  }
  return out;
}

void TraceRecorder::write_csv(const std::filesystem::path& path) const {
  write_file_atomically(path, to_csv());
}

}  // namespace tandem
