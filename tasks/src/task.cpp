#include "tandem/tasks/task.hpp"

#include <limits>

namespace tandem {

void MetricSet::set(std::string_view name, double value) {
  for (auto& [key, old] : entries_) {
    if (key == name) {
      old = value;
      return;
    }
  }
  entries_.emplace_back(std::string(name), value);
}

double MetricSet::get(std::string_view name) const {
  for (const auto& [key, value] : entries_) {
    if (key == name) return value;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

bool MetricSet::contains(std::string_view name) const {
  for (const auto& entry : entries_) {
    if (entry.first == name) return true;
  }
  return false;
}

const ParamSpec* TaskDescription::find_param(std::string_view param_name) const {
  for (const auto& spec : params) {
    if (spec.name == param_name) return &spec;
  }
  return nullptr;
}

bool TaskDescription::has_controller(std::string_view controller) const {
  for (const auto& c : controllers) {
    if (c == controller) return true;
  }
  return false;
}

}  // namespace tandem
