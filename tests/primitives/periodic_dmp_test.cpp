#include "tandem/primitives/periodic_dmp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "malloc_counter.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

constexpr double kPi = std::numbers::pi;

// Three harmonics of Omega = pi rad/s (period 2 s).
constexpr double kOmega = kPi;
constexpr double kA1 = 0.3, kA2 = 0.15, kA3 = 0.05;
double three_harmonics(double t) {
  return kA1 * std::sin(kOmega * t) + kA2 * std::cos(2 * kOmega * t + 0.4) +
         kA3 * std::sin(3 * kOmega * t + 1.0);
}

Eigen::MatrixXd demo_samples(double dt_s, int samples) {
  Eigen::MatrixXd y(samples, 2);
  for (int t = 0; t < samples; ++t) {
    y(t, 0) = three_harmonics(t * dt_s);
    y(t, 1) = 1.0 - 2.0 * three_harmonics(t * dt_s + 0.3);
  }
  return y;
}

// Closed form of the unforced DMP: e = y - g obeys e'' + Omega alpha_z e' + Omega^2 alpha_z
// beta_z e = 0, double root lambda = Omega alpha_z / 2 for alpha_z = 4 beta_z.
double closed_form(double e0, double v0, double lambda, double t) {
  return (e0 + (v0 + lambda * e0) * t) * std::exp(-lambda * t);
}

double max_error_to_closed_form(DmpIntegrator integrator, double dt_s) {
  PeriodicDmpParams params;
  params.integrator = integrator;
  const double omega = 0.5;
  PeriodicDmp dmp(params, Eigen::MatrixXd::Zero(params.kernels, 1), Eigen::VectorXd::Ones(1),
                  omega);
  PeriodicDmpState state = dmp.initial_state(Eigen::VectorXd::Zero(1));
  PeriodicDmpWorkspace ws = dmp.make_workspace();
  const double lambda = omega * params.alpha_z / 2.0;
  double max_err = 0.0;
  const int steps = static_cast<int>(std::lround(1.0 / dt_s));
  for (int k = 1; k <= steps; ++k) {
    dmp.step(state, dt_s, ws);
    max_err =
        std::max(max_err, std::abs(state.y[0] - 1.0 - closed_form(-1.0, 0.0, lambda, k * dt_s)));
  }
  return max_err;
}

Eigen::MatrixXd rollout(const PeriodicDmp& dmp, PeriodicDmpState state, int steps, double dt_s) {
  PeriodicDmpWorkspace ws = dmp.make_workspace();
  Eigen::MatrixXd out(steps, dmp.dofs());
  for (int k = 0; k < steps; ++k) {
    dmp.step(state, dt_s, ws);
    out.row(k) = state.y.transpose();
  }
  return out;
}

TEST(PeriodicDmp, UnforcedConvergesToGoalWithoutOvershoot) {
  PeriodicDmp dmp({}, Eigen::MatrixXd::Zero(25, 1), Eigen::VectorXd::Constant(1, -0.5), 2.0);
  PeriodicDmpState state = dmp.initial_state(Eigen::VectorXd::Constant(1, 0.5));
  PeriodicDmpWorkspace ws = dmp.make_workspace();
  double previous = state.y[0];
  for (int k = 0; k < 1000; ++k) {
    dmp.step(state, 1e-3, ws);
    // Critically damped from rest: monotone towards the goal, never beyond (rounding 1e-12).
    ASSERT_LE(state.y[0], previous + 1e-12);
    ASSERT_GE(state.y[0], -0.5 - 1e-12);
    previous = state.y[0];
  }
  // lambda = Omega alpha_z / 2 = 48 /s; after 1 s the error is e^{-48} 49: below 1e-9.
  EXPECT_NEAR(state.y[0], -0.5, 1e-9);
  // The phase advanced Omega * 1 s = 2 rad (modulo 2 pi), accumulated over 1000 additions.
  EXPECT_NEAR(state.phase_rad, 2.0, 1e-10);
}

