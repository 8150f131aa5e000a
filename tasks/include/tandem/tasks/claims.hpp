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

/// One claim of a task (tasks/claims/<task>.toml): `lhs op factor * rhs`, where rhs is a number
/// or another controller's metric; checked on the seeds' means and their 95 % interval
/// (check_claim).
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

/// A named variant of a task's scenario with claims of its own (`[[variant]]` of a claims file):
/// the bench runs it as extra runs, every controller its claims name over the same seeds, with
/// `overrides` on the default scenario (after the file's `[quick].set` under `--quick`, before
/// the command line's `--set`), and reports it as its own table, `task[name]`.
struct ClaimVariant {
  std::string name;  ///< `[a-z0-9][a-z0-9._-]*`, unique within the file.
  std::string why;   ///< What the setting is (paper, figure); may be empty.
  std::vector<ParamOverride> overrides;
  std::vector<Claim> claims;  ///< At least one.
  std::string origin;         ///< file:line:col of the `[[variant]]` table.
  /// The controllers its claims name, in the task's order (those are the ones it runs).
  std::vector<std::string> controllers(const TaskDescription& task) const;
};

/// A task's claims file: its claims on the default scenario, the `[quick]` overrides of
/// `tandem bench --quick` and its variants.
struct ClaimsFile {
  std::string source;
  std::vector<Claim> claims;
  int quick_seeds = 0;  ///< 0: the bench's --seeds.
  std::vector<ParamOverride> quick_overrides;
  std::vector<ClaimVariant> variants;
};

/// Parses a claims file; `source` names it in messages. Checks every controller against `task`
/// and the quick and variant overrides against its schema. Throws InputError (`source:line:col:
/// ...`) on bad input.
///
///     claims = [
///       { lhs = "ilc.epochs_to_converge", op = "<=", rhs = 8, why = "R 2.1 Fig 2.2" },
///       { lhs = "rrilc.epochs_to_converge", op = "<", rhs = "ilc.epochs_to_converge" },
///       { lhs = "fb+ff.force_rms_n", op = "<=", rhs = "fb.force_rms_n", factor = 0.1 },
///     ]
///     [quick]
///     seeds = 2
///     set = { epochs = 4 }
///     [[variant]]
///     name = "fig2.7"
///     set = { path.kind = "straight", grasp.hands = "right" }
///     claims = [ { lhs = "a.lateral_rms_m", op = "<=", rhs = "b.lateral_rms_m", factor = 0.3 } ]
ClaimsFile parse_claims(std::string_view text, const std::string& source,
                        const TaskDescription& task);

/// Reads and parses `path`; a missing file is an empty ClaimsFile (a task without claims).
ClaimsFile load_claims(const std::filesystem::path& path, const TaskDescription& task);

/// The metric values of one controller over the seeds, and looking them up by MetricRef.
using MetricSamples = std::vector<std::pair<MetricRef, std::vector<double>>>;

/// How strongly a claim holds over the seeds of a bench.
///   - kHolds: the mean holds and so does the whole 95 % interval (below).
///   - kHoldsOnMean: the mean holds but the interval reaches over the bound: not significant
///     with these seeds. Also every claim that holds on the mean with no interval to judge
///     (a single seed on a side of the claim).
///   - kFails: the mean does not hold (or a metric is missing).
/// `tandem bench` exits 1 on kFails; with `--strict` on kHoldsOnMean as well.
enum class ClaimLevel { kHolds, kHoldsOnMean, kFails };

/// "holds", "holds on the mean", "fails".
std::string_view claim_level_name(ClaimLevel level);

/// The interval a claim's level is judged on.
///   - kStudent: a value claim `lhs op v`: the Student t interval of lhs's mean, against v.
///   - kWelch: a metric claim `lhs op factor * rhs`: Welch's interval of the difference of the
///     means lhs - factor * rhs (the rhs sample scaled by factor; the two samples taken as
///     independent, which for two controllers on the same seeds or one controller's two
///     metrics is an approximation), against 0.
///   - kPoint: every sample has zero variance over two or more seeds: the interval is the point.
///   - kNone: a side has a single seed (or a metric is missing): no interval.
enum class ClaimIntervalKind { kStudent, kWelch, kPoint, kNone };

/// "t", "welch", "point", "none".
std::string_view claim_interval_kind_name(ClaimIntervalKind kind);

/// A claim checked on the seeds' means (`holds`, the pass/fail rule) and on the 95 % interval
/// (`level`).
struct ClaimVerdict {
  bool holds = false;  ///< On the means: level is kHolds or kHoldsOnMean.
  ClaimLevel level = ClaimLevel::kFails;
  /// Empty for kHolds. kFails: "mean 4.47, bound 0.019" or "fb.force_rms_n not reported";
  /// kHoldsOnMean: why the interval does not support it ("95 % interval [0.1, 0.4] reaches
  /// over 0.3", "1 seed: no interval").
  std::string reason;
  SampleStats lhs;
  std::optional<SampleStats> rhs;  ///< For a metric rhs.
  double bound = 0.0;              ///< factor * (rhs mean or value).
  ClaimIntervalKind interval_kind = ClaimIntervalKind::kNone;
  /// What the interval is of: lhs's mean (value claim) or lhs - factor * rhs (metric claim).
  double estimate = 0.0;
  Interval interval{};          ///< The 95 % interval of `estimate`; NaN for kNone.
  double interval_bound = 0.0;  ///< What the interval is compared with: v, or 0 for a difference.
  double dof = 0.0;             ///< Degrees of freedom of the t quantile; NaN without one.
};

/// Checks `claim` against `samples`; a metric missing from them fails the claim.
ClaimVerdict check_claim(const Claim& claim, const MetricSamples& samples);

}  // namespace tandem
