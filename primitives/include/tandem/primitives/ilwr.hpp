#pragma once

#include <Eigen/Core>

#include "tandem/primitives/simd_path.hpp"

namespace tandem {

/// Parameters of per-kernel incremental locally weighted regression (P1 eq 7-9).
struct IlwrParams {
  /// Forgetting factor lambda in (0, 1]; 1 keeps all data, smaller values weight recent samples.
  double forgetting = 1.0;
  /// Initial value of every P_i (the inverse of the weighted regressor energy), > 0.
  double initial_p = 1.0;
  /// Lower bound on P_i after each update, >= 0. Force adaptation (P1 eq 14) needs P_i > 0 to keep
  /// adapting.
  double p_floor = 0.0;

  /// Throws InputError naming the offending field.
  void validate() const;
};

/// Per-kernel incremental locally weighted regression with forgetting (P1 eq 7-9).
///
/// Every kernel i fits its own scalar weight w_i per DOF to the targets f_targ, weighted by the
/// kernel's activation psi_i:
///   P_i <- (P_i - P_i^2 r^2 / (lambda / psi_i + P_i r^2)) / lambda
///        = P_i / (lambda + P_i r^2 psi_i),   then P_i >= p_floor,
///   w_i <- w_i + psi_i P_i r (f_targ - w_i r).
/// P_i depends only on psi_i and r, so all DOFs driven by one phase share the vector P (N) and the
/// activations; the weights are N x D. With lambda = 1 and p_floor = 0 the result equals the batch
/// per-kernel weighted least-squares fit regularized by the prior 1 / initial_p.
class Ilwr {
 public:
  /// @param kernels number of kernels N (> 0); @param dofs number of DOFs D (> 0).
  Ilwr(int kernels, int dofs, IlwrParams params = {});

  /// One sample: @p activations are the N unnormalized kernel activations psi_i(phi) (>= 0),
  /// @p regressor is the amplitude gain r, @p targets the D learning targets f_targ. No allocation.
  /// Throws InputError if a size does not match.
  void update(const Eigen::Ref<const Eigen::VectorXd>& activations, double regressor,
              const Eigen::Ref<const Eigen::VectorXd>& targets);

  /// One sample with an externally given learning error instead of f_targ - w_i r (P1 eq 14 for
  /// Direct force adaptation, eq 17-18 for coaching): P_i follows eq 8 as in update() (forgetting,
  /// floor), then w_i <- w_i + psi_i P_i r e for every kernel i, with @p errors the D errors e (one
  /// per DOF, shared by all kernels). Where f_targ - w_i r is the same for every kernel (e.g. at
  /// w = 0), passing it as the error gives exactly update(). No allocation. Throws InputError if a
  /// size does not match.
  void update_with_error(const Eigen::Ref<const Eigen::VectorXd>& activations, double regressor,
                         const Eigen::Ref<const Eigen::VectorXd>& errors);

  /// Weights w, N x D (column d belongs to DOF d).
  const Eigen::MatrixXd& weights() const { return weights_; }
  Eigen::MatrixXd& weights() { return weights_; }
  /// P_i per kernel (shared by all DOFs), size N.
  const Eigen::VectorXd& p() const { return p_; }
  const IlwrParams& params() const { return params_; }
  int kernels() const { return static_cast<int>(p_.size()); }
  int dofs() const { return static_cast<int>(weights_.cols()); }

  /// Weights back to 0 and every P_i to initial_p.
  void reset();
  /// Every P_i to @p value (> 0), weights kept (e.g. to restart adaptation).
  void reset_p(double value);
  /// Instruction set of the updates (default_simd_path(); the bits are the same either way).
  SimdPath simd_path() const { return simd_path_; }
  /// Throws InputError if !simd_path_supported(path).
  void set_simd_path(SimdPath path);

 private:
  IlwrParams params_;
  Eigen::MatrixXd weights_;
  Eigen::VectorXd p_;
  Eigen::VectorXd gain_;  // psi_i P_i r of the current sample, shared by the DOFs
  SimdPath simd_path_ = default_simd_path();

  template <bool kGivenError>
  void run(const Eigen::Ref<const Eigen::VectorXd>& activations, double regressor,
           const Eigen::Ref<const Eigen::VectorXd>& values);
};

}  // namespace tandem
