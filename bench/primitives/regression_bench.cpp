// Online regression and frequency extraction per control tick: per-kernel ILWR (P1 eq 7-9),
// shared-covariance RLS (P3 eq 15), one AFO with a 10-harmonic Fourier series and a pool of 6
// AFOs. Activations are computed outside the timed loop (the DMP computes them once per phase),
// cycling over one period of phases. Each fast kernel carries a naive reference in this binary:
// ILWR with one P per DOF and the division form of eq 8, RLS with one covariance per output.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "tandem/primitives/afo.hpp"
#include "tandem/primitives/basis.hpp"
#include "tandem/primitives/ilwr.hpp"
#include "tandem/primitives/rls.hpp"

namespace tandem {
namespace {

constexpr int kKernels = 25;
constexpr int kTicksPerPeriod = 1000;

// Timings here are disturbed by other processes: report the minimum over repetitions too.
double minimum(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

struct Phases {
  std::vector<BasisActivation> activations;
  std::vector<Eigen::VectorXd> targets;
};

Phases make_phases(int dofs) {
  const Basis basis = Basis::von_mises(kKernels, 0.5);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.1);
  Phases phases{std::vector<BasisActivation>(kTicksPerPeriod, BasisActivation(kKernels)),
                std::vector<Eigen::VectorXd>(kTicksPerPeriod, Eigen::VectorXd(dofs))};
  for (int k = 0; k < kTicksPerPeriod; ++k) {
    const double phi = 2.0 * std::numbers::pi * (k + 0.5) / kTicksPerPeriod;
    basis.evaluate(phi, phases.activations[k]);
    for (int d = 0; d < dofs; ++d) phases.targets[k][d] = std::sin((d + 1) * phi) + noise(rng);
  }
  return phases;
}

// ilwr_update: the path the CPU selects (AVX2 where present); ilwr_update_portable: SSE2.
void run_ilwr_update(benchmark::State& state, bool portable) {
  const int dofs = static_cast<int>(state.range(0));
  const Phases phases = make_phases(dofs);
  IlwrParams params;
  params.forgetting = 0.99;  // P2 feed-forward learning
  Ilwr ilwr(kKernels, dofs, params);
  if (portable) ilwr.set_simd_path(SimdPath::kPortable);
  state.SetLabel(simd_path_name(ilwr.simd_path()));
  int k = 0;
  for (auto _ : state) {
    ilwr.update(phases.activations[k].psi, 1.0, phases.targets[k]);
    benchmark::DoNotOptimize(ilwr.weights().data());
    benchmark::ClobberMemory();
    k = k + 1 == kTicksPerPeriod ? 0 : k + 1;
  }
}
void ilwr_update(benchmark::State& state) { run_ilwr_update(state, false); }
void ilwr_update_portable(benchmark::State& state) { run_ilwr_update(state, true); }
BENCHMARK(ilwr_update_portable)
    ->Name("ilwr_update_portable")
    ->ComputeStatistics("min", minimum)
    ->Arg(1)
    ->Arg(7);
BENCHMARK(ilwr_update)->Name("ilwr_update")->ComputeStatistics("min", minimum)->Arg(1)->Arg(7);

// Naive reference: each DOF keeps its own P and applies eq 8 literally (division by psi).
void ilwr_update_naive(benchmark::State& state) {
  const int dofs = static_cast<int>(state.range(0));
  const Phases phases = make_phases(dofs);
  const double lambda = 0.99;
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(kKernels, dofs);
  Eigen::MatrixXd p = Eigen::MatrixXd::Ones(kKernels, dofs);
  int k = 0;
  for (auto _ : state) {
    const Eigen::VectorXd& psi = phases.activations[k].psi;
    const Eigen::VectorXd& f = phases.targets[k];
    for (int d = 0; d < dofs; ++d) {
      for (int i = 0; i < kKernels; ++i) {
        const double r = 1.0;
        p(i, d) =
            (p(i, d) - p(i, d) * p(i, d) * r * r / (lambda / psi[i] + p(i, d) * r * r)) / lambda;
        w(i, d) += psi[i] * p(i, d) * r * (f[d] - w(i, d) * r);
      }
    }
    benchmark::DoNotOptimize(w.data());
    benchmark::ClobberMemory();
    k = k + 1 == kTicksPerPeriod ? 0 : k + 1;
  }
}
BENCHMARK(ilwr_update_naive)
    ->Name("ilwr_update_naive")
    ->ComputeStatistics("min", minimum)
    ->Arg(1)
    ->Arg(7);

void rls_update(benchmark::State& state) {
  const int dofs = static_cast<int>(state.range(0));
  const Phases phases = make_phases(dofs);
  RlsParams params;
  params.forgetting = 0.992;  // P3 stirring
  Rls rls(kKernels, dofs, params);
  int k = 0;
  for (auto _ : state) {
    rls.update(phases.activations[k].normalized, phases.targets[k]);
    benchmark::DoNotOptimize(rls.weights().data());
    benchmark::ClobberMemory();
    k = k + 1 == kTicksPerPeriod ? 0 : k + 1;
  }
}
BENCHMARK(rls_update)->Name("rls_update")->ComputeStatistics("min", minimum)->Arg(1)->Arg(7);

// Naive reference: one full RLS (own covariance) per output.
void rls_update_per_output(benchmark::State& state) {
  const int dofs = static_cast<int>(state.range(0));
  const Phases phases = make_phases(dofs);
  RlsParams params;
  params.forgetting = 0.992;
  std::vector<Rls> learners(dofs, Rls(kKernels, 1, params));
  int k = 0;
  for (auto _ : state) {
    for (int d = 0; d < dofs; ++d) {
      learners[d].update(phases.activations[k].normalized, phases.targets[k].segment(d, 1));
      benchmark::DoNotOptimize(learners[d].weights().data());
    }
    benchmark::ClobberMemory();
    k = k + 1 == kTicksPerPeriod ? 0 : k + 1;
  }
}
BENCHMARK(rls_update_per_output)
    ->Name("rls_update_per_output")
    ->ComputeStatistics("min", minimum)
    ->Arg(1)
    ->Arg(7);

std::vector<double> signal_samples() {
  std::vector<double> y(kTicksPerPeriod);
  for (int k = 0; k < kTicksPerPeriod; ++k) {
    const double t = 2.0 * std::numbers::pi * k / kTicksPerPeriod;
    y[k] = std::sin(t) + 0.5 * std::sin(2.0 * t + 0.3) + 0.25 * std::sin(3.0 * t + 1.1);
  }
  return y;
}

void afo_step(benchmark::State& state) {
  const std::vector<double> y = signal_samples();
  AdaptiveFourierOscillatorParams params;
  params.harmonics = 10;
  AdaptiveFourierOscillator afo(params);
  int k = 0;
  for (auto _ : state) {
    afo.step(y[k], 0.001);
    benchmark::DoNotOptimize(afo.phase_rad());
    k = k + 1 == kTicksPerPeriod ? 0 : k + 1;
  }
}
BENCHMARK(afo_step)->Name("afo_step")->ComputeStatistics("min", minimum);

void afo_pool_step(benchmark::State& state) {
  const std::vector<double> y = signal_samples();
  AfoPool pool;  // 6 oscillators
  int k = 0;
  for (auto _ : state) {
    pool.step(y[k], 0.001);
    benchmark::DoNotOptimize(pool.frequency_rad_per_s());
    k = k + 1 == kTicksPerPeriod ? 0 : k + 1;
  }
}
BENCHMARK(afo_pool_step)->Name("afo_pool_step")->ComputeStatistics("min", minimum);

}  // namespace
}  // namespace tandem
