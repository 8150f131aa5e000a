#pragma once

// Pieces of the primitives' bad-input messages, shared by their sources.

#include <Eigen/Core>
#include <string>

#include "tandem/core/format.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem::detail {

/// Throws "<where>: <what> must have size <expected>, got <got>".
[[noreturn]] inline void throw_size(const char* where, const char* what, Eigen::Index expected,
                                    Eigen::Index got) {
  throw InputError(std::string(where) + ": " + what + " must have size " +
                   std::to_string(expected) + ", got " + std::to_string(got));
}

}  // namespace tandem::detail
