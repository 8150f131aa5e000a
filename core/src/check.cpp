#include "tandem/core/check.hpp"

#include <cstdio>
#include <cstdlib>

namespace tandem::detail {

void check_failed(const char* file, int line, const char* expression, const char* what) {
  std::fprintf(stderr, "%s:%d: invariant failed: %s (%s)\n", file, line, expression, what);
  std::fflush(stderr);
  std::abort();
}

}  // namespace tandem::detail
