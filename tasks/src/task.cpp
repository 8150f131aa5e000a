#include "tandem/tasks/task.hpp"

#include <limits>
#include <string>

#include "tandem/core/format.hpp"

namespace tandem {

namespace {

Status goal(const MetricSet& metrics, std::string_view metric, double bound, std::string_view param,
            bool at_most) {
  const double value = metrics.get(metric);
  const bool met = at_most ? value <= bound : value >= bound;
  if (met) return Status::ok();
  return Status::failed(std::string(metric) + " " + format_double(value) +
                        (at_most ? " > " : " < ") + format_double(bound) + " (" +
                        std::string(param) + ")");
}

}  // namespace

Status goal_at_most(const MetricSet& metrics, std::string_view metric, double bound,
                    std::string_view param) {
  return goal(metrics, metric, bound, param, true);
}

Status goal_at_least(const MetricSet& metrics, std::string_view metric, double bound,
                     std::string_view param) {
  return goal(metrics, metric, bound, param, false);
}

Status check_goals(const MetricSet& metrics, std::initializer_list<Goal> goals) {
  for (const Goal& g : goals) {
    Status status = goal(metrics, g.metric, g.bound, g.param, g.at_most);
    if (!status.is_ok()) return status;
  }
  return Status::ok();
}

void TaskResult::metrics_from_last_cycle() {
  if (cycles.empty()) return;
  for (const auto& [name, value] : cycles.back().entries()) metrics.set(name, value);
}

void TaskResult::take(const EpisodeStats& stats) {
  status = stats.status;
  sim_time_s = stats.sim_time_s;
  control_ticks = stats.control_ticks;
  physics_steps = stats.physics_steps;
  physics_wall_s = stats.physics_wall_s;
  sensing_wall_s = stats.sensing_wall_s;
  control_wall_s = stats.control_wall_s;
  task_wall_s = stats.task_wall_s;
  recording_wall_s = stats.recording_wall_s;
  loop_wall_s = stats.loop_wall_s;
}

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
