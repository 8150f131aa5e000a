#include "tandem/primitives/force_adaptation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "input_error_message.hpp"
#include "malloc_counter.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kOmega = kPi;  // 2 s wiping period
constexpr double kDt = 0.001;
constexpr int kTicks = 2000;  // one period

using test::message_of;

// Wiping DMP with two DOFs: x = 0.1 sin(phi) (m), z = 0 (m, up).
PeriodicDmpFit wiping_dmp() {
  Eigen::MatrixXd samples(kTicks, 2);
  for (int i = 0; i < kTicks; ++i) {
    samples(i, 0) = 0.1 * std::sin(kOmega * i * kDt);
    samples(i, 1) = 0.0;
  }
  return fit_periodic_dmp(PeriodicDmpParams{}, samples, kDt, kOmega);
}

TEST(ForceAdaptation, MethodNamesRoundTripAndBadNamesAreNamed) {
  for (const ForceAdaptationMethod m :
       {ForceAdaptationMethod::kVelocityResolved, ForceAdaptationMethod::kDirect,
        ForceAdaptationMethod::kDiff}) {
    EXPECT_EQ(parse_force_adaptation_method(force_adaptation_method_name(m), "x"), m);
  }
  EXPECT_EQ(message_of([] { parse_force_adaptation_method("admittance", "wipe.toml:3:10"); }),
            "wipe.toml:3:10: expected a force adaptation method (velocity_resolved, direct, diff), "
            "got 'admittance'");
}

TEST(ForceAdaptation, InvalidParametersAreRejectedWithTheirMessage) {
  ForceAdaptationParams params;
  params.pressing_sign = 0.5;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "force_adaptation.pressing_sign must be +1 or -1, got 0.5");
  params = {};
  params.p_floor = 0.0;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "force_adaptation.p_floor (direct) must be > 0 and finite, got 0");
  params.method = ForceAdaptationMethod::kVelocityResolved;
  EXPECT_NO_THROW(params.validate());
  params = {};
  params.diff_gain_m_per_n = -1e-3;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "force_adaptation.diff_gain_m_per_n must be > 0 and finite, got -0.001");
  params = {};
  params.forgetting = 1.5;
  EXPECT_EQ(message_of([&] { params.validate(); }),
            "force_adaptation.forgetting must be in (0, 1], got 1.5");
  params = {};
  params.dof = 2;
  const PeriodicDmpFit fit = wiping_dmp();
  EXPECT_EQ(message_of([&] { ForceAdaptation(fit.dmp, params); }),
            "force_adaptation.dof must be < the DMP's DOFs (2), got 2");
}

// Direct (eq 14 in eq 7): from the DMP's weights w and P_i = 1, one step gives
// P_i' = max((P_i - P_i^2 r^2 / (lambda / psi_i + P_i r^2)) / lambda, floor) and
// w_i' = w_i + psi_i P_i' r e with e = s k_l (F0 - F); the other DOF is untouched.
TEST(ForceAdaptation, DirectStepIsEquation7WithTheForceError) {
  PeriodicDmpFit fit = wiping_dmp();
  PeriodicDmp& dmp = fit.dmp;
  const Eigen::MatrixXd before = dmp.weights();
  ForceAdaptationParams params;
  params.dof = 1;
  params.pressing_sign = -1.0;
  params.direct_gain_per_n = 0.5;
  params.forgetting = 0.99;
  params.p_floor = 0.2;
  ForceAdaptation adaptation(dmp, params);
  BasisActivation activation(dmp.kernels());
  dmp.basis().evaluate(0.4, activation);
  fit.initial_state.phase_rad = 0.4;
  adaptation.step(dmp, fit.initial_state, activation, 5.0, 3.0, kDt);
  const double e = -1.0 * 0.5 * (5.0 - 3.0);
  EXPECT_DOUBLE_EQ(adaptation.last_error(), e);
  for (int i = 0; i < dmp.kernels(); ++i) {
    const double psi = activation.psi[i];
    const double p = std::max((1.0 - 1.0 / (0.99 / psi + 1.0)) / 0.99, 0.2);
    // A few roundings of O(1) numbers on weights of size up to ~50.
    EXPECT_NEAR(dmp.weights()(i, 1), before(i, 1) + psi * p * e, 1e-12) << i;
    EXPECT_EQ(dmp.weights()(i, 0), before(i, 0));
  }
  // eq 15: d(F) = s k_fb (F0 - F).
  params.feedback_gain = 2.0;
  const ForceAdaptation with_feedback(dmp, params);
  EXPECT_DOUBLE_EQ(with_feedback.acceleration_feedback(5.0, 3.0), -4.0);
}

