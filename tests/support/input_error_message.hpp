#pragma once

// The message of the InputError a callable throws, for tests of error texts.

#include <string>

#include "tandem/core/input_error.hpp"

namespace tandem::test {

/// Runs `body`; returns the what() of the InputError it throws, or "no InputError".
std::string message_of(const auto& body) {
  try {
    body();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

}  // namespace tandem::test
