// Fixed work: 7-DOF periodic DMP (25 von Mises kernels) integrated for 200 000 steps of 1 ms on
// the path the CPU selects, as a task runs it.
#include <cmath>
#include <numbers>

#include "driver_support.hpp"
#include "tandem/primitives/periodic_dmp.hpp"

int main() {
  using namespace tandem;
  constexpr int kDofs = 7;
  constexpr int kKernels = 25;
  Eigen::MatrixXd weights(kKernels, kDofs);
  for (int i = 0; i < kKernels; ++i) {
    for (int d = 0; d < kDofs; ++d) weights(i, d) = 40.0 * std::sin(0.7 * i + 1.3 * d);
  }
  const PeriodicDmp dmp({}, weights, Eigen::VectorXd::Zero(kDofs), 2.0 * std::numbers::pi);
  PeriodicDmpState state = dmp.initial_state(Eigen::VectorXd::Zero(kDofs));
  PeriodicDmpWorkspace ws = dmp.make_workspace();
  const long steps = drivers::with_extra_work(200000);
  double checksum = 0.0;
  for (long k = 0; k < steps; ++k) {
    dmp.step(state, 1e-3, ws);
    checksum += state.y[k % kDofs];
  }
  drivers::print_checksum("periodic_dmp", checksum);
  return 0;
}
