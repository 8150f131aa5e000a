// Fixed work: one episode of a registered task through the runner, as `tandem run` does it
// without writing files:
//   drive_task_episode TASK CONTROLLER [key=value]...
// The key=value arguments are --set overrides (the gate shortens the episodes with them). Prints
// the status, the physics steps and a checksum of the metrics; exits 3 on a diverged run and 2 on
// bad arguments.
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "driver_support.hpp"
#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/task_registry.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: drive_task_episode TASK CONTROLLER [key=value]...\n");
    return 2;
  }
  try {
    const tandem::TaskRegistry registry = tandem::make_builtin_registry();
    const tandem::Task& task = registry.get(argv[1]);
    std::vector<tandem::ParamOverride> overrides;
    for (int i = 3; i < argc; ++i) overrides.push_back(tandem::parse_set_argument(argv[i]));
    const tandem::ParamSet params = tandem::resolve_params(task.describe(), overrides);
    const tandem::RunOutcome outcome = tandem::run_task(task, argv[2], params, 1);
    double checksum = static_cast<double>(outcome.result.physics_steps);
    for (const auto& [name, value] : outcome.result.metrics.entries()) {
      if (std::isfinite(value)) checksum += value;
    }
    std::printf("%s %s: %s, %lld physics steps\n", argv[1], argv[2],
                outcome.result.status.to_string().c_str(),
                static_cast<long long>(outcome.result.physics_steps));
    tandem::drivers::print_checksum(argv[1], checksum);
    return tandem::exit_status(outcome.result.status);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drive_task_episode: %s\n", e.what());
    return 2;
  }
}
