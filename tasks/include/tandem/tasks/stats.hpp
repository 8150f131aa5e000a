#pragma once

#include <string_view>
#include <vector>

namespace tandem {

/// A closed interval [low, high]; both NaN when it is undefined (fewer than two samples).
struct Interval {
  double low = 0.0;
  double high = 0.0;
};

/// Mean, sample standard deviation and the Student t confidence interval of the mean of a sample.
struct SampleStats {
  int count = 0;
  double mean = 0.0;
  double stddev = 0.0;  ///< Sample standard deviation (n - 1); 0 for one sample.
  Interval ci;          ///< mean -+ t(1 - alpha/2, n - 1) sd / sqrt(n); NaN for n < 2.
};

/// The quantile of Student's t distribution with `dof` degrees of freedom at probability `p`
/// (Boost.Math). `dof` > 0, p in (0, 1).
double student_t_quantile(double p, double dof);

/// Statistics of `values` with a `confidence` interval (0.95: the 95 % interval). An empty sample
/// has count 0 and NaN mean.
SampleStats sample_stats(const std::vector<double>& values, double confidence = 0.95);

/// The difference of the means of two independent samples, mean(b) - mean(a), with Welch's
/// interval: standard error sqrt(s_a^2/n_a + s_b^2/n_b), Welch-Satterthwaite degrees of freedom
/// (s_a^2/n_a + s_b^2/n_b)^2 / ((s_a^2/n_a)^2/(n_a-1) + (s_b^2/n_b)^2/(n_b-1)). With both
/// variances zero the interval is the difference itself; with fewer than two samples on either
/// side it is NaN.
struct WelchDifference {
  double difference = 0.0;
  double standard_error = 0.0;
  double dof = 0.0;
  Interval ci;
};
WelchDifference welch_difference(const std::vector<double>& a, const std::vector<double>& b,
                                 double confidence = 0.95);

/// Which way a metric is better (its declared direction).
enum class MetricDirection { kLowerIsBetter, kHigherIsBetter, kNeither };

/// The declared direction of a metric, by name. Rules, in order:
///   1. Explicit exceptions (higher is better): `grasped`, `done`, `contact_fraction`,
///      `wiped_area_m2`, `peer_messages`, `min_clearance_m`, `min_obstacle_clearance_m`.
///   2. Explicit exceptions (neither: a result, not a score): `internal_force_n`,
///      `demo_height_gap_m`, `peak_spring_force_n`, `platform_motion`, `torso_motion`,
///      `arm_motion`, `platform_share`, names starting `base_` or `time_`.
///   3. Lower is better: `peak_anchor_force_n`, and names containing `error`, `rms`, `lost`,
///      `dropped`, `touched`, `tilt`, `gap`, `hysteresis`, `change_outside`, `diff`, or ending
///      `_to_converge`, `_cycle`, `_max_n`, `_max_abs_error_n`.
///   4. Anything else: neither (no "better" is claimed).
/// A metric of a new task takes a rule above or an exception added here.
MetricDirection metric_direction(std::string_view metric);

/// "lower", "higher" or "-".
std::string_view direction_name(MetricDirection direction);

}  // namespace tandem