TEST(PeriodicDmp, EulerAndRk4MatchClosedFormWithTheirOrder) {
  const double euler_1 = max_error_to_closed_form(DmpIntegrator::kSemiImplicitEuler, 1e-3);
  const double euler_2 = max_error_to_closed_form(DmpIntegrator::kSemiImplicitEuler, 5e-4);
  const double rk4_1 = max_error_to_closed_form(DmpIntegrator::kRungeKutta4, 8e-3);
  const double rk4_2 = max_error_to_closed_form(DmpIntegrator::kRungeKutta4, 4e-3);
  // lambda = 12 /s: first order error ~ lambda dt / 2 of the unit step; ratio 2 on halving dt.
  EXPECT_LT(euler_1, 1e-2);
  EXPECT_NEAR(euler_1 / euler_2, 2.0, 0.2);
  // Fourth order: ratio 16 on halving dt (15 % slack for higher-order terms).
  EXPECT_LT(rk4_1, 1e-5);
  EXPECT_NEAR(rk4_1 / rk4_2, 16.0, 2.5);
}

// Why the bound: per-kernel LWR is a local weighted mean, so fitting and blending smooth f_targ
// twice with kernels of angular width 1/sqrt(h); f_targ is dominated by alpha_z beta_z (y - g),
// so harmonic k of y loses the fraction 1 - exp(-k^2 / h). The predicted RMS error of DOF 0 is
// sqrt(sum_k (a_k (1 - exp(-k^2 / h)))^2 / 2): 0.63 % of its range of 0.73 for N = 25 (h = 87.8),
// 0.15 % for N = 60 (h = 506). The test allows 25 % above it (blending of neighbours and the
// first-order integration add a little) and requires at least 75 % of it (the error really is
// this smoothing loss).
double predicted_rms(double h) {
  double sq = 0.0;
  const double a[3] = {kA1, kA2, kA3};
  for (int k = 1; k <= 3; ++k) {
    const double loss = a[k - 1] * (1.0 - std::exp(-k * k / h));
    sq += 0.5 * loss * loss;
  }
  return std::sqrt(sq);
}

class PeriodicDmpFitTest : public ::testing::TestWithParam<int> {};

TEST_P(PeriodicDmpFitTest, ReproducesThreeHarmonicSignal) {
  const double dt_s = 1e-3;
  const int period = 2000;  // one period of 2 s
  const Eigen::MatrixXd demo = demo_samples(dt_s, period);
  PeriodicDmpParams params;
  params.kernels = GetParam();
  const PeriodicDmpFit fit = fit_periodic_dmp(params, demo, dt_s, kOmega);
  EXPECT_NEAR(fit.dmp.goal()[0], 0.0, 1e-12);  // mean of whole periods of sines
  const Eigen::MatrixXd out = rollout(fit.dmp, fit.initial_state, 3 * period, dt_s);
  const double predicted = predicted_rms(fit.dmp.basis().widths()[0]);
  for (Eigen::Index d = 0; d < 2; ++d) {
    const double scale = d == 0 ? 1.0 : 2.0;
    double sq = 0.0;
    for (int k = 2 * period; k < 3 * period; ++k) {  // last period: transients are gone
      const double e = out(k, d) - demo((k + 1) % period, d);
      sq += e * e;
    }
    const double rms = std::sqrt(sq / period);
    EXPECT_LT(rms, 1.25 * scale * predicted) << "DOF " << d;
    EXPECT_GT(rms, 0.75 * scale * predicted) << "DOF " << d;
    // In range terms: the default N = 25 stays below 1.1 % of the range, N = 60 below 0.2 %.
    const double range = demo.col(d).maxCoeff() - demo.col(d).minCoeff();
    EXPECT_LT(rms, (GetParam() == 25 ? 0.011 : 0.002) * range) << "DOF " << d;
  }
}

INSTANTIATE_TEST_SUITE_P(Kernels, PeriodicDmpFitTest, ::testing::Values(25, 60));

