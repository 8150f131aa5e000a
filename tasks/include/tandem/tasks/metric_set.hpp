#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tandem {

/// Named scalar results in insertion order. Names carry their unit (`force_rms_n`).
class MetricSet {
 public:
  /// Sets or replaces a metric.
  void set(std::string_view name, double value);
  /// Value of a metric, NaN when absent.
  double get(std::string_view name) const;
  bool contains(std::string_view name) const;
  const std::vector<std::pair<std::string, double>>& entries() const { return entries_; }

 private:
  std::vector<std::pair<std::string, double>> entries_;
};

}  // namespace tandem
