#include <memory>

#include "tandem/tasks/task.hpp"
#include "tandem/tasks/task_registry.hpp"

namespace tandem {

#define TANDEM_TASK(factory) std::unique_ptr<Task> factory();
#include "tandem_builtin_tasks.inc"
#undef TANDEM_TASK

void register_builtin_tasks(TaskRegistry& registry) {
#define TANDEM_TASK(factory) registry.add(factory());
#include "tandem_builtin_tasks.inc"
#undef TANDEM_TASK
}

}  // namespace tandem
