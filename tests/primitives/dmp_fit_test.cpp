#include "tandem/primitives/dmp_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(DmpFit, CircularDerivativesOfASine) {
  const int n = 1000;
  const double dt = 2.0 * kPi / n;  // one period of sin(t)
  Eigen::MatrixXd y(n, 1);
  for (int t = 0; t < n; ++t) y(t, 0) = std::sin(t * dt);
  for (int half : {0, 2}) {
    const DemoDerivatives d = differentiate_samples(y, dt, true, half);
    // Central differences on sin: relative bias dt^2 / 6 (first) and dt^2 / 12 (second); a
    // (2k+1)-tap moving average attenuates by k (k + 1) dt^2 / 6: together 4.6e-5 for k = 2 at
    // dt = 6.3e-3; 6e-5 bounds it.
    for (int t = 0; t < n; ++t) {
      ASSERT_NEAR(d.velocity(t, 0), std::cos(t * dt), 6e-5) << half << " " << t;
      ASSERT_NEAR(d.acceleration(t, 0), -std::sin(t * dt), 6e-5) << half << " " << t;
    }
  }
}

TEST(DmpFit, OneSidedEndsAreSecondOrder) {
  // A quadratic is differentiated exactly by second-order formulas (rounding aside).
  const int n = 50;
  const double dt = 0.01;
  Eigen::MatrixXd y(n, 2);
  for (int t = 0; t < n; ++t) {
    const double s = t * dt;
    y(t, 0) = 3.0 * s * s - s + 2.0;
    y(t, 1) = -s * s;
  }
  const DemoDerivatives d = differentiate_samples(y, dt, false, 0);
  for (int t = 0; t < n; ++t) {
    EXPECT_NEAR(d.velocity(t, 0), 6.0 * t * dt - 1.0, 1e-9);
    EXPECT_NEAR(d.acceleration(t, 0), 6.0, 1e-7);
    EXPECT_NEAR(d.acceleration(t, 1), -2.0, 1e-7);
  }
}

TEST(DmpFit, PeriodicTargetsMatchEquationSix) {
  const int n = 2000;
  const double dt = 1e-3;
  const double omega = 2.0 * kPi / (n * dt);
  Eigen::MatrixXd y(n, 1);
  for (int t = 0; t < n; ++t) y(t, 0) = 0.2 + 0.5 * std::sin(omega * t * dt);
  const PeriodicDmpParams params;
  const PeriodicDmpFit fit = fit_periodic_dmp(params, y, dt, omega);
  EXPECT_NEAR(fit.dmp.goal()[0], 0.2, 1e-12);
  Eigen::VectorXd target(1);
  for (int t = 0; t < n; t += 97) {
    const double phi = omega * t * dt;
    const double yr = 0.2 + 0.5 * std::sin(phi);
    const double ydr = 0.5 * omega * std::cos(phi);
    const double yddr = -0.5 * omega * omega * std::sin(phi);
    // P1 eq 6 with exact derivatives; the fit's finite differences differ by dt^2-order terms
    // (relative 1e-5 of the 0.5 * alpha_z * beta_z scale).
    const double expected =
        yddr / (omega * omega) - params.alpha_z * (params.beta_z * (0.2 - yr) - ydr / omega);
    EXPECT_NEAR(fit.targets(t, 0), expected, 1e-5 * 0.5 * params.alpha_z * params.beta_z) << t;
    periodic_learning_target(fit.dmp, Eigen::VectorXd::Constant(1, yr),
                             Eigen::VectorXd::Constant(1, ydr), Eigen::VectorXd::Constant(1, yddr),
                             target);
    EXPECT_NEAR(target[0], expected, 1e-12 * 0.5 * params.alpha_z * params.beta_z);
  }
}

TEST(DmpFit, BadInputNamesWhatCame) {
  try {
    differentiate_samples(Eigen::MatrixXd::Zero(3, 2), 1e-3, false, 0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "differentiate_samples: samples must be at least 4 x 1 (time steps x DOFs), got "
                 "3 x 2");
  }
  try {
    differentiate_samples(Eigen::MatrixXd::Zero(10, 1), -1.0, true, 0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "differentiate_samples: dt_s must be finite and > 0, got -1.000000");
  }
  try {
    differentiate_samples(Eigen::MatrixXd::Zero(10, 1), 1e-3, true, 5);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "differentiate_samples: smoothing window of 11 samples is longer than the 10 "
                 "samples");
  }
}

}  // namespace
}  // namespace tandem
