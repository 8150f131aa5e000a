#include "tandem/tasks/task_registry.hpp"

#include <cassert>
#include <string>

#include "tandem/core/input_error.hpp"

namespace tandem {

void TaskRegistry::add(std::unique_ptr<Task> task) {
  assert(task != nullptr);
  assert(find(task->describe().name) == nullptr && "task registered twice");
  tasks_.push_back(std::move(task));
}

const Task* TaskRegistry::find(std::string_view name) const {
  for (const auto& task : tasks_) {
    if (task->describe().name == name) return task.get();
  }
  return nullptr;
}

const Task& TaskRegistry::get(std::string_view name) const {
  if (const Task* task = find(name)) return *task;
  std::string known;
  for (const auto& task : tasks_) {
    if (!known.empty()) known += ", ";
    known += task->describe().name;
  }
  throw InputError("unknown task '" + std::string(name) + "' (known: " + known + ")");
}

std::vector<const Task*> TaskRegistry::tasks() const {
  std::vector<const Task*> list;
  list.reserve(tasks_.size());
  for (const auto& task : tasks_) list.push_back(task.get());
  return list;
}

TaskRegistry make_builtin_registry() {
  TaskRegistry registry;
  register_builtin_tasks(registry);
  return registry;
}

}  // namespace tandem
