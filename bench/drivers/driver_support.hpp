#pragma once
// What every fixed-work driver shares: the deliberate extra work the gate's test asks for, and
// the checksum line that keeps the work from being optimised away.

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace tandem::drivers {

/// Percent of extra kernel passes from TANDEM_PERF_EXTRA_WORK_PERCENT (default 0): the gate's
/// test sets it to make one driver do measurably more work on an unchanged binary. Throws on a
/// value that is not a whole number in [0, 1000].
inline int extra_work_percent() {
  const char* text = std::getenv("TANDEM_PERF_EXTRA_WORK_PERCENT");
  if (text == nullptr || *text == '\0') return 0;
  char* end = nullptr;
  const long value = std::strtol(text, &end, 10);
  if (*end != '\0' || value < 0 || value > 1000) {
    throw std::invalid_argument(
        std::string("TANDEM_PERF_EXTRA_WORK_PERCENT must be a whole number in [0, 1000], got '") +
        text + "'");
  }
  return static_cast<int>(value);
}

/// `passes` plus extra_work_percent() percent of it, rounded up.
inline long with_extra_work(long passes) {
  const long percent = extra_work_percent();
  return passes + (passes * percent + 99) / 100;
}

/// Prints "<driver> checksum <value>" with round-trip precision.
inline void print_checksum(const char* driver, double value) {
  std::printf("%s checksum %.17g\n", driver, value);
}

}  // namespace tandem::drivers
