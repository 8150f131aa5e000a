#pragma once

#include "tandem/primitives/repetitive_control.hpp"

namespace tandem {

/// P2's repetitive control (eq 11-14) from a task's configuration, the same for every task that
/// learns with it: `Config` has rc_bins (T), rc_k (k_RC), rc_epsilon, rc_alpha0 (alpha_1 =
/// (1 - alpha_0) / 2) and rc_forgetting (the ILWR's lambda).
template <class Config>
RepetitiveControlParams repetitive_control_params(const Config& c) {
  RepetitiveControlParams p;
  p.samples_per_period = c.rc_bins;
  p.learning_gain = c.rc_k;
  p.epsilon = c.rc_epsilon;
  p.alpha0 = c.rc_alpha0;
  p.alpha1 = 0.5 * (1.0 - c.rc_alpha0);
  return p;
}

template <class Config>
PhaseFeedforwardParams phase_feedforward_params(const Config& c) {
  PhaseFeedforwardParams p;
  p.forgetting = c.rc_forgetting;
  return p;
}

}  // namespace tandem