struct WipeResult {
  double rms_force_error_n = 0.0;  // last period
  double hysteresis_n = 0.0;       // mean force moving +x minus mean force moving -x
  double first_rms_force_error_n = 0.0;
};

// P1 IV, Fig 4: wiping along x on a surface tilted by `slope_deg` about y, simulated as an elastic
// environment F = k_env max(z_s(x) - z, 0) with k_env = 500 N/m and z_s = 0.005 + tan(slope) x
// (the robot starts in contact with 2.5 N); F0 = 5 N, pressing down (s = -1); perfect tracking.
WipeResult wipe(const ForceAdaptationParams& adaptation_params, double slope_deg, int periods,
                double f0_amplitude_n = 0.0) {
  PeriodicDmpFit fit = wiping_dmp();
  PeriodicDmp& dmp = fit.dmp;
  PeriodicDmpState state = fit.initial_state;
  PeriodicDmpWorkspace ws = dmp.make_workspace();
  ForceAdaptationParams params = adaptation_params;
  params.dof = 1;
  params.pressing_sign = -1.0;
  ForceAdaptation adaptation(dmp, params);
  BasisActivation activation(dmp.kernels());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(2);
  const double k_env = 500.0, f0 = 5.0, slope = std::tan(slope_deg * kPi / 180.0);
  WipeResult result;
  for (int p = 0; p < periods; ++p) {
    double sum = 0.0, up = 0.0, down = 0.0;
    int n_up = 0, n_down = 0;
    for (int i = 0; i < kTicks; ++i) {
      const double surface = 0.005 + slope * state.y[0];
      const double force = k_env * std::max(surface - state.y[1], 0.0);
      const double desired = f0 + f0_amplitude_n * std::sin(state.phase_rad);
      dmp.basis().evaluate(state.phase_rad, activation);
      adaptation.step(dmp, state, activation, desired, force, kDt);
      sum += (force - desired) * (force - desired);
      if (state.z[0] > 0.0) {
        up += force;
        ++n_up;
      } else {
        down += force;
        ++n_down;
      }
      dmp.step(state, kDt, ws, activation, zero, zero);
    }
    result.rms_force_error_n = std::sqrt(sum / kTicks);
    if (p == 0) result.first_rms_force_error_n = result.rms_force_error_n;
    result.hysteresis_n = up / n_up - down / n_down;
  }
  return result;
}

ForceAdaptationParams velocity_resolved() {
  ForceAdaptationParams params;
  params.method = ForceAdaptationMethod::kVelocityResolved;
  params.force_gain_m_per_n_s = 0.05;  // reference bandwidth k_p k_env = 25 rad/s
  params.forgetting = 0.995;
  params.p_floor = 0.0;
  return params;
}

ForceAdaptationParams direct() {
  ForceAdaptationParams params;
  params.method = ForceAdaptationMethod::kDirect;
  params.direct_gain_per_n = 1.0;
  params.p_floor = 0.1;
  return params;
}

ForceAdaptationParams diff() {
  ForceAdaptationParams params;
  params.method = ForceAdaptationMethod::kDiff;
  params.diff_gain_m_per_n = 1e-3;  // half of 1 / k_env
  params.p_floor = 0.1;
  return params;
}

// P1 III: on a flat surface the velocity-resolved reference is exact once the force is right.
TEST(ForceAdaptation, VelocityResolvedConvergesOnAFlatSurface) {
  const WipeResult flat = wipe(velocity_resolved(), 0.0, 10);
  EXPECT_GT(flat.first_rms_force_error_n, 0.1);  // starts 2.5 N short; measured 0.26 N RMS
  // Measured ~1e-14 N: only round-off is left.
  EXPECT_LT(flat.rms_force_error_n, 1e-6);
}

