#include "tandem/primitives/batch_lwr.hpp"

#include <string>

#include "tandem/core/input_error.hpp"

namespace tandem {

Eigen::MatrixXd batch_lwr(const Eigen::Ref<const Eigen::MatrixXd>& activations,
                          const Eigen::Ref<const Eigen::VectorXd>& regressor,
                          const Eigen::Ref<const Eigen::MatrixXd>& targets, double regularization) {
  const Eigen::Index samples = activations.rows();
  if (samples == 0) throw InputError("batch_lwr: activations must have at least one row, got 0");
  if (regressor.size() != samples) {
    throw InputError("batch_lwr: regressor must have " + std::to_string(samples) +
                     " entries (one per activation row), got " + std::to_string(regressor.size()));
  }
  if (targets.rows() != samples) {
    throw InputError("batch_lwr: targets must have " + std::to_string(samples) +
                     " rows (one per activation row), got " + std::to_string(targets.rows()));
  }
  if (!(regularization >= 0.0)) {
    throw InputError("batch_lwr: regularization must be >= 0, got " +
                     std::to_string(regularization));
  }
  // Numerator N x D = A^T diag(s) F, denominator N = A^T s^2.
  const Eigen::MatrixXd weighted = targets.array().colwise() * regressor.array();
  Eigen::MatrixXd weights = activations.transpose() * weighted;
  const Eigen::VectorXd denominator =
      (activations.transpose() * regressor.array().square().matrix()).array() + regularization;
  for (Eigen::Index i = 0; i < weights.rows(); ++i) {
    weights.row(i) /= denominator[i] > 0.0 ? denominator[i] : 1.0;
  }
  return weights;
}

}  // namespace tandem
