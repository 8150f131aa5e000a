#include "tandem/robots/ik.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <string>

#include "tandem/core/input_error.hpp"
#include "tandem/robots/kinematics.hpp"

namespace tandem {

void weighted_damped_pseudo_inverse(const Eigen::Ref<const Eigen::MatrixXd>& J,
                                    const Eigen::Ref<const Eigen::VectorXd>& weights,
                                    double damping, const Eigen::Ref<const Eigen::VectorXd>& e,
                                    Eigen::Ref<Eigen::VectorXd> dq) {
  const Eigen::Index m = J.rows();
  const Eigen::Index n = J.cols();
  if (m > 6 || e.size() != m || weights.size() != n || dq.size() != n) {
    throw InputError("weighted_damped_pseudo_inverse: J is " + std::to_string(m) + " x " +
                     std::to_string(n) + " (at most 6 rows), e has size " +
                     std::to_string(e.size()) + ", weights " + std::to_string(weights.size()) +
                     ", dq " + std::to_string(dq.size()));
  }
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
  Small A = Small::Zero(m, m);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double w_inv = 1.0 / weights[k];  // 0 for a frozen dof
    if (w_inv == 0.0) {
      continue;
    }
    for (Eigen::Index i = 0; i < m; ++i) {
      for (Eigen::Index j = 0; j <= i; ++j) {
        A(i, j) += w_inv * J(i, k) * J(j, k);
      }
    }
  }
  A.diagonal().array() += damping * damping;
  const Eigen::LDLT<Small, Eigen::Lower> ldlt(A);
  const SmallVector y = ldlt.solve(e);
  for (Eigen::Index k = 0; k < n; ++k) {
    dq[k] = J.col(k).dot(y) / weights[k];
  }
}

void IkParams::validate(const KinematicChain& chain) const {
  auto fail = [](const std::string& what) { throw InputError("IkParams: " + what); };
  if (max_iterations <= 0) {
    fail("'max_iterations' must be > 0, got " + std::to_string(max_iterations));
  }
  if (!(position_tolerance_m > 0.0) || !(orientation_tolerance_rad > 0.0)) {
    fail("tolerances must be > 0, got " + std::to_string(position_tolerance_m) + " m and " +
         std::to_string(orientation_tolerance_rad) + " rad");
  }
  if (!(damping >= 0.0) || !(max_step > 0.0)) {
    fail("'damping' must be >= 0 and 'max_step' > 0, got " + std::to_string(damping) + " and " +
         std::to_string(max_step));
  }
  if (weights.size() != 0) {
    if (weights.size() != chain.num_dofs()) {
      fail("chain '" + chain.name + "' has " + std::to_string(chain.num_dofs()) + " dofs, got " +
           std::to_string(weights.size()) + " weights");
    }
    for (Eigen::Index k = 0; k < weights.size(); ++k) {
      if (!(weights[k] > 0.0)) {
        fail("weight " + std::to_string(k) + " must be > 0, got " + std::to_string(weights[k]));
      }
    }
  }
}

namespace {

struct PoseError {
  Vector6d e;
  double position_m = 0.0;
  double orientation_rad = 0.0;
};

PoseError pose_error(const RobotData& data, const KinematicChain& chain,
                     const Eigen::Isometry3d& X_BTarget) {
  const auto tip = static_cast<std::size_t>(chain.tip_link.value);
  PoseError out;
  out.e.head<3>() = X_BTarget.translation() - data.p_BL[tip];
  out.e.tail<3>() = rotation_error(data.R_BL[tip], X_BTarget.linear());
  out.position_m = out.e.head<3>().norm();
  out.orientation_rad = out.e.tail<3>().norm();
  return out;
}

}  // namespace

