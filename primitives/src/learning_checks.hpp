#pragma once

// Parameter checks shared by the coupling, learning, adaptation and coaching modules. Messages
// read "<name> must be <expected>, got <value>" (the task layer prefixes the scenario position).

#include <cmath>
#include <sstream>
#include <string>
#include <string_view>

#include "tandem/core/input_error.hpp"

namespace tandem::learning_checks {

template <typename T>
[[noreturn]] void fail(std::string_view name, std::string_view expected, T got) {
  std::ostringstream message;
  message << name << " must be " << expected << ", got " << got;
  throw InputError(message.str());
}

/// value in (lo, hi] if `lo_open`, [lo, hi] otherwise; `hi` may be +infinity.
inline void require_range(std::string_view name, double value, double lo, bool lo_open, double hi,
                          bool hi_open) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) &&
                  (hi_open ? value < hi : value <= hi);
  if (ok) return;
  std::ostringstream expected;
  if (std::isinf(hi)) {
    expected << (lo_open ? "> " : ">= ") << lo << " and finite";
  } else {
    expected << "in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
  }
  fail(name, expected.str(), value);
}

inline void require_positive(std::string_view name, double value) {
  require_range(name, value, 0.0, true, INFINITY, true);
}

inline void require_non_negative(std::string_view name, double value) {
  require_range(name, value, 0.0, false, INFINITY, true);
}

inline void require_finite(std::string_view name, double value) {
  if (!std::isfinite(value)) fail(name, "finite", value);
}

inline void require_at_least(std::string_view name, int value, int lo) {
  if (value < lo) fail(name, ">= " + std::to_string(lo), value);
}

/// "<prefix>[<index>]" for per-DOF values.
inline std::string indexed(std::string_view prefix, long index) {
  return std::string(prefix) + "[" + std::to_string(index) + "]";
}

}  // namespace tandem::learning_checks
