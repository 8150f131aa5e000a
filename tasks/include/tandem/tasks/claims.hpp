#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/stats.hpp"
#include "tandem/tasks/task.hpp"

namespace tandem {

/// `controller.metric`: one controller's metric, averaged over the seeds of a bench.
struct MetricRef {
  std::string controller;
  std::string metric;
  std::string text() const { return controller + "." + metric; }
};

enum class ClaimOp { kLess, kLessEqual, kGreater, kGreaterEqual };

/// One claim of a task (tasks/claims/<task>.toml): `lhs op factor * rhs` on the seeds' means,
/// where rhs is a number or another controller's metric.
struct Claim {
  MetricRef lhs;
  ClaimOp op = ClaimOp::kLessEqual;
  std::optional<MetricRef> rhs_metric;  ///< Set: rhs is a metric; otherwise rhs_value.
  double rhs_value = 0.0;
  double factor = 1.0;  ///< rhs is scaled by it (a ratio claim: "at most 0.3 of open-loop").
  std::string why;      ///< Where the claim comes from (paper, figure); may be empty.
  std::string origin;   ///< file:line:col of the entry.
  /// "ilc.epochs_to_converge <= 8" or "fb+ff.force_rms_n <= 0.1 * fb.force_rms_n".
  std::string text() const;
};

/// A task's claims file: its claims and the `[quick]` overrides of `tandem bench --quick`.
struct ClaimsFile {
  std::string source;
  std::vector<Claim> claims;
  int quick_seeds = 0;  ///< 0: the bench's --seeds.
  std::vector<ParamOverride> quick_overrides;
};

/// Parses a claims file; `source` names it in messages. Checks every controller against `task`
/// and the quick overrides against its schema. Throws InputError (`source:line:col: ...`) on
/// bad input.
///
///     claims = [
///       { lhs = "ilc.epochs_to_converge", op = "<=", rhs = 8, why = "R 2.1 Fig 2.2" },
///       { lhs = "rrilc.epochs_to_converge", op = "<", rhs = "ilc.epochs_to_converge" },
///       { lhs = "fb+ff.force_rms_n", op = "<=", rhs = "fb.force_rms_n", factor = 0.1 },
///     ]
///     [quick]
///     seeds = 2
///     set = { epochs = 4 }
ClaimsFile parse_claims(std::string_view text, const std::string& source,
                        const TaskDescription& task);

/// Reads and parses `path`; a missing file is an empty ClaimsFile (a task without claims).
ClaimsFile load_claims(const std::filesystem::path& path, const TaskDescription& task);

/// The metric values of one controller over the seeds, and looking them up by MetricRef.
using MetricSamples = std::vector<std::pair<MetricRef, std::vector<double>>>;

/// A claim checked on the seeds' means.
struct ClaimVerdict {
  bool holds = false;
  std::string reason;  ///< Empty when it holds: "4.47 > 0.1 * 0.19" or "metric not reported".
  SampleStats lhs;
  std::optional<SampleStats> rhs;  ///< For a metric rhs.
  double bound = 0.0;              ///< factor * (rhs mean or value).
};

/// Checks `claim` against `samples`; a metric missing from them fails the claim.
ClaimVerdict check_claim(const Claim& claim, const MetricSamples& samples);

}  // namespace tandem