TEST(PeriodicDmp, FrequencyScalesTimeExactly) {
  const double dt_s = 1e-3;
  PeriodicDmpFit fit = fit_periodic_dmp({}, demo_samples(dt_s, 2000), dt_s, kOmega);
  const Eigen::MatrixXd slow = rollout(fit.dmp, fit.initial_state, 3000, dt_s);
  fit.dmp.set_omega(2.0 * kOmega);
  PeriodicDmpState state = fit.initial_state;
  state.z = fit.initial_state.z;  // z is velocity / Omega: the same z means twice the velocity
  const Eigen::MatrixXd fast = rollout(fit.dmp, state, 3000, 0.5 * dt_s);
  // Every term of a step is multiplied by Omega dt, so doubling Omega and halving dt computes the
  // same numbers: the path is traversed twice as fast (rounding only).
  EXPECT_LT((slow - fast).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PeriodicDmp, FrequencyChangeWhileRunningRescalesTheRestOfThePath) {
  const double dt_s = 1e-3;
  PeriodicDmpFit fit = fit_periodic_dmp({}, demo_samples(dt_s, 2000), dt_s, kOmega);
  PeriodicDmpWorkspace ws = fit.dmp.make_workspace();
  PeriodicDmpState a = fit.initial_state;
  for (int k = 0; k < 777; ++k) fit.dmp.step(a, dt_s, ws);
  PeriodicDmpState b = a;
  // Continue a at Omega; b at 1.6 Omega with dt / 1.6: the same Omega dt per step, so b runs
  // through exactly the same states 1.6 times faster (the state z is velocity / Omega).
  PeriodicDmp fast = fit.dmp;
  fast.set_omega(1.6 * kOmega);
  for (int k = 0; k < 1500; ++k) {
    fit.dmp.step(a, dt_s, ws);
    fast.step(b, dt_s / 1.6, ws);
  }
  EXPECT_LT((a.y - b.y).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(a.phase_rad, b.phase_rad, 1e-12);
}

TEST(PeriodicDmp, EulerAndRk4RolloutsAgree) {
  const double dt_s = 1e-3;
  const Eigen::MatrixXd demo = demo_samples(dt_s, 2000);
  PeriodicDmpParams euler;
  PeriodicDmpParams rk4;
  rk4.integrator = DmpIntegrator::kRungeKutta4;
  const PeriodicDmpFit fe = fit_periodic_dmp(euler, demo, dt_s, kOmega);
  const PeriodicDmpFit fr = fit_periodic_dmp(rk4, demo, dt_s, kOmega);
  EXPECT_EQ(fe.dmp.weights(), fr.dmp.weights());  // the fit does not depend on the integrator
  const Eigen::MatrixXd ye = rollout(fe.dmp, fe.initial_state, 4000, dt_s);
  const Eigen::MatrixXd yr = rollout(fr.dmp, fr.initial_state, 4000, dt_s);
  // Semi-implicit Euler is first order: on the limit cycle its error is of order Omega dt = 0.3 %
  // of the harmonics' amplitudes (3e-4 here); RK4 is exact by comparison. 2e-3 bounds it.
  EXPECT_LT((ye - yr).col(0).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_GT((ye - yr).col(0).cwiseAbs().maxCoeff(), 1e-6);  // they are different schemes
}

TEST(PeriodicDmp, AmplitudeAndGoalActLinearly) {
  const double dt_s = 1e-3;
  PeriodicDmpFit fit = fit_periodic_dmp({}, demo_samples(dt_s, 2000), dt_s, kOmega);
  const Eigen::VectorXd g = fit.dmp.goal();
  const Eigen::MatrixXd base = rollout(fit.dmp, fit.initial_state, 2500, dt_s);
  // r scales f; the dynamics are linear in (y - g, z, f), so starting from the scaled state the
  // whole path scales: y_r - g = r (y - g). Moving g (and the start) by dg shifts y by dg.
  const double r = 1.7;
  Eigen::VectorXd dg(2);
  dg << 0.25, -1.0;
  PeriodicDmp moved = fit.dmp;
  moved.set_amplitude(r);
  moved.set_goal(g + dg);
  PeriodicDmpState state = fit.initial_state;
  state.y = g + dg + r * (fit.initial_state.y - g);
  state.z = r * fit.initial_state.z;
  const Eigen::MatrixXd out = rollout(moved, state, 2500, dt_s);
  for (Eigen::Index d = 0; d < 2; ++d) {
    const Eigen::ArrayXd expected = g[d] + dg[d] + r * (base.col(d).array() - g[d]);
    EXPECT_LT((out.col(d).array() - expected).abs().maxCoeff(), 1e-12) << "DOF " << d;
  }
}

TEST(PeriodicDmp, GoalChangeWhileRunningAddsTheCriticallyDampedResponse) {
  const double dt_s = 1e-3;
  PeriodicDmpParams params;
  params.integrator = DmpIntegrator::kRungeKutta4;
  PeriodicDmpFit fit = fit_periodic_dmp(params, demo_samples(dt_s, 2000), dt_s, kOmega);
  PeriodicDmpState a = fit.initial_state;
  PeriodicDmpWorkspace ws = fit.dmp.make_workspace();
  for (int k = 0; k < 700; ++k) fit.dmp.step(a, dt_s, ws);
  PeriodicDmpState b = a;
  PeriodicDmp moved = fit.dmp;
  Eigen::VectorXd g_new = fit.dmp.goal();
  g_new[0] += 0.4;
  moved.set_goal(g_new);
  const double lambda = kOmega * params.alpha_z / 2.0;
  double max_err = 0.0;
  for (int k = 1; k <= 1500; ++k) {
    fit.dmp.step(a, dt_s, ws);
    moved.step(b, dt_s, ws);
    // By linearity the difference is the unforced response to the goal step: starts at
    // e = -0.4 at rest relative to the new offset.
    const double diff = b.y[0] - a.y[0] - 0.4;
    max_err = std::max(max_err, std::abs(diff - closed_form(-0.4, 0.0, lambda, k * dt_s)));
    ASSERT_NEAR(b.y[1], a.y[1], 1e-12);  // the other DOF is untouched
  }
  // RK4, lambda dt = 0.075: error (lambda dt)^4 / 120 of a 0.4 step is below 1e-6.
  EXPECT_LT(max_err, 1e-6);
}

TEST(PeriodicDmp, ConstantCouplingShiftsTheCycle) {
  PeriodicDmp dmp({}, Eigen::MatrixXd::Zero(25, 1), Eigen::VectorXd::Zero(1), 3.0);
  PeriodicDmpState state = dmp.initial_state(Eigen::VectorXd::Zero(1));
  PeriodicDmpWorkspace ws = dmp.make_workspace();
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(1, 0.12);
  const Eigen::VectorXd d = Eigen::VectorXd::Constant(1, -5.76);
  for (int k = 0; k < 3000; ++k) dmp.step(state, 1e-3, ws, c, d);
  // Equilibrium of P2 eq 6 with P1 eq 15: z = -C, y = g + C / beta_z + d / (alpha_z beta_z)
  // = 0.01 - 0.01 = 0; check the parts separately too.
  EXPECT_NEAR(state.y[0], 0.0, 1e-9);
  EXPECT_NEAR(state.z[0], -0.12, 1e-9);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
  for (int k = 0; k < 3000; ++k) dmp.step(state, 1e-3, ws, c, zero);
  EXPECT_NEAR(state.y[0], 0.01, 1e-9);
}

// The AVX2 step (basis, forcing and Euler loops) runs the portable step's operations in the same
// order: rollouts agree bit for bit, with and without coupling terms, for several DOF counts.
TEST(PeriodicDmp, SimdPathsGiveIdenticalRollouts) {
  if (!simd_path_supported(SimdPath::kAvx2)) GTEST_SKIP() << "this CPU has no AVX2";
  for (int dofs : {1, 7, 14, 20}) {
    const Eigen::MatrixXd weights = Eigen::MatrixXd::Random(25, dofs) * 50.0;  // fixed sequence
    PeriodicDmp portable({}, weights, Eigen::VectorXd::Constant(dofs, 0.2), 2.0 * kPi);
    PeriodicDmp avx2 = portable;
    portable.set_simd_path(SimdPath::kPortable);
    avx2.set_simd_path(SimdPath::kAvx2);
    PeriodicDmpState a = portable.initial_state(Eigen::VectorXd::Zero(dofs));
    PeriodicDmpState b = a;
    PeriodicDmpWorkspace wa = portable.make_workspace();
    PeriodicDmpWorkspace wb = avx2.make_workspace();
    const Eigen::VectorXd c = Eigen::VectorXd::LinSpaced(dofs, -0.1, 0.1);
    const Eigen::VectorXd d = Eigen::VectorXd::LinSpaced(dofs, 0.5, -0.5);
    for (int k = 0; k < 3000; ++k) {
      if (k < 1500) {
        portable.step(a, 1e-3, wa);
        avx2.step(b, 1e-3, wb);
      } else {
        portable.step(a, 1e-3, wa, c, d);
        avx2.step(b, 1e-3, wb, c, d);
      }
    }
    EXPECT_EQ(a.y, b.y) << dofs;
    EXPECT_EQ(a.z, b.z) << dofs;
    EXPECT_EQ(a.phase_rad, b.phase_rad) << dofs;
    EXPECT_GT(a.y.cwiseAbs().maxCoeff(), 0.01);  // the rollout moved
  }
}

TEST(PeriodicDmp, SharedActivationStepEqualsOwnStep) {
  const double dt_s = 1e-3;
  PeriodicDmpFit fit = fit_periodic_dmp({}, demo_samples(dt_s, 2000), dt_s, kOmega);
  PeriodicDmpState a = fit.initial_state;
  PeriodicDmpState b = fit.initial_state;
  PeriodicDmpWorkspace ws = fit.dmp.make_workspace();
  BasisActivation shared(fit.dmp.kernels());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(2);
  for (int k = 0; k < 500; ++k) {
    fit.dmp.step(a, dt_s, ws);
    fit.dmp.basis().evaluate(b.phase_rad, shared);
    fit.dmp.step(b, dt_s, ws, shared, zero, zero);
  }
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.phase_rad, b.phase_rad);
}

TEST(PeriodicDmp, StepDoesNotAllocate) {
  for (DmpIntegrator integrator :
       {DmpIntegrator::kSemiImplicitEuler, DmpIntegrator::kRungeKutta4}) {
    PeriodicDmpParams params;
    params.integrator = integrator;
    PeriodicDmp dmp(params, Eigen::MatrixXd::Ones(params.kernels, 14), Eigen::VectorXd::Zero(14),
                    kOmega);
    PeriodicDmpState state = dmp.initial_state(Eigen::VectorXd::Zero(14));
    PeriodicDmpWorkspace ws = dmp.make_workspace();
    BasisActivation shared(params.kernels);
    const Eigen::VectorXd c = Eigen::VectorXd::Constant(14, 0.1);
    const Eigen::VectorXd d = Eigen::VectorXd::Constant(14, 0.2);
    const Eigen::VectorXd g = Eigen::VectorXd::Constant(14, 0.5);
    const Eigen::MatrixXd w = Eigen::MatrixXd::Constant(params.kernels, 14, 0.3);
    Eigen::VectorXd target(14);
    const long mallocs = test::count_mallocs([&] {
      dmp.step(state, 1e-3, ws);
      dmp.step(state, 1e-3, ws, c, d);
      dmp.basis().evaluate(state.phase_rad, shared);
      dmp.step(state, 1e-3, ws, shared, c, d);
      dmp.set_goal(g);
      dmp.set_omega(2.0);
      dmp.set_amplitude(0.5);
      dmp.set_weights(w);
      periodic_learning_target(dmp, state.y, c, d, target);
    });
    EXPECT_EQ(mallocs, 0) << integrator_name(integrator);
  }
}

TEST(PeriodicDmp, MallocCounterSeesAllocations) {
  // The harness of StepDoesNotAllocate must be able to fail.
  if (!test::kMallocCounterEnabled) {
    GTEST_SKIP() << "malloc is not countable under AddressSanitizer";
  }
  const long mallocs = test::count_mallocs([] {
    std::vector<double> v(100, 1.0);
    volatile double sink = v[99];
    static_cast<void>(sink);
  });
  EXPECT_GE(mallocs, 1);
}

TEST(PeriodicDmp, ValidateNamesFieldAndValue) {
  PeriodicDmpParams params;
  params.kernels = 1;
  try {
    params.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "PeriodicDmpParams: kernels must be >= 2, got 1");
  }
  params = {};
  params.alpha_z = 0.0;
  try {
    params.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "PeriodicDmpParams: alpha_z must be > 0, got 0.000000");
  }
  PeriodicDmp dmp({}, Eigen::MatrixXd::Zero(25, 2), Eigen::VectorXd::Zero(2), 1.0);
  try {
    dmp.set_goal(Eigen::VectorXd::Zero(3));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "PeriodicDmp::set_goal: goal must have 2 entries, got 3");
  }
  try {
    dmp.set_omega(-1.0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "PeriodicDmp::set_omega: omega_rad_per_s must be finite and >= 0, got -1.000000");
  }
  try {
    fit_periodic_dmp({}, Eigen::MatrixXd::Zero(100, 1), 1e-3, 0.0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "fit_periodic_dmp: omega_rad_per_s must be finite and > 0, got 0.000000");
  }
}

}  // namespace
}  // namespace tandem
