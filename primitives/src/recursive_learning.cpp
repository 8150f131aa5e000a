#include "tandem/primitives/recursive_learning.hpp"

#include <cassert>

#include "learning_checks.hpp"

namespace tandem {

namespace lc = learning_checks;

void RecursiveLearningParams::validate() const {
  lc::require_range("recursive.q", q, 0.0, true, 1.0, false);
  lc::require_positive("recursive.learning_gain", learning_gain);
  lc::require_non_negative("recursive.feedback_gain", feedback_gain);
  lc::require_at_least("recursive.delay_samples", delay_samples, 0);
  lc::require_range("recursive.forgetting", forgetting, 0.0, true, 1.0, false);
  lc::require_positive("recursive.covariance_reset", covariance_reset);
}

namespace {
RlsParams to_rls(const RecursiveLearningParams& params) {
  params.validate();
  RlsParams out;
  out.forgetting = params.forgetting;
  out.initial_covariance = params.covariance_reset;
  return out;
}
int checked(const char* name, int value) {
  lc::require_at_least(name, value, 1);
  return value;
}
}  // namespace

RecursiveLearning::RecursiveLearning(int kernels, int dofs, const RecursiveLearningParams& params)
    : params_(params),
      rls_(checked("recursive.kernels", kernels), checked("recursive.dofs", dofs), to_rls(params)),
      features_(Eigen::MatrixXd::Zero(kernels, params.delay_samples + 1)),
      errors_(Eigen::MatrixXd::Zero(dofs, params.delay_samples + 1)),
      feedbacks_(Eigen::MatrixXd::Zero(dofs, params.delay_samples + 1)),
      sigma_(Eigen::VectorXd::Zero(dofs)),
      target_(Eigen::VectorXd::Zero(dofs)) {}

void RecursiveLearning::learn(int slot, const Eigen::Ref<const Eigen::VectorXd>& lead_error) {
  rls_.predict(features_.col(slot), sigma_);
  target_ = params_.q * (sigma_ + feedbacks_.col(slot) + params_.learning_gain * lead_error);
  rls_.update(features_.col(slot), target_);
}

void RecursiveLearning::step(const BasisActivation& activation,
                             const Eigen::Ref<const Eigen::VectorXd>& error,
                             Eigen::Ref<Eigen::VectorXd> command) {
  assert(error.size() == dofs() && command.size() == dofs());
  // The feedback C e(k), kept in command until it is recorded.
  command = params_.feedback_gain * error;
  step(activation, error, command, command);
}

void RecursiveLearning::step(const BasisActivation& activation,
                             const Eigen::Ref<const Eigen::VectorXd>& error,
                             const Eigen::Ref<const Eigen::VectorXd>& feedback,
                             Eigen::Ref<Eigen::VectorXd> command) {
  assert(activation.normalized.size() == kernels());
  assert(error.size() == dofs() && feedback.size() == dofs() && command.size() == dofs());
  const int ring = params_.delay_samples + 1;
  features_.col(next_slot_) = activation.normalized;
  errors_.col(next_slot_) = error;
  feedbacks_.col(next_slot_) = feedback;
  next_slot_ = next_slot_ + 1 == ring ? 0 : next_slot_ + 1;
  if (++pending_ == ring) {
    // The oldest sample, k - d, sits in the slot that will be written next.
    learn(next_slot_, error);
    --pending_;
  }
  rls_.predict(activation.normalized, sigma_);
  command = feedbacks_.col(next_slot_ == 0 ? ring - 1 : next_slot_ - 1) + sigma_;
}

void RecursiveLearning::feedforward(const BasisActivation& activation,
                                    Eigen::Ref<Eigen::VectorXd> out) const {
  rls_.predict(activation.normalized, out);
}

void RecursiveLearning::start_cycle() { rls_.reset_covariance(params_.covariance_reset); }

void RecursiveLearning::finish_trial() {
  const int ring = params_.delay_samples + 1;
  if (pending_ > 0) {
    const int newest = next_slot_ == 0 ? ring - 1 : next_slot_ - 1;
    // Oldest pending sample first.
    int slot = next_slot_ - pending_;
    if (slot < 0) slot += ring;
    for (; pending_ > 0; --pending_) {
      learn(slot, errors_.col(newest));
      slot = slot + 1 == ring ? 0 : slot + 1;
    }
  }
  next_slot_ = 0;
}

}  // namespace tandem
