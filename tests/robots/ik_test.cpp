#include "tandem/robots/ik.hpp"

#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <random>

#include "tandem/core/input_error.hpp"
#include "tandem/robots/kinematics.hpp"

namespace tandem {
namespace {

const std::filesystem::path kSource = TANDEM_SOURCE_DIR;
constexpr std::uint64_t kSeed = 42;

Eigen::VectorXd random_chain_configuration(const RobotModel& model, const KinematicChain& chain,
                                           Eigen::VectorXd q, std::mt19937_64& rng, double shrink) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const DofIndex d : chain.dofs) {
    const int dof = d.value;
    const double lo = std::max(model.lower_limits()[dof], -1.0);
    const double hi = std::min(model.upper_limits()[dof], 1.0);
    const double mid = 0.5 * (lo + hi);
    q[dof] = mid + shrink * (lo - mid + (hi - lo) * unit(rng));
  }
  return q;
}

void expect_within_limits(const RobotModel& model, const Eigen::VectorXd& q) {
  for (int k = 0; k < model.num_dofs(); ++k) {
    EXPECT_GE(q[k], model.lower_limits()[k]) << model.dof(DofIndex(k)).joint_name;
    EXPECT_LE(q[k], model.upper_limits()[k]) << model.dof(DofIndex(k)).joint_name;
  }
}

