// Fixed work: 7-DOF discrete DMP (25 Gaussian kernels), 200 movements of 1000 steps of 1 ms,
// restarted in place each time (the kernels stay active).
#include <cmath>

#include "driver_support.hpp"
#include "tandem/primitives/discrete_dmp.hpp"

int main() {
  using namespace tandem;
  constexpr int kDofs = 7;
  constexpr int kKernels = 25;
  Eigen::MatrixXd weights(kKernels, kDofs);
  for (int i = 0; i < kKernels; ++i) {
    for (int d = 0; d < kDofs; ++d) weights(i, d) = 40.0 * std::cos(0.9 * i + 0.4 * d);
  }
  const DiscreteDmp dmp({}, weights, Eigen::VectorXd::Zero(kDofs), Eigen::VectorXd::Ones(kDofs),
                        1.0);
  DiscreteDmpState state = dmp.initial_state();
  const DiscreteDmpState start = state;
  DiscreteDmpWorkspace ws = dmp.make_workspace();
  const long movements = drivers::with_extra_work(200);
  double checksum = 0.0;
  for (long m = 0; m < movements; ++m) {
    state = start;
    for (int k = 0; k < 1000; ++k) dmp.step(state, 1e-3, ws);
    checksum += state.y.sum();
  }
  drivers::print_checksum("discrete_dmp", checksum);
  return 0;
}
