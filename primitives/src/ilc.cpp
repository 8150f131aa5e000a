#include "tandem/primitives/ilc.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "learning_checks.hpp"

namespace tandem {

namespace lc = learning_checks;

void IlcParams::validate() const {
  lc::require_at_least("ilc.samples", samples, 2);
  lc::require_range("ilc.q", q, 0.0, true, 1.0, false);
  lc::require_positive("ilc.learning_gain", learning_gain);
  lc::require_non_negative("ilc.feedback_gain", feedback_gain);
  lc::require_at_least("ilc.delay_samples", delay_samples, 0);
}

Ilc::Ilc(int dofs, const IlcParams& params) : params_(params) {
  params_.validate();
  lc::require_at_least("ilc.dofs", dofs, 1);
  feedforward_.setZero(params_.samples, dofs);
  command_sum_.setZero(params_.samples, dofs);
  error_sum_.setZero(params_.samples, dofs);
  counts_.setZero(params_.samples);
}

int Ilc::grid_index(double progress) const {
  // A non-finite progress (diverged run) maps to the start instead of an invalid index.
  const double s = std::isfinite(progress) ? std::clamp(progress, 0.0, 1.0) : 0.0;
  return static_cast<int>(std::lround(s * (params_.samples - 1)));
}

void Ilc::feedforward(double progress, Eigen::Ref<Eigen::VectorXd> out) const {
  assert(out.size() == dofs());
  const double x =
      (std::isfinite(progress) ? std::clamp(progress, 0.0, 1.0) : 0.0) * (params_.samples - 1);
  const int k = std::min(static_cast<int>(x), params_.samples - 2);
  const double t = x - k;
  out = (1.0 - t) * feedforward_.row(k).transpose() + t * feedforward_.row(k + 1).transpose();
}

void Ilc::step(double progress, const Eigen::Ref<const Eigen::VectorXd>& error,
               Eigen::Ref<Eigen::VectorXd> command) {
  assert(error.size() == dofs() && command.size() == dofs());
  feedforward(progress, command);
  command += params_.feedback_gain * error;
  const int k = grid_index(progress);
  command_sum_.row(k) += command.transpose();
  error_sum_.row(k) += error.transpose();
  ++counts_[k];
}

void Ilc::step(double progress, const Eigen::Ref<const Eigen::VectorXd>& error,
               const Eigen::Ref<const Eigen::VectorXd>& feedback,
               Eigen::Ref<Eigen::VectorXd> command) {
  assert(error.size() == dofs() && feedback.size() == dofs() && command.size() == dofs());
  feedforward(progress, command);
  command += feedback;
  const int k = grid_index(progress);
  command_sum_.row(k) += command.transpose();
  error_sum_.row(k) += error.transpose();
  ++counts_[k];
}

void Ilc::fill_unvisited(Eigen::MatrixXd& values) const {
  const int m = params_.samples;
  int previous = -1;
  for (int k = 0; k <= m; ++k) {
    if (k < m && counts_[k] == 0) continue;
    // Rows previous+1 .. k-1 are unvisited; interpolate (or hold at the ends).
    for (int j = previous + 1; j < k; ++j) {
      if (previous < 0) {
        values.row(j) = values.row(k);
      } else if (k == m) {
        values.row(j) = values.row(previous);
      } else {
        const double t = static_cast<double>(j - previous) / (k - previous);
        values.row(j) = (1.0 - t) * values.row(previous) + t * values.row(k);
      }
    }
    previous = k;
  }
}

void Ilc::finish_trial() {
  const int m = params_.samples;
  if (counts_.sum() == 0) return;
  for (int k = 0; k < m; ++k) {
    if (counts_[k] > 0) {
      command_sum_.row(k) /= counts_[k];
      error_sum_.row(k) /= counts_[k];
    }
  }
  fill_unvisited(command_sum_);
  fill_unvisited(error_sum_);
  for (int k = 0; k < m; ++k) {
    const int lead = std::min(k + params_.delay_samples, m - 1);
    feedforward_.row(k) =
        params_.q * (command_sum_.row(k) + params_.learning_gain * error_sum_.row(lead));
  }
  command_sum_.setZero();
  error_sum_.setZero();
  counts_.setZero();
  ++trials_;
}

void Ilc::reset() {
  feedforward_.setZero();
  command_sum_.setZero();
  error_sum_.setZero();
  counts_.setZero();
  trials_ = 0;
}

}  // namespace tandem
