#include "tandem/robots/kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

const std::filesystem::path kSource = TANDEM_SOURCE_DIR;
constexpr std::uint64_t kSeed = 20251213;

Eigen::VectorXd random_configuration(const RobotModel& model, std::mt19937_64& rng) {
  Eigen::VectorXd q(model.num_dofs());
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < model.num_dofs(); ++k) {
    const double lo = std::max(model.lower_limits()[k], -3.0);
    const double hi = std::min(model.upper_limits()[k], 3.0);
    q[k] = lo + (hi - lo) * unit(rng);
  }
  return q;
}

// Standard DH product for the LWR: an independent route to the flange pose.
Eigen::Isometry3d lwr_dh_flange(const Eigen::VectorXd& q) {
  const double d[] = {0.3105, 0.0, 0.4, 0.0, 0.39, 0.0, 0.078};
  const double alpha[] = {std::numbers::pi / 2,
                          -std::numbers::pi / 2,
                          -std::numbers::pi / 2,
                          std::numbers::pi / 2,
                          std::numbers::pi / 2,
                          -std::numbers::pi / 2,
                          0.0};
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 7; ++i) {
    X = X * Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()) *
        Eigen::Translation3d(0.0, 0.0, d[i]) *
        Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX());
  }
  return X;
}

TEST(Kinematics, LwrMatchesItsDhTable) {
  const RobotModel model = load_robot_model(kSource / "robots/lwr/lwr.urdf");
  RobotData data(model);
  std::mt19937_64 rng(kSeed);
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  const LinkIndex flange = model.link_index("lwr_flange");
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = random_configuration(model, rng);
    forward_kinematics(model, data, q);
    const Eigen::Isometry3d expected = lwr_dh_flange(q);
    // Two products of 7-21 rotations in double precision: agreement to ~1e-15 m; 1e-12 leaves
    // room for rounding differences, far below any modelling error (a 1e-6 m offset).
    EXPECT_LT((link_pose(data, flange).matrix() - expected.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  }
  // Stretched upright at q = 0: TCP on the z axis at the sum of the d's plus the 10 mm pad.
  forward_kinematics(model, data, Eigen::VectorXd::Zero(7));
  EXPECT_TRUE(link_pose(data, model.link_index("lwr_tcp"))
                  .translation()
                  .isApprox(Eigen::Vector3d(0.0, 0.0, 0.3105 + 0.4 + 0.39 + 0.078 + 0.01), 1e-14));
}

TEST(Kinematics, Armar3ArmMirrorsAndHangsDown) {
  const RobotModel model = load_robot_model(kSource / "robots/armar3/armar3.urdf");
  RobotData data(model);
  forward_kinematics(model, data, Eigen::VectorXd::Zero(model.num_dofs()));
  const Eigen::Vector3d right = link_pose(data, model.link_index("right_tcp")).translation();
  const Eigen::Vector3d left = link_pose(data, model.link_index("left_tcp")).translation();
  // Hip at 890 mm, shoulders 485 mm above it, arm 310 + 7.5 + 240 mm, TCP 130 mm below the hand.
  const Eigen::Vector3d expected(0.158 - 0.035, -0.232 - 0.020,
                                 0.89 + 0.485 - 0.31 - 0.0075 - 0.24 - 0.13);
  EXPECT_TRUE(right.isApprox(expected, 1e-12)) << right.transpose();
  EXPECT_TRUE(left.isApprox(Eigen::Vector3d(expected.x(), -expected.y(), expected.z()), 1e-12));

  // Mirror symmetry for mirrored joint values: the y axis and the y/z-axis joints flip sign.
  std::mt19937_64 rng(kSeed);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.num_dofs());
  std::uniform_real_distribution<double> unit(-0.5, 0.5);
  for (const char* j :
       {"shoulder1", "shoulder2", "upperarm", "elbow", "underarm", "wrist1", "wrist2"}) {
    const double v = unit(rng);
    q[model.dof_index(std::string("right_") + j).value] = v;
    q[model.dof_index(std::string("left_") + j).value] = v;
  }
  forward_kinematics(model, data, q);
  const Eigen::Vector3d r = link_pose(data, model.link_index("right_tcp")).translation();
  const Eigen::Vector3d l = link_pose(data, model.link_index("left_tcp")).translation();
  EXPECT_TRUE(r.isApprox(Eigen::Vector3d(l.x(), -l.y(), l.z()), 1e-12));
}

