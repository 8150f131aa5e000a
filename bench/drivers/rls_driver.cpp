// Fixed work: full-covariance RLS (P3 eq 15, forgetting 0.992) of 7 outputs sharing one 25x25
// covariance, 20 periods of 1000 ticks over normalized von Mises activations.
#include <cmath>
#include <numbers>
#include <vector>

#include "driver_support.hpp"
#include "tandem/primitives/basis.hpp"
#include "tandem/primitives/rls.hpp"

int main() {
  using namespace tandem;
  constexpr int kDofs = 7;
  constexpr int kKernels = 25;
  constexpr int kTicks = 1000;
  const Basis basis = Basis::von_mises(kKernels, 0.5);
  std::vector<BasisActivation> activations(kTicks, BasisActivation(kKernels));
  std::vector<Eigen::VectorXd> targets(kTicks, Eigen::VectorXd(kDofs));
  for (int k = 0; k < kTicks; ++k) {
    const double phi = 2.0 * std::numbers::pi * (k + 0.5) / kTicks;
    basis.evaluate(phi, activations[k]);
    for (int d = 0; d < kDofs; ++d) targets[k][d] = std::sin((d + 1) * phi);
  }
  RlsParams params;
  params.forgetting = 0.992;
  Rls rls(kKernels, kDofs, params);
  const long periods = drivers::with_extra_work(20);
  for (long p = 0; p < periods; ++p) {
    for (int k = 0; k < kTicks; ++k) rls.update(activations[k].normalized, targets[k]);
  }
  drivers::print_checksum("rls", rls.weights().sum());
  return 0;
}
