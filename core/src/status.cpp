#include "tandem/core/status.hpp"

namespace tandem {

std::string Status::to_string() const {
  switch (kind) {
    case StatusKind::kOk:
      return "ok";
    case StatusKind::kFailed:
      return "failed:" + reason;
    case StatusKind::kDiverged:
      return "diverged:" + reason;
  }
  return "ok";
}

}  // namespace tandem
