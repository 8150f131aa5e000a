#include "tandem/tasks/stats.hpp"

#include <array>
#include <boost/math/distributions/students_t.hpp>
#include <cassert>
#include <cmath>
#include <limits>
#include <string_view>

namespace tandem {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool contains(std::string_view text, std::string_view part) {
  return text.find(part) != std::string_view::npos;
}

bool ends_with(std::string_view text, std::string_view suffix) {
  return text.size() >= suffix.size() && text.substr(text.size() - suffix.size()) == suffix;
}

}  // namespace

double student_t_quantile(double p, double dof) {
  assert(dof > 0.0 && p > 0.0 && p < 1.0);
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), p);
}

SampleStats sample_stats(const std::vector<double>& values, double confidence) {
  SampleStats s;
  s.count = static_cast<int>(values.size());
  if (values.empty()) {
    s.mean = s.stddev = kNaN;
    s.ci = {kNaN, kNaN};
    return s;
  }
  double sum = 0.0;
  bool all_equal = true;
  for (const double v : values) {
    sum += v;
    all_equal = all_equal && v == values.front();
  }
  // Equal values: their mean and zero spread exactly (a sum over n can round off the value).
  s.mean = all_equal ? values.front() : sum / s.count;
  double squares = 0.0;
  for (const double v : values) squares += (v - s.mean) * (v - s.mean);
  if (s.count < 2) {
    s.ci = {kNaN, kNaN};
    return s;
  }
  s.stddev = std::sqrt(squares / (s.count - 1));
  const double half = student_t_quantile(0.5 + 0.5 * confidence, s.count - 1.0) * s.stddev /
                      std::sqrt(static_cast<double>(s.count));
  s.ci = {s.mean - half, s.mean + half};
  return s;
}

WelchDifference welch_difference(const std::vector<double>& a, const std::vector<double>& b,
                                 double confidence) {
  const SampleStats sa = sample_stats(a, confidence);
  const SampleStats sb = sample_stats(b, confidence);
  WelchDifference d;
  d.difference = sb.mean - sa.mean;
  if (sa.count < 2 || sb.count < 2) {
    d.standard_error = d.dof = kNaN;
    d.ci = {kNaN, kNaN};
    return d;
  }
  const double va = sa.stddev * sa.stddev / sa.count;
  const double vb = sb.stddev * sb.stddev / sb.count;
  d.standard_error = std::sqrt(va + vb);
  if (va + vb == 0.0) {
    d.dof = sa.count + sb.count - 2.0;
    d.ci = {d.difference, d.difference};
    return d;
  }
  d.dof = (va + vb) * (va + vb) / (va * va / (sa.count - 1) + vb * vb / (sb.count - 1));
  const double half = student_t_quantile(0.5 + 0.5 * confidence, d.dof) * d.standard_error;
  d.ci = {d.difference - half, d.difference + half};
  return d;
}

MetricDirection metric_direction(std::string_view metric) {
  static constexpr std::array<std::string_view, 7> kHigher{"grasped",
                                                           "done",
                                                           "contact_fraction",
                                                           "wiped_area_m2",
                                                           "peer_messages",
                                                           "min_clearance_m",
                                                           "min_obstacle_clearance_m"};
  // chair-push's joint motion and its platform share describe how W spreads the motion, not
  // how well the task went.
  static constexpr std::array<std::string_view, 7> kNeither{
      "internal_force_n", "demo_height_gap_m", "peak_spring_force_n", "platform_motion",
      "torso_motion",     "arm_motion",        "platform_share"};
  if (metric == "peak_anchor_force_n") return MetricDirection::kLowerIsBetter;
  static constexpr std::array<std::string_view, 10> kLowerParts{
      "error", "rms", "lost",       "dropped",        "touched",
      "tilt",  "gap", "hysteresis", "change_outside", "diff"};
  static constexpr std::array<std::string_view, 4> kLowerSuffixes{"_to_converge", "_cycle",
                                                                  "_max_n", "_max_abs_error_n"};
  for (const auto name : kHigher) {
    if (metric == name) return MetricDirection::kHigherIsBetter;
  }
  for (const auto name : kNeither) {
    if (metric == name) return MetricDirection::kNeither;
  }
  if (metric.rfind("base_", 0) == 0 || metric.rfind("time_", 0) == 0) {
    return MetricDirection::kNeither;
  }
  for (const auto part : kLowerParts) {
    if (contains(metric, part)) return MetricDirection::kLowerIsBetter;
  }
  for (const auto suffix : kLowerSuffixes) {
    if (ends_with(metric, suffix)) return MetricDirection::kLowerIsBetter;
  }
  return MetricDirection::kNeither;
}

std::string_view direction_name(MetricDirection direction) {
  switch (direction) {
    case MetricDirection::kLowerIsBetter:
      return "lower";
    case MetricDirection::kHigherIsBetter:
      return "higher";
    case MetricDirection::kNeither:
      return "-";
  }
  return "-";
}

}  // namespace tandem