TEST(Kinematics, ChainForwardKinematicsEqualsFull) {
  const RobotModel model = load_robot_model(kSource / "robots/armar3/armar3.urdf");
  RobotData full(model);
  RobotData part(model);
  std::mt19937_64 rng(kSeed);
  const KinematicChain& chain = model.chain("right_arm_chair");
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_configuration(model, rng);
    forward_kinematics(model, full, q);
    forward_kinematics(model, part, q, chain);
    for (const LinkIndex l : chain.path_links) {
      // Same operations in the same order: bit-identical.
      EXPECT_EQ(link_pose(full, l).matrix(), link_pose(part, l).matrix());
    }
  }
}

// Central differences of the tip pose: position derivative and the rotation vector of
// R(q + h e_k) R(q - h e_k)^T / 2h. Truncation error O(h^2) ~ 1e-10 for h = 1e-5 and unit-scale
// second derivatives; rounding error ~ eps / h ~ 1e-11; tolerance 1e-7 covers both with margin.
void expect_jacobian_matches_differences(const RobotModel& model, const KinematicChain& chain,
                                         std::uint64_t seed) {
  RobotData data(model);
  std::mt19937_64 rng(seed);
  SCOPED_TRACE("chain " + chain.name + ", seed " + std::to_string(seed));
  Matrix6Xd J(6, chain.num_dofs());
  Eigen::MatrixXd J_full(6, model.num_dofs());
  const double h = 1e-5;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_configuration(model, rng);
    forward_kinematics(model, data, q);
    chain_jacobian(model, data, chain, J);
    frame_jacobian(model, data, chain.tip_link, J_full);
    for (int k = 0; k < chain.num_dofs(); ++k) {
      const int dof = chain.dofs[static_cast<std::size_t>(k)].value;
      EXPECT_EQ(J.col(k), J_full.col(dof));
      Eigen::VectorXd qp = q;
      Eigen::VectorXd qm = q;
      qp[dof] += h;
      qm[dof] -= h;
      forward_kinematics(model, data, qp, chain);
      const Eigen::Isometry3d X_p = link_pose(data, chain.tip_link);
      forward_kinematics(model, data, qm, chain);
      const Eigen::Isometry3d X_m = link_pose(data, chain.tip_link);
      Vector6d numeric;
      numeric.head<3>() = (X_p.translation() - X_m.translation()) / (2 * h);
      numeric.tail<3>() = rotation_error(X_m.linear(), X_p.linear()) / (2 * h);
      EXPECT_LT((J.col(k) - numeric).cwiseAbs().maxCoeff(), 1e-7) << "dof " << dof;
    }
  }
}

TEST(Kinematics, JacobiansEqualFiniteDifferences) {
  const RobotModel armar = load_robot_model(kSource / "robots/armar3/armar3.urdf");
  expect_jacobian_matches_differences(armar, armar.chain("right_arm_chair"), kSeed);
  expect_jacobian_matches_differences(armar, armar.chain("left_arm_chair"), kSeed + 1);
  expect_jacobian_matches_differences(armar, armar.chain("left_torso_arm"), kSeed + 2);
  const RobotModel lwr = load_robot_model(kSource / "robots/lwr/lwr.urdf");
  expect_jacobian_matches_differences(lwr, lwr.chain("arm"), kSeed + 3);
}

// A base pose with every axis of W mixed: rotated about z, then about x, and translated.
Eigen::Isometry3d tilted_base_pose() {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = (Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitX()))
                      .matrix();
  X_WB.translation() = Eigen::Vector3d(1.5, -0.7, 0.3);
  return X_WB;
}

