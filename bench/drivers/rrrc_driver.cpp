// Fixed work: RRRC (P3 eq 11-15: RBF-encoded compensation, shared-covariance RLS, delay 7,
// Q 0.99, L 5e-4) of 7 DOFs, 20 periods of 1000 ticks, a new cycle each period; the error is a
// periodic reference minus the compensation, as on a plant that tracks it perfectly.
#include <cmath>
#include <numbers>
#include <vector>

#include "driver_support.hpp"
#include "tandem/primitives/basis.hpp"
#include "tandem/primitives/recursive_learning.hpp"

int main() {
  using namespace tandem;
  constexpr int kDofs = 7;
  constexpr int kKernels = 25;
  constexpr int kTicks = 1000;
  const Basis basis = Basis::von_mises(kKernels, 0.5);
  std::vector<BasisActivation> activations(kTicks, BasisActivation(kKernels));
  for (int k = 0; k < kTicks; ++k) {
    basis.evaluate(2.0 * std::numbers::pi * k / kTicks, activations[k]);
  }
  RecursiveLearningParams params;
  params.q = 0.99;
  params.learning_gain = 5e-4;
  params.feedback_gain = 1e-3;
  params.delay_samples = 7;
  params.forgetting = 0.992;
  RecursiveLearning rrrc(kKernels, kDofs, params);
  Eigen::VectorXd error(kDofs);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(kDofs);
  double checksum = 0.0;
  const long periods = drivers::with_extra_work(20);
  for (long p = 0; p < periods; ++p) {
    for (int k = 0; k < kTicks; ++k) {
      const double phi = 2.0 * std::numbers::pi * k / kTicks;
      for (int d = 0; d < kDofs; ++d) error[d] = std::sin((d + 1) * phi) - u[d];
      rrrc.step(activations[k], error, u);
      checksum += u.sum();
    }
    rrrc.start_cycle();
  }
  drivers::print_checksum("rrrc", checksum);
  return 0;
}
