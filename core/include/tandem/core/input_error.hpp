#pragma once

#include <stdexcept>

namespace tandem {

/// Bad input at an API boundary: a file, a scenario, a flag, a size. The message names the place
/// (`file:line:col` where there is one), what was expected and what came. The command line maps
/// it to exit status 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace tandem