// The world-frame entry points against central differences of the TCP pose in W (same step and
// tolerance argument as above). right_arm starts at the torso: its tip twist must include the
// platform and hip dofs below the chain root, which its Jacobian leaves out.
TEST(Kinematics, WorldFrameJacobianAndTwistEqualFiniteDifferences) {
  const RobotModel model = load_robot_model(kSource / "robots/armar3/armar3.urdf");
  const KinematicChain& chain = model.chain("right_arm");
  RobotData data(model);
  std::mt19937_64 rng(kSeed + 5);
  SCOPED_TRACE("seed " + std::to_string(kSeed + 5));
  const Eigen::Isometry3d X_WB = tilted_base_pose();
  const double h = 1e-5;
  Matrix6Xd J_W(6, chain.num_dofs());
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random_configuration(model, rng);
    Eigen::VectorXd qdot(model.num_dofs());
    for (int k = 0; k < model.num_dofs(); ++k) {
      qdot[k] = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
    }
    forward_kinematics(model, data, q);
    chain_jacobian_W(model, data, chain, X_WB, J_W);
    const Vector6d V_W = tip_twist_W(model, data, chain, X_WB, qdot);
    // Twist by differencing along qdot: X(q + h qdot) against X(q - h qdot).
    forward_kinematics(model, data, q + h * qdot, chain);
    const Eigen::Isometry3d X_p = tip_pose_W(data, chain, X_WB);
    forward_kinematics(model, data, q - h * qdot, chain);
    const Eigen::Isometry3d X_m = tip_pose_W(data, chain, X_WB);
    Vector6d V_numeric;
    V_numeric.head<3>() = (X_p.translation() - X_m.translation()) / (2 * h);
    V_numeric.tail<3>() = rotation_error(X_m.linear(), X_p.linear()) / (2 * h);
    EXPECT_LT((V_W - V_numeric).cwiseAbs().maxCoeff(), 1e-7) << V_W.transpose();
    // The chain dofs alone do not make the whole twist (the hip moves the torso).
    Eigen::VectorXd qdot_chain = Eigen::VectorXd::Zero(chain.num_dofs());
    for (int k = 0; k < chain.num_dofs(); ++k) {
      qdot_chain[k] = qdot[chain.dofs[static_cast<std::size_t>(k)].value];
    }
    EXPECT_GT((J_W * qdot_chain - V_W).norm(), 1e-3);
    for (int k = 0; k < chain.num_dofs(); ++k) {
      const int dof = chain.dofs[static_cast<std::size_t>(k)].value;
      Eigen::VectorXd qp = q;
      Eigen::VectorXd qm = q;
      qp[dof] += h;
      qm[dof] -= h;
      forward_kinematics(model, data, qp, chain);
      const Eigen::Isometry3d Xp = tip_pose_W(data, chain, X_WB);
      forward_kinematics(model, data, qm, chain);
      const Eigen::Isometry3d Xm = tip_pose_W(data, chain, X_WB);
      Vector6d numeric;
      numeric.head<3>() = (Xp.translation() - Xm.translation()) / (2 * h);
      numeric.tail<3>() = rotation_error(Xm.linear(), Xp.linear()) / (2 * h);
      EXPECT_LT((J_W.col(k) - numeric).cwiseAbs().maxCoeff(), 1e-7) << "dof " << dof;
    }
  }
}

TEST(Kinematics, FrameJacobianZeroOffPath) {
  const RobotModel model = load_robot_model(kSource / "robots/armar3/armar3.urdf");
  RobotData data(model);
  std::mt19937_64 rng(kSeed);
  forward_kinematics(model, data, random_configuration(model, rng));
  Eigen::MatrixXd J(6, model.num_dofs());
  frame_jacobian(model, data, model.link_index("right_tcp"), J);
  for (int k = 0; k < model.num_dofs(); ++k) {
    if (model.dof(DofIndex(k)).joint_name.rfind("left_", 0) == 0) {
      EXPECT_TRUE(J.col(k).isZero(0.0));
    }
  }
  EXPECT_FALSE(J.col(model.dof_index("hip_roll").value).isZero(0.0));
}

TEST(Kinematics, SizeErrors) {
  const RobotModel model = load_robot_model(kSource / "robots/lwr/lwr.urdf");
  RobotData data(model);
  try {
    forward_kinematics(model, data, Eigen::VectorXd::Zero(6));
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "forward_kinematics: robot 'lwr' has 7 dofs, got a configuration of size 6");
  }
  Eigen::MatrixXd J(6, 6);
  try {
    chain_jacobian(model, data, model.chain("arm"), J);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "chain_jacobian: chain 'arm' needs a 6 x 7 matrix, got 6 x 6");
  }
}

}  // namespace
}  // namespace tandem
