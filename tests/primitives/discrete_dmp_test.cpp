#include "tandem/primitives/discrete_dmp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "malloc_counter.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/primitives/dmp_fit.hpp"

namespace tandem {
namespace {

DiscreteDmp unforced(const DiscreteDmpParams& params, double y0, double g, double tau_s) {
  return DiscreteDmp(params, Eigen::MatrixXd::Zero(params.kernels, 1),
                     Eigen::VectorXd::Constant(1, y0), Eigen::VectorXd::Constant(1, g), tau_s);
}

// Critically damped closed form of the unforced DMP: e = y - g obeys
// e'' + (alpha_z / tau) e' + (alpha_z beta_z / tau^2) e = 0 with a double root
// lambda = alpha_z / (2 tau) when alpha_z = 4 beta_z, so e(t) = (e0 + (v0 + lambda e0) t)
// e^{-lambda t}.
double closed_form(double e0, double v0, double lambda, double t) {
  return (e0 + (v0 + lambda * e0) * t) * std::exp(-lambda * t);
}

double max_error_to_closed_form(DmpIntegrator integrator, double dt_s) {
  DiscreteDmpParams params;
  params.integrator = integrator;
  const double tau_s = 1.0;
  DiscreteDmp dmp = unforced(params, 0.0, 1.0, tau_s);
  DiscreteDmpState state = dmp.initial_state();
  DiscreteDmpWorkspace ws = dmp.make_workspace();
  const double lambda = params.alpha_z / (2.0 * tau_s);
  double max_err = 0.0;
  const int steps = static_cast<int>(std::lround(1.0 / dt_s));
  for (int k = 1; k <= steps; ++k) {
    dmp.step(state, dt_s, ws);
    const double expected = 1.0 + closed_form(-1.0, 0.0, lambda, k * dt_s);
    max_err = std::max(max_err, std::abs(state.y[0] - expected));
  }
  return max_err;
}

Eigen::MatrixXd minimum_jerk(const Eigen::VectorXd& y0, const Eigen::VectorXd& g, double duration_s,
                             double dt_s) {
  const int n = static_cast<int>(std::lround(duration_s / dt_s)) + 1;
  Eigen::MatrixXd y(n, y0.size());
  for (int t = 0; t < n; ++t) {
    const double s = t * dt_s / duration_s;
    const double p = 10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s;
    y.row(t) = (y0 + (g - y0) * p).transpose();
  }
  return y;
}

Eigen::MatrixXd rollout(const DiscreteDmp& dmp, int steps, double dt_s) {
  DiscreteDmpState state = dmp.initial_state();
  DiscreteDmpWorkspace ws = dmp.make_workspace();
  Eigen::MatrixXd out(steps + 1, dmp.dofs());
  out.row(0) = state.y.transpose();
  for (int k = 1; k <= steps; ++k) {
    dmp.step(state, dt_s, ws);
    out.row(k) = state.y.transpose();
  }
  return out;
}

TEST(DiscreteDmp, UnforcedReachesGoalWithoutOvershoot) {
  for (DmpIntegrator integrator :
       {DmpIntegrator::kSemiImplicitEuler, DmpIntegrator::kRungeKutta4}) {
    DiscreteDmpParams params;
    params.integrator = integrator;
    DiscreteDmp dmp = unforced(params, -0.2, 0.7, 0.5);
    DiscreteDmpState state = dmp.initial_state();
    DiscreteDmpWorkspace ws = dmp.make_workspace();
    double previous = state.y[0];
    for (int k = 0; k < 2000; ++k) {
      dmp.step(state, 1e-3, ws);
      // Critically damped from rest: monotone, never past the goal (no tolerance needed beyond
      // rounding, 1e-12).
      ASSERT_GE(state.y[0], previous - 1e-12) << integrator_name(integrator) << " step " << k;
      ASSERT_LE(state.y[0], 0.7 + 1e-12) << integrator_name(integrator) << " step " << k;
      previous = state.y[0];
    }
    // After 2 s = 4 tau, e = 0.9 (1 + 96) e^{-192}: zero to double precision; 1e-9 allows rounding.
    EXPECT_NEAR(state.y[0], 0.7, 1e-9) << integrator_name(integrator);
    EXPECT_NEAR(state.x, std::exp(-params.alpha_x * 4.0), 1e-12);
  }
}

TEST(DiscreteDmp, EulerAndRk4MatchClosedFormWithTheirOrder) {
  const double euler_1 = max_error_to_closed_form(DmpIntegrator::kSemiImplicitEuler, 1e-3);
  const double euler_2 = max_error_to_closed_form(DmpIntegrator::kSemiImplicitEuler, 5e-4);
  const double rk4_1 = max_error_to_closed_form(DmpIntegrator::kRungeKutta4, 4e-3);
  const double rk4_2 = max_error_to_closed_form(DmpIntegrator::kRungeKutta4, 2e-3);
  // First order: global error ~ dt lambda / 2 ~ 1e-2 of the unit step at dt = 1 ms, lambda = 24;
  // halving dt halves it (ratio 2 within 10 %).
  EXPECT_LT(euler_1, 2e-2);
  EXPECT_NEAR(euler_1 / euler_2, 2.0, 0.2);
  // Fourth order: (lambda dt)^4 ~ 1e-4 times a small constant; halving dt divides it by 16
  // (within 15 %, higher-order terms).
  EXPECT_LT(rk4_1, 1e-5);
  EXPECT_NEAR(rk4_1 / rk4_2, 16.0, 2.5);
}

TEST(DiscreteDmp, FitReproducesMinimumJerkDemonstration) {
  const double dt_s = 1e-3;
  Eigen::VectorXd y0(3), g(3);
  y0 << 0.1, -0.3, 1.2;
  g << 0.6, 0.2, 0.4;
  const Eigen::MatrixXd demo = minimum_jerk(y0, g, 1.5, dt_s);
  for (DmpIntegrator integrator :
       {DmpIntegrator::kSemiImplicitEuler, DmpIntegrator::kRungeKutta4}) {
    DiscreteDmpParams params;
    params.integrator = integrator;
    const DiscreteDmpFit fit = fit_discrete_dmp(params, demo, dt_s);
    EXPECT_NEAR(fit.dmp.tau_s(), 1.5, 1e-12);
    const Eigen::MatrixXd out = rollout(fit.dmp, static_cast<int>(demo.rows()) - 1, dt_s);
    for (Eigen::Index d = 0; d < demo.cols(); ++d) {
      const double range = demo.col(d).maxCoeff() - demo.col(d).minCoeff();
      const double rms = std::sqrt((out.col(d) - demo.col(d)).squaredNorm() / demo.rows());
      // Required accuracy: RMS below 0.5 % of the demonstration's range.
      EXPECT_LT(rms, 0.005 * range) << integrator_name(integrator) << " DOF " << d;
    }
  }
}

TEST(DiscreteDmp, TauScalesTimeExactly) {
  const double dt_s = 1e-3;
  Eigen::VectorXd y0(2), g(2);
  y0 << 0.0, 1.0;
  g << 1.0, -0.5;
  DiscreteDmp dmp = fit_discrete_dmp({}, minimum_jerk(y0, g, 1.0, dt_s), dt_s).dmp;
  const Eigen::MatrixXd fast = rollout(dmp, 1000, dt_s);
  dmp.set_tau(2.0 * dmp.tau_s());
  const Eigen::MatrixXd slow = rollout(dmp, 1000, 2.0 * dt_s);
  // tau dy/dt = ...: with tau doubled and dt doubled every step computes the same numbers.
  EXPECT_LT((fast - slow).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(DiscreteDmp, TauChangeWhileRunningRescalesTheRestOfThePath) {
  const double dt_s = 1e-3;
  Eigen::VectorXd y0(2), g(2);
  y0 << 0.0, 1.0;
  g << 1.0, -0.5;
  DiscreteDmp dmp = fit_discrete_dmp({}, minimum_jerk(y0, g, 1.0, dt_s), dt_s).dmp;
  DiscreteDmpState a = dmp.initial_state();
  DiscreteDmpWorkspace ws = dmp.make_workspace();
  for (int k = 0; k < 333; ++k) dmp.step(a, dt_s, ws);
  DiscreteDmpState b = a;
  DiscreteDmp slow = dmp;
  slow.set_tau(3.0 * dmp.tau_s());
  for (int k = 0; k < 1000; ++k) {
    dmp.step(a, dt_s, ws);
    slow.step(b, 3.0 * dt_s, ws);
  }
  // Every term is scaled by dt / tau, phase included: same states, three times slower.
  EXPECT_LT((a.y - b.y).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(a.x, b.x, 1e-15);
}

TEST(DiscreteDmp, NewGoalAndStartScaleTheMovement) {
  const double dt_s = 1e-3;
  Eigen::VectorXd y0(1), g(1);
  y0 << 0.2;
  g << 1.0;
  DiscreteDmp dmp = fit_discrete_dmp({}, minimum_jerk(y0, g, 1.0, dt_s), dt_s).dmp;
  const Eigen::MatrixXd original = rollout(dmp, 1500, dt_s);
  Eigen::VectorXd y0_new(1), g_new(1);
  y0_new << -0.4;
  g_new << 2.0;
  dmp.set_start(y0_new);
  dmp.set_goal(g_new);
  const Eigen::MatrixXd moved = rollout(dmp, 1500, dt_s);
  // With f scaled by (g - y0) the system is linear in (y - y0, g - y0): the new path is the old
  // one mapped affinely, y' = y0' + (g' - y0') / (g - y0) (y - y0), up to rounding.
  const double k = (g_new[0] - y0_new[0]) / (g[0] - y0[0]);
  const Eigen::ArrayXd expected = y0_new[0] + k * (original.col(0).array() - y0[0]);
  EXPECT_LT((moved.col(0).array() - expected).abs().maxCoeff(), 1e-10);
  EXPECT_NEAR(moved(1500, 0), 2.0, 0.005 * 2.4);
}

TEST(DiscreteDmp, GoalChangeWhileRunningFollowsTheSecondOrderResponse) {
  DiscreteDmpParams params;
  params.integrator = DmpIntegrator::kRungeKutta4;
  params.amplitude_scaling = false;
  const double dt_s = 1e-3;
  DiscreteDmp dmp(params, Eigen::MatrixXd::Zero(params.kernels, 1), Eigen::VectorXd::Zero(1),
                  Eigen::VectorXd::Ones(1), 1.0);
  DiscreteDmpState state = dmp.initial_state();
  DiscreteDmpWorkspace ws = dmp.make_workspace();
  for (int k = 0; k < 100; ++k) dmp.step(state, dt_s, ws);
  const double e0 = state.y[0] - 3.0;
  const double v0 = state.z[0] / dmp.tau_s();
  dmp.set_goal(Eigen::VectorXd::Constant(1, 3.0));
  const double lambda = params.alpha_z / 2.0;
  double max_err = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    dmp.step(state, dt_s, ws);
    max_err = std::max(max_err, std::abs(state.y[0] - 3.0 - closed_form(e0, v0, lambda, k * dt_s)));
  }
  // RK4 at dt = 1 ms, lambda = 24: error ~ (lambda dt)^4 of a 3-unit step, below 1e-5.
  EXPECT_LT(max_err, 1e-5);
}

TEST(DiscreteDmp, ConstantCouplingShiftsTheEquilibrium) {
  DiscreteDmpParams params;
  DiscreteDmp dmp = unforced(params, 0.0, 1.0, 1.0);
  DiscreteDmpState state = dmp.initial_state();
  DiscreteDmpWorkspace ws = dmp.make_workspace();
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(1, 0.24);
  const Eigen::VectorXd d = Eigen::VectorXd::Constant(1, 28.8);
  for (int k = 0; k < 5000; ++k) dmp.step(state, 1e-3, ws, c, d);
  // Equilibrium of tau z' = alpha (beta (g - y) - z) + d, tau y' = z + C: z = -C and
  // y = g + C / beta + d / (alpha beta) = 1 + 0.02 + 0.05; the transient has decayed (e^{-120}).
  EXPECT_NEAR(state.y[0], 1.07, 1e-9);
  EXPECT_NEAR(state.z[0], -0.24, 1e-9);
}

// The AVX2 forcing and Euler loops run the portable loops' operations in the same order: rollouts
// agree bit for bit, with and without coupling terms.
TEST(DiscreteDmp, SimdPathsGiveIdenticalRollouts) {
  if (!simd_path_supported(SimdPath::kAvx2)) GTEST_SKIP() << "this CPU has no AVX2";
  for (int dofs : {1, 7, 14}) {
    DiscreteDmpParams params;
    const Eigen::MatrixXd weights = Eigen::MatrixXd::Random(params.kernels, dofs) * 100.0;
    DiscreteDmp portable(params, weights, Eigen::VectorXd::Zero(dofs),
                         Eigen::VectorXd::LinSpaced(dofs, 0.5, 1.5), 1.0);
    DiscreteDmp avx2 = portable;
    portable.set_simd_path(SimdPath::kPortable);
    avx2.set_simd_path(SimdPath::kAvx2);
    DiscreteDmpState a = portable.initial_state();
    DiscreteDmpState b = a;
    DiscreteDmpWorkspace wa = portable.make_workspace();
    DiscreteDmpWorkspace wb = avx2.make_workspace();
    const Eigen::VectorXd c = Eigen::VectorXd::Constant(dofs, 0.05);
    const Eigen::VectorXd d = Eigen::VectorXd::Constant(dofs, -2.0);
    for (int k = 0; k < 1200; ++k) {
      if (k < 600) {
        portable.step(a, 1e-3, wa);
        avx2.step(b, 1e-3, wb);
      } else {
        portable.step(a, 1e-3, wa, c, d);
        avx2.step(b, 1e-3, wb, c, d);
      }
    }
    EXPECT_EQ(a.y, b.y) << dofs;
    EXPECT_EQ(a.z, b.z) << dofs;
    EXPECT_EQ(a.x, b.x) << dofs;
  }
}

TEST(DiscreteDmp, StepDoesNotAllocate) {
  for (DmpIntegrator integrator :
       {DmpIntegrator::kSemiImplicitEuler, DmpIntegrator::kRungeKutta4}) {
    DiscreteDmpParams params;
    params.integrator = integrator;
    DiscreteDmp dmp(params, Eigen::MatrixXd::Ones(params.kernels, 7), Eigen::VectorXd::Zero(7),
                    Eigen::VectorXd::Ones(7), 1.0);
    DiscreteDmpState state = dmp.initial_state();
    DiscreteDmpWorkspace ws = dmp.make_workspace();
    BasisActivation shared(params.kernels);
    const Eigen::VectorXd c = Eigen::VectorXd::Constant(7, 0.1);
    const Eigen::VectorXd d = Eigen::VectorXd::Constant(7, 0.2);
    const Eigen::VectorXd g = Eigen::VectorXd::Constant(7, 0.5);
    const long mallocs = test::count_mallocs([&] {
      dmp.step(state, 1e-3, ws);
      dmp.step(state, 1e-3, ws, c, d);
      dmp.basis().evaluate(state.x, shared);
      dmp.step(state, 1e-3, ws, shared, c, d);
      dmp.set_goal(g);
      dmp.set_tau(1.5);
      dmp.reset(state);
    });
    EXPECT_EQ(mallocs, 0) << integrator_name(integrator);
  }
}

TEST(DiscreteDmp, ResetRestoresTheInitialStateExactly) {
  DiscreteDmpParams params;
  DiscreteDmp dmp(params, Eigen::MatrixXd::Ones(params.kernels, 3), Eigen::VectorXd::Zero(3),
                  Eigen::VectorXd::Ones(3), 1.0);
  DiscreteDmpState state = dmp.initial_state();
  DiscreteDmpWorkspace ws = dmp.make_workspace();
  for (int k = 0; k < 100; ++k) dmp.step(state, 1e-3, ws);
  const Eigen::VectorXd start = Eigen::VectorXd::Constant(3, 0.25);
  dmp.set_start(start);
  dmp.reset(state);
  const DiscreteDmpState fresh = dmp.initial_state();
  // Copies of the same numbers: equal bit for bit.
  EXPECT_EQ(state.y, fresh.y);
  EXPECT_EQ(state.z, fresh.z);
  EXPECT_EQ(state.x, fresh.x);
}

TEST(DiscreteDmp, ValidateNamesFieldAndValue) {
  DiscreteDmpParams params;
  params.kernels = 1;
  try {
    params.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "DiscreteDmpParams: kernels must be >= 2, got 1");
  }
  params = {};
  params.alpha_x = -1.0;
  try {
    params.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "DiscreteDmpParams: alpha_x must be finite and > 0, got -1.000000");
  }
  try {
    DiscreteDmp dmp({}, Eigen::MatrixXd::Zero(3, 2), Eigen::VectorXd::Zero(2),
                    Eigen::VectorXd::Zero(2), 1.0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "DiscreteDmp: weights must be 25 x 2 (kernels x DOFs), got 3 x 2");
  }
  DiscreteDmp dmp = unforced({}, 0.0, 1.0, 1.0);
  try {
    dmp.set_tau(0.0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "DiscreteDmp::set_tau: tau_s must be finite and > 0, got 0.000000");
  }
  Eigen::MatrixXd flat = Eigen::MatrixXd::Ones(10, 2);
  flat.col(0).setLinSpaced(0.0, 1.0);
  try {
    fit_discrete_dmp({}, flat, 1e-3);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "fit_discrete_dmp: DOF 1 ends where it starts (g - y0 = 0.000000); "
                 "amplitude_scaling needs g != y0, set amplitude_scaling = false");
  }
}

}  // namespace
}  // namespace tandem