IkResult solve_ik(const RobotModel& model, RobotData& data, const KinematicChain& chain,
                  const Eigen::Isometry3d& X_BTarget, const IkParams& params,
                  Eigen::Ref<Eigen::VectorXd> q) {
  params.validate(chain);
  const int n = chain.num_dofs();
  const Eigen::VectorXd base_weights =
      params.weights.size() == 0 ? Eigen::VectorXd::Ones(n) : params.weights;
  Eigen::VectorXd weights(n);
  Eigen::VectorXd dq(n);
  Matrix6Xd J(6, n);
  const Eigen::VectorXd& lower = model.lower_limits();
  const Eigen::VectorXd& upper = model.upper_limits();
  for (int k = 0; k < n; ++k) {
    const int dof = chain.dofs[static_cast<std::size_t>(k)].value;
    q[dof] = std::clamp(q[dof], lower[dof], upper[dof]);
  }

  auto score = [&](const PoseError& err) {
    return err.position_m + (params.orientation ? err.orientation_rad : 0.0);
  };
  forward_kinematics(model, data, q, chain);
  PoseError err = pose_error(data, chain, X_BTarget);
  Eigen::VectorXd best_q = q;
  PoseError best = err;
  IkResult result;
  const Eigen::Index rows = params.orientation ? 6 : 3;
  for (int it = 0; it < params.max_iterations; ++it) {
    const bool done =
        err.position_m <= params.position_tolerance_m &&
        (!params.orientation || err.orientation_rad <= params.orientation_tolerance_rad);
    if (done) {
      result.status = IkStatus::kConverged;
      break;
    }
    result.iterations = it + 1;
    chain_jacobian(model, data, chain, J);
    weights = base_weights;
    // Freeze dofs at a limit whose step would leave the limits; re-solve without them.
    for (int pass = 0; pass <= n; ++pass) {
      weighted_damped_pseudo_inverse(J.topRows(rows), weights, params.damping, err.e.head(rows),
                                     dq);
      bool changed = false;
      for (int k = 0; k < n; ++k) {
        const int dof = chain.dofs[static_cast<std::size_t>(k)].value;
        const bool at_lower = q[dof] <= lower[dof] && dq[k] < 0.0;
        const bool at_upper = q[dof] >= upper[dof] && dq[k] > 0.0;
        if ((at_lower || at_upper) && std::isfinite(weights[k])) {
          weights[k] = std::numeric_limits<double>::infinity();
          changed = true;
        }
      }
      if (!changed) {
        break;
      }
    }
    const double largest = dq.cwiseAbs().maxCoeff();
    if (largest > params.max_step) {
      dq *= params.max_step / largest;
    }
    for (int k = 0; k < n; ++k) {
      const int dof = chain.dofs[static_cast<std::size_t>(k)].value;
      q[dof] = std::clamp(q[dof] + dq[k], lower[dof], upper[dof]);
    }
    forward_kinematics(model, data, q, chain);
    err = pose_error(data, chain, X_BTarget);
    if (score(err) < score(best)) {
      best = err;
      best_q = q;
    }
  }
  if (result.status != IkStatus::kConverged) {
    q = best_q;
    forward_kinematics(model, data, q, chain);
    err = best;
    const bool done =
        err.position_m <= params.position_tolerance_m &&
        (!params.orientation || err.orientation_rad <= params.orientation_tolerance_rad);
    result.status = done ? IkStatus::kConverged : IkStatus::kMaxIterations;
  }
  result.position_error_m = err.position_m;
  result.orientation_error_rad = err.orientation_rad;
  return result;
}

Eigen::VectorXd report_ik_weights(const RobotModel& model, const KinematicChain& chain) {
  Eigen::VectorXd weights(chain.num_dofs());
  for (int k = 0; k < chain.num_dofs(); ++k) {
    const std::string& name = model.dof(chain.dofs[static_cast<std::size_t>(k)]).joint_name;
    if (name.rfind("platform_", 0) == 0) {
      weights[k] = 100.0;
    } else if (name.rfind("hip_", 0) == 0) {
      weights[k] = 10.0;
    } else {
      weights[k] = 1.0;
    }
  }
  return weights;
}

}  // namespace tandem