TEST(WeightedDampedPseudoInverse, EqualsClosedForm) {
  std::mt19937_64 rng(kSeed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd J(6, 12);
  for (Eigen::Index i = 0; i < J.size(); ++i) {
    J(i) = normal(rng);
  }
  Eigen::VectorXd w(12);
  w << 100, 100, 100, 10, 10, 1, 1, 1, 1, 1, 1, 1;
  Vector6d e;
  for (int i = 0; i < 6; ++i) {
    e[i] = normal(rng);
  }
  const double lambda = 0.1;
  Eigen::VectorXd dq(12);
  weighted_damped_pseudo_inverse(J, w, lambda, e, dq);
  const Eigen::MatrixXd W_inv = w.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd A =
      J * W_inv * J.transpose() + lambda * lambda * Eigen::MatrixXd::Identity(6, 6);
  const Eigen::VectorXd expected = W_inv * J.transpose() * A.ldlt().solve(e);
  // Same algebra, different summation order: agreement to rounding (condition of A ~ 1e2).
  EXPECT_LT((dq - expected).cwiseAbs().maxCoeff(), 1e-12);
  // It minimises |J dq - e|^2 + lambda^2 dq^T W dq: the gradient vanishes.
  const Eigen::VectorXd gradient =
      J.transpose() * (J * dq - e) + lambda * lambda * w.asDiagonal() * dq;
  EXPECT_LT(gradient.cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Ik, LwrReachesRandomReachableTargetsWithinOneMillimetre) {
  const RobotModel model = load_robot_model(kSource / "robots/lwr/lwr.urdf");
  RobotData data(model);
  const KinematicChain& chain = model.chain("arm");
  std::mt19937_64 rng(kSeed);
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  IkParams params;
  int converged = 0;
  const int trials = 40;
  for (int trial = 0; trial < trials; ++trial) {
    // Targets are poses of configurations inside the limits, so they are in the workspace.
    const Eigen::VectorXd q_goal =
        random_chain_configuration(model, chain, Eigen::VectorXd::Zero(7), rng, 1.0);
    forward_kinematics(model, data, q_goal);
    const Eigen::Isometry3d X_BTarget = link_pose(data, chain.tip_link);
    Eigen::VectorXd q =
        random_chain_configuration(model, chain, Eigen::VectorXd::Zero(7), rng, 1.0);
    const IkResult result = solve_ik(model, data, chain, X_BTarget, params, q);
    expect_within_limits(model, q);
    forward_kinematics(model, data, q);
    const double error_m =
        (link_pose(data, chain.tip_link).translation() - X_BTarget.translation()).norm();
    if (result.status == IkStatus::kConverged) {
      ++converged;
      EXPECT_LT(error_m, 1e-3);
    }
  }
  // Local IK from a random start can end in a limit-bound local minimum; almost all must not.
  EXPECT_GE(converged, trials * 9 / 10);
}

TEST(Ik, Armar13DofReportWeightsReachGraspsAndMoveThePlatformLeast) {
  const RobotModel model = load_robot_model(kSource / "robots/armar3/armar3.urdf");
  RobotData data(model);
  const KinematicChain& chain = model.chain("right_arm_chair");
  std::mt19937_64 rng(kSeed + 1);
  SCOPED_TRACE("seed " + std::to_string(kSeed + 1));
  IkParams weighted;
  weighted.weights = report_ik_weights(model, chain);
  ASSERT_EQ(weighted.weights.size(), 12);
  Eigen::VectorXd expected_weights(12);
  expected_weights << 100, 100, 100, 10, 10, 1, 1, 1, 1, 1, 1, 1;
  EXPECT_EQ(weighted.weights, expected_weights);
  const IkParams unweighted;
  const Eigen::VectorXd q0 = model.neutral_configuration();
  double platform_motion_weighted = 0.0;
  double platform_motion_unweighted = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q_goal = random_chain_configuration(model, chain, q0, rng, 0.6);
    forward_kinematics(model, data, q_goal);
    const Eigen::Isometry3d X_BTarget = link_pose(data, chain.tip_link);
    for (const IkParams* p : std::array<const IkParams*, 2>{&weighted, &unweighted}) {
      Eigen::VectorXd q = q0;
      const IkResult result = solve_ik(model, data, chain, X_BTarget, *p, q);
      EXPECT_EQ(result.status, IkStatus::kConverged) << "trial " << trial;
      EXPECT_LT(result.position_error_m, 1e-3);
      expect_within_limits(model, q);
      EXPECT_EQ(q[model.dof_index("hip_roll").value],
                q0[model.dof_index("hip_roll").value]);  // locked
      EXPECT_EQ(q.segment(model.dof_index("left_shoulder1").value, 7),
                q0.segment(model.dof_index("left_shoulder1").value, 7));  // off the chain
      const double platform = (q.head<2>() - q0.head<2>()).norm();
      (p == &weighted ? platform_motion_weighted : platform_motion_unweighted) += platform;
    }
  }
  // W = diag(100 I3, ...) penalises platform motion: the weighted solutions move the base less.
  EXPECT_LT(platform_motion_weighted, 0.5 * platform_motion_unweighted);
}

TEST(Ik, TargetOutsideWorkspaceStopsAtTheBestIterateInsideLimits) {
  const RobotModel model = load_robot_model(kSource / "robots/lwr/lwr.urdf");
  RobotData data(model);
  const KinematicChain& chain = model.chain("arm");
  Eigen::Isometry3d X_BTarget = Eigen::Isometry3d::Identity();
  X_BTarget.translation() = Eigen::Vector3d(2.0, 0.0, 0.5);  // reach is about 1.2 m
  IkParams params;
  params.orientation = false;
  params.max_iterations = 200;
  Eigen::VectorXd q = Eigen::VectorXd::Constant(7, 0.3);
  const IkResult result = solve_ik(model, data, chain, X_BTarget, params, q);
  EXPECT_EQ(result.status, IkStatus::kMaxIterations);
  expect_within_limits(model, q);
  // Fully stretched towards the target: remaining distance = 2.06 - reach from joint 2.
  const double reach = 0.4 + 0.39 + 0.078 + 0.01;
  const double distance_from_shoulder =
      (X_BTarget.translation() - Eigen::Vector3d(0, 0, 0.3105)).norm();
  EXPECT_NEAR(result.position_error_m, distance_from_shoulder - reach, 1e-3);
}

TEST(Ik, ParameterErrors) {
  const RobotModel model = load_robot_model(kSource / "robots/lwr/lwr.urdf");
  IkParams params;
  params.weights = Eigen::VectorXd::Ones(3);
  try {
    params.validate(model.chain("arm"));
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "IkParams: chain 'arm' has 7 dofs, got 3 weights");
  }
}

}  // namespace
}  // namespace tandem
