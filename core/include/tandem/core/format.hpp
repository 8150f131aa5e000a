#pragma once

#include <string>

namespace tandem {

/// Shortest decimal text of `value` that parses back to the same double (std::to_chars);
/// "nan", "inf" and "-inf" for the non-finite values. The one number formatter of tandem: bad-input
/// messages, traces and JSON all print numbers through it.
std::string format_double(double value);

}  // namespace tandem
