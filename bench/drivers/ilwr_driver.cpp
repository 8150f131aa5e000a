// Fixed work: per-kernel ILWR (P1 eq 7-9, forgetting 0.99) of 7 DOFs over 25 von Mises
// kernels, 100 periods of 1000 ticks; activations computed once per phase before the loop.
#include <cmath>
#include <numbers>
#include <vector>

#include "driver_support.hpp"
#include "tandem/primitives/basis.hpp"
#include "tandem/primitives/ilwr.hpp"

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
  IlwrParams params;
  params.forgetting = 0.99;
  Ilwr ilwr(kKernels, kDofs, params);
  const long periods = drivers::with_extra_work(100);
  for (long p = 0; p < periods; ++p) {
    for (int k = 0; k < kTicks; ++k) ilwr.update(activations[k].psi, 1.0, targets[k]);
  }
  drivers::print_checksum("ilwr", ilwr.weights().sum());
  return 0;
}
