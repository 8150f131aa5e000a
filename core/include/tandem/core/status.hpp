#pragma once

#include <string>
#include <utility>

namespace tandem {

/// Outcome of a simulation as a value (STYLE.md, errors tier 3).
enum class StatusKind { kOk, kFailed, kDiverged };

/// `ok`, `failed:<reason>` (goal not reached) or `diverged:<what>` (NaN or runaway state).
struct Status {
  StatusKind kind = StatusKind::kOk;
  std::string reason;  ///< Empty for kOk.

  static Status ok() { return {}; }
  static Status failed(std::string reason) { return {StatusKind::kFailed, std::move(reason)}; }
  static Status diverged(std::string what) { return {StatusKind::kDiverged, std::move(what)}; }

  bool is_ok() const { return kind == StatusKind::kOk; }
  bool is_diverged() const { return kind == StatusKind::kDiverged; }
  /// "ok", "failed:<reason>" or "diverged:<what>".
  std::string to_string() const;

  bool operator==(const Status&) const = default;
};

}  // namespace tandem
