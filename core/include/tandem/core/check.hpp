#pragma once

/// Checked invariants that stay in Release builds (STYLE.md, errors tier 2, for the cases where a
/// broken invariant would otherwise read or write out of bounds: handles, indices, sizes).
///
///   TANDEM_CHECK(handle.index >= 0 && handle.index < n, "body handle of this world");
///
/// On failure it prints `file:line: invariant failed: <expression> (<what>)` to stderr and aborts.
/// It is not for bad input: input is validated with InputError at the boundary.
#define TANDEM_CHECK(condition, what)                                         \
  do {                                                                        \
    if (!(condition)) [[unlikely]] {                                          \
      ::tandem::detail::check_failed(__FILE__, __LINE__, #condition, (what)); \
    }                                                                         \
  } while (false)

namespace tandem::detail {

[[noreturn]] void check_failed(const char* file, int line, const char* expression,
                               const char* what);

}  // namespace tandem::detail
