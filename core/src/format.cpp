#include "tandem/core/format.hpp"

#include <charconv>
#include <cmath>

#include "tandem/core/check.hpp"

namespace tandem {

std::string format_double(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  TANDEM_CHECK(result.ec == std::errc(), "a double fits in 32 characters");
  return std::string(buffer, result.ptr);
}

}  // namespace tandem
