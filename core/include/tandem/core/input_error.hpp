#pragma once

#include <stdexcept>
#include <string>

namespace tandem {

/// Bad input at an API boundary: a file, a scenario, a flag, a size. The message names the place
/// (`file:line:col` where there is one), what was expected and what came. The command line maps
/// it to exit status 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs `body` and returns what it returns; an InputError it throws is thrown again with its
/// message prefixed by `context: ` (where in a scene or scenario the bad input sits).
template <class Body>
decltype(auto) with_context(const std::string& context, const Body& body) {
  try {
    return body();
  } catch (const InputError& e) {
    throw InputError(context + ": " + e.what());
  }
}

}  // namespace tandem
