// DMP step and fit benchmarks: the shared-activation kernels against a naive per-DOF reference in
// the same binary, so the ratio is measured in one run.

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "tandem/primitives/discrete_dmp.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/primitives/periodic_dmp.hpp"

namespace tandem {
namespace {

constexpr int kKernels = 25;
constexpr double kDt = 1e-3;

Eigen::MatrixXd random_weights(int kernels, int dofs, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  Eigen::MatrixXd w(kernels, dofs);
  for (Eigen::Index i = 0; i < w.size(); ++i) w.data()[i] = u(rng);
  return w;
}

// The way public DMP code evaluates a periodic DMP: one object per DOF, each recomputing its
// kernels with std::exp and std::cos per kernel.
struct NaivePeriodicDof {
  std::vector<double> centres, widths, weights;
  double y = 0.0, z = 0.0, g = 0.0;
  void step(double phase, double omega, double alpha_z, double beta_z, double dt) {
    double sum = 0.0, weighted = 0.0;
    for (std::size_t i = 0; i < centres.size(); ++i) {
      const double psi = std::exp(widths[i] * (std::cos(phase - centres[i]) - 1.0));
      sum += psi;
      weighted += weights[i] * psi;
    }
    const double f = weighted / sum;
    z += dt * omega * (alpha_z * (beta_z * (g - y) - z) + f);
    y += dt * omega * z;
  }
};

struct NaiveDiscreteDof {
  std::vector<double> centres, widths, weights;
  double y = 0.0, z = 0.0, g = 1.0, y0 = 0.0;
  void step(double x, double tau, double alpha_z, double beta_z, double dt) {
    double sum = 0.0, weighted = 0.0;
    for (std::size_t i = 0; i < centres.size(); ++i) {
      const double d = x - centres[i];
      const double psi = std::exp(-widths[i] * d * d);
      sum += psi;
      weighted += weights[i] * psi;
    }
    const double f = weighted / sum * x * (g - y0);
    z += dt / tau * (alpha_z * (beta_z * (g - y) - z) + f);
    y += dt / tau * z;
  }
};

// periodic_step runs the path the CPU selects (AVX2 where present); periodic_step_portable forces
// the SSE2 path that every x86-64 has (same bits, see SimdPath).
void run_periodic_step(benchmark::State& bench, bool portable) {
  const int dofs = static_cast<int>(bench.range(0));
  PeriodicDmp dmp({}, random_weights(kKernels, dofs, 1), Eigen::VectorXd::Zero(dofs),
                  2.0 * std::numbers::pi);
  if (portable) dmp.set_simd_path(SimdPath::kPortable);
  bench.SetLabel(simd_path_name(dmp.basis().simd_path()));
  PeriodicDmpState state = dmp.initial_state(Eigen::VectorXd::Zero(dofs));
  PeriodicDmpWorkspace ws = dmp.make_workspace();
  for (auto _ : bench) {
    dmp.step(state, kDt, ws);
    benchmark::DoNotOptimize(state.y.data());
    benchmark::ClobberMemory();
  }
}

void periodic_step(benchmark::State& bench) { run_periodic_step(bench, false); }
void periodic_step_portable(benchmark::State& bench) { run_periodic_step(bench, true); }

void periodic_step_naive(benchmark::State& bench) {
  const int dofs = static_cast<int>(bench.range(0));
  const PeriodicDmp reference({}, random_weights(kKernels, dofs, 1), Eigen::VectorXd::Zero(dofs),
                              2.0 * std::numbers::pi);
  std::vector<NaivePeriodicDof> arm(dofs);
  for (int d = 0; d < dofs; ++d) {
    const Basis& b = reference.basis();
    arm[d].centres.assign(b.centres().data(), b.centres().data() + kKernels);
    arm[d].widths.assign(b.widths().data(), b.widths().data() + kKernels);
    arm[d].weights.assign(reference.weights().col(d).data(),
                          reference.weights().col(d).data() + kKernels);
  }
  const double omega = reference.omega_rad_per_s();
  const double alpha_z = reference.params().alpha_z;
  const double beta_z = reference.params().beta_z;
  double phase = 0.0;
  for (auto _ : bench) {
    for (auto& dof : arm) dof.step(phase, omega, alpha_z, beta_z, kDt);
    phase += omega * kDt;
    if (phase >= 2.0 * std::numbers::pi) phase -= 2.0 * std::numbers::pi;
    benchmark::DoNotOptimize(arm.data());
    benchmark::ClobberMemory();
  }
}

void discrete_step(benchmark::State& bench) {
  const int dofs = static_cast<int>(bench.range(0));
  const DiscreteDmp dmp({}, random_weights(kKernels, dofs, 2), Eigen::VectorXd::Zero(dofs),
                        Eigen::VectorXd::Ones(dofs), 1.0);
  DiscreteDmpState state = dmp.initial_state();
  DiscreteDmpWorkspace ws = dmp.make_workspace();
  int k = 0;
  for (auto _ : bench) {
    dmp.step(state, kDt, ws);
    if (++k == 1000) {  // stay inside the movement, where the kernels are active
      k = 0;
      state = dmp.initial_state();
    }
    benchmark::DoNotOptimize(state.y.data());
    benchmark::ClobberMemory();
  }
}

void discrete_step_naive(benchmark::State& bench) {
  const int dofs = static_cast<int>(bench.range(0));
  const DiscreteDmp reference({}, random_weights(kKernels, dofs, 2), Eigen::VectorXd::Zero(dofs),
                              Eigen::VectorXd::Ones(dofs), 1.0);
  std::vector<NaiveDiscreteDof> arm(dofs);
  for (int d = 0; d < dofs; ++d) {
    const Basis& b = reference.basis();
    arm[d].centres.assign(b.centres().data(), b.centres().data() + kKernels);
    arm[d].widths.assign(b.widths().data(), b.widths().data() + kKernels);
    arm[d].weights.assign(reference.weights().col(d).data(),
                          reference.weights().col(d).data() + kKernels);
  }
  const double alpha_z = reference.params().alpha_z;
  const double beta_z = reference.params().beta_z;
  const double alpha_x = reference.params().alpha_x;
  double x = 1.0;
  int k = 0;
  for (auto _ : bench) {
    for (auto& dof : arm) dof.step(x, 1.0, alpha_z, beta_z, kDt);
    x *= std::exp(-alpha_x * kDt);
    if (++k == 1000) {
      k = 0;
      x = 1.0;
      for (auto& dof : arm) dof.y = dof.z = 0.0;
    }
    benchmark::DoNotOptimize(arm.data());
    benchmark::ClobberMemory();
  }
}

// Periodic fit of 1000 samples: derivative estimation (smoothing + central differences),
// P1 eq 6 targets, activation matrix and batch LWR.
void batch_fit(benchmark::State& bench) {
  const int samples = static_cast<int>(bench.range(0));
  const int dofs = static_cast<int>(bench.range(1));
  const double omega = 2.0 * std::numbers::pi / (samples * kDt);
  Eigen::MatrixXd demo(samples, dofs);
  for (int t = 0; t < samples; ++t) {
    for (int d = 0; d < dofs; ++d) {
      const double phi = omega * t * kDt;
      demo(t, d) = std::sin(phi + d) + 0.3 * std::cos(2.0 * phi + 0.5 * d);
    }
  }
  for (auto _ : bench) {
    PeriodicDmpFit fit = fit_periodic_dmp({}, demo, kDt, omega);
    benchmark::DoNotOptimize(fit.dmp.weights().data());
  }
}

BENCHMARK(periodic_step)->Name("periodic_step")->Arg(1)->Arg(7)->Arg(14);
BENCHMARK(periodic_step_naive)->Name("periodic_step_naive")->Arg(1)->Arg(7)->Arg(14);
BENCHMARK(periodic_step_portable)->Name("periodic_step_portable")->Arg(1)->Arg(7)->Arg(14);
BENCHMARK(discrete_step)->Name("discrete_step")->Arg(1)->Arg(7)->Arg(14);
BENCHMARK(discrete_step_naive)->Name("discrete_step_naive")->Arg(1)->Arg(7)->Arg(14);
BENCHMARK(batch_fit)->Name("batch_fit")->Args({1000, 7})->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace tandem