// P1 IV, Fig 4: on a tilted surface Diff ends with a smaller force error than Direct, and both
// far below the velocity-resolved approach, which lags behind the slope: its force is higher
// moving up the slope than moving down (hysteresis). Measured after 10 periods: RMS 0.78 N
// (velocity-resolved), 6.7e-3 N (Direct), 9.7e-5 N (Diff); hysteresis 1.4 N, 7e-3 N, ~1e-6 N.
TEST(ForceAdaptation, DiffBeatsDirectBeatsVelocityResolvedOnATiltedSurface) {
  const WipeResult vr = wipe(velocity_resolved(), 10.0, 10);
  const WipeResult dir = wipe(direct(), 10.0, 10);
  const WipeResult dif = wipe(diff(), 10.0, 10);
  EXPECT_LT(dif.rms_force_error_n, 0.2 * dir.rms_force_error_n);
  EXPECT_LT(dir.rms_force_error_n, 0.05 * vr.rms_force_error_n);
  EXPECT_GT(vr.hysteresis_n, 0.5);
  EXPECT_GT(vr.hysteresis_n, 20.0 * std::abs(dir.hysteresis_n));
  EXPECT_GT(vr.hysteresis_n, 20.0 * std::abs(dif.hysteresis_n));
  // Diff converges faster: after three periods it is already below Direct.
  EXPECT_LT(wipe(diff(), 10.0, 3).rms_force_error_n, wipe(direct(), 10.0, 3).rms_force_error_n);
}

// eq 13 after one tick: y_ref = y0 + s (k_p (F0 - F) dt + k_d (F0 - F)).
TEST(ForceAdaptation, VelocityResolvedPdReferenceFollowsEquation13) {
  PeriodicDmpFit fit = wiping_dmp();
  ForceAdaptationParams params = velocity_resolved();
  params.dof = 1;
  params.pressing_sign = -1.0;
  params.derivative_gain_m_per_n = 2e-4;
  ForceAdaptation adaptation(fit.dmp, params);
  BasisActivation activation(fit.dmp.kernels());
  fit.dmp.basis().evaluate(fit.initial_state.phase_rad, activation);
  const double y0 = fit.initial_state.y[1];
  adaptation.step(fit.dmp, fit.initial_state, activation, 5.0, 2.0, kDt);
  EXPECT_NEAR(adaptation.reference(), y0 - (0.05 * 3.0 * kDt + 2e-4 * 3.0), 1e-15);
  adaptation.step(fit.dmp, fit.initial_state, activation, 5.0, 4.0, kDt);
  EXPECT_NEAR(adaptation.reference(), y0 - (0.05 * (3.0 + 1.0) * kDt + 2e-4 * 1.0), 1e-15);
}

// P1 Fig 5: Direct adaptation without feedback makes the robot press with a sinusoidal force
// F0 = 5 + 2 sin(phi) N on a flat surface.
TEST(ForceAdaptation, DirectFollowsASinusoidalReferenceForce) {
  const WipeResult result = wipe(direct(), 0.0, 10, 2.0);
  EXPECT_GT(result.first_rms_force_error_n, 0.5);
  // Measured 0.014 N RMS (0.7 % of the 2 N amplitude) after 10 periods.
  EXPECT_LT(result.rms_force_error_n, 0.02 * 2.0) << result.rms_force_error_n;
}

TEST(ForceAdaptation, StepDoesNotAllocate) {
  for (const ForceAdaptationParams& params : {velocity_resolved(), direct(), diff()}) {
    PeriodicDmpFit fit = wiping_dmp();
    ForceAdaptationParams p = params;
    p.dof = 1;
    ForceAdaptation adaptation(fit.dmp, p);
    BasisActivation activation(fit.dmp.kernels());
    const long mallocs = test::count_mallocs([&] {
      for (int k = 0; k < 100; ++k) {
        fit.dmp.basis().evaluate(0.01 * k, activation);
        adaptation.step(fit.dmp, fit.initial_state, activation, 5.0, 4.0 + 0.01 * k, kDt);
      }
    });
    EXPECT_EQ(mallocs, 0) << force_adaptation_method_name(params.method);
  }
}

}  // namespace
}  // namespace tandem
