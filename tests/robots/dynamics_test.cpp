// Inverse dynamics (recursive Newton-Euler) against closed forms and against Bullet, and the
// joint-torque residual that senses external forces from the motors' torques and the motion.
#include "tandem/robots/dynamics.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "tandem/engine/world.hpp"
#include "tandem/robots/gravity.hpp"
#include "tandem/robots/kinematics.hpp"

namespace tandem {
namespace {

const std::filesystem::path kSource = TANDEM_SOURCE_DIR;
constexpr std::uint64_t kSeed = 2718;

Eigen::VectorXd random_within_limits(const RobotModel& model, std::mt19937_64& rng, double margin) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd q(model.num_dofs());
  for (int k = 0; k < model.num_dofs(); ++k) {
    const double lo = std::max(model.lower_limits()[k], -3.0) + margin;
    const double hi = std::min(model.upper_limits()[k], 3.0) - margin;
    q[k] = lo + (hi - lo) * unit(rng);
  }
  return q;
}

Eigen::Isometry3d tilted_base() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()))
                   .matrix();
  X.translation() = Eigen::Vector3d(0.3, -0.5, 0.2);
  return X;
}

// At rest (qd = qdd = 0) inverse dynamics is the gravity term, for the LWR and ARMAR-III (27
// dofs, a tree) at random configurations: the same sums in another order, to 1e-9 N m.
TEST(Dynamics, AtRestItIsTheGravityTerm) {
  std::mt19937_64 rng(kSeed);
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  for (const char* urdf : {"robots/lwr/lwr.urdf", "robots/armar3/armar3.urdf"}) {
    const RobotModel model(load_urdf(kSource / urdf));
    RobotData data(model);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.num_dofs());
    Eigen::VectorXd tau(model.num_dofs());
    Eigen::VectorXd tau_g(model.num_dofs());
    const Eigen::Vector3d g_W(0.0, 0.0, -9.81);
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd q = random_within_limits(model, rng, 0.0);
      inverse_dynamics(model, data, tilted_base(), g_W, q, zero, zero, tau);
      forward_kinematics(model, data, q);
      gravity_torques(model, data, tilted_base(), g_W, tau_g);
      EXPECT_LT((tau - tau_g).cwiseAbs().maxCoeff(), 1e-9) << urdf;
    }
  }
}

// Without gravity and at qd = 0, inverse dynamics of the unit accelerations gives the columns of
// the joint-space inertia M(q): symmetric (to rounding, 1e-12 kg m^2) and positive definite.
TEST(Dynamics, TheInertiaMatrixIsSymmetricPositiveDefinite) {
  std::mt19937_64 rng(kSeed);
  const RobotModel model(load_urdf(kSource / "robots/armar3/armar3.urdf"));
  RobotData data(model);
  const int n = model.num_dofs();
  const Eigen::VectorXd q = random_within_limits(model, rng, 0.0);
  Eigen::MatrixXd M(n, n);
  Eigen::VectorXd column(n);
  for (int j = 0; j < n; ++j) {
    inverse_dynamics(model, data, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero(), q,
                     Eigen::VectorXd::Zero(n), Eigen::VectorXd::Unit(n, j), column);
    M.col(j) = column;
  }
  EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(M.llt().info(), Eigen::Success);
}

// Against Bullet: the LWR at a random state (joint rates up to 0.5 rad/s, inside every limit) and
// random motor torques (its gravity term +-0.5 N m, so that no joint reaches its 1.9 rad/s
// velocity limit, a constraint the residual would count as external) takes one 1 ms step. The
// residual of that step is the joint torques of the external forces: none, then a known force at
// the TCP, then one on the forearm link (lwr_link_4, above the wrist, where the wrist sensor cannot
// see it). The residual equals J_p^T f for the point p where the force acts, and at the TCP the
// damped pseudo-inverse of J^T gives the force back. Tolerances: Bullet's articulated-body step and
// Newton-Euler are the same mechanics in other arithmetic (measured: 1e-13 N m at worst), so 1e-6 N
// m is rounding with room. At the TCP the damped pseudo-inverse (damping 1e-3) is biased by at most
// lambda^2 / (sigma_min^2 + lambda^2) of the force, checked per pose (measured: under 1e-5 relative
// away from singular poses, 49 % at the most singular of the six random ones, sigma_min 1.4e-3).
TEST(Dynamics, TheJointTorqueResidualRecoversAKnownForce) {
  std::mt19937_64 rng(kSeed);
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  const UrdfModel urdf = load_urdf(kSource / "robots/lwr/lwr.urdf");
  const RobotModel model(urdf, load_chain_specs(kSource / "robots/lwr/lwr.chains.toml"));
  const KinematicChain& chain = model.chain("arm");
  RobotData data(model);
  const int n = model.num_dofs();
  ASSERT_EQ(chain.num_dofs(), n);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int tcp_link = model.link_index("lwr_tcp").value;
  const int pad_link = model.link_index("lwr_pad").value;
  const int forearm_link = model.link_index("lwr_link_4").value;
  double worst_relative_error = 0.0;
  double worst_joint_error = 0.0;
  for (int trial = 0; trial < 6; ++trial) {
    World world;
    const Eigen::Isometry3d X_WB = tilted_base();
    MultiBody& body = world.multibody(world.add_multibody(urdf, X_WB, true));
    const MultiBodyHandle handle{0};
    const Eigen::VectorXd q = random_within_limits(model, rng, 0.3);
    Eigen::VectorXd qd(n);
    Eigen::VectorXd tau(n);
    forward_kinematics(model, data, q);
    gravity_torques(model, data, X_WB, world.params().gravity_W, tau);
    for (int k = 0; k < n; ++k) {
      qd[k] = 0.5 * unit(rng);
      tau[k] += 0.5 * unit(rng);
    }
    body.set_joint_positions(q);
    body.set_joint_velocities(qd);
    // 0: no force; 1: at the TCP; 2: on the forearm, at its origin.
    const int where = trial % 3;
    const Eigen::Vector3d f_W(10.0 * unit(rng), 10.0 * unit(rng), 10.0 * unit(rng));
    const Eigen::Vector3d p_W =
        link_pose_W(data, X_WB, LinkIndex{where == 1 ? tcp_link : forearm_link}).translation();
    if (where > 0) world.add_link_force(handle, where == 1 ? pad_link : forearm_link, f_W, p_W);
    body.add_joint_torques(tau);
    world.step();
    Eigen::VectorXd qd_next(n);
    body.joint_velocities(qd_next);
    ASSERT_LT(qd_next.cwiseAbs().maxCoeff(), 1.9);  // below the joints' velocity limit
    Eigen::VectorXd tau_ext(n);
    joint_torque_residual(model, data, X_WB, world.params().gravity_W, q, qd, qd_next,
                          world.params().step_s, body.applied_joint_torques(), tau_ext);
    // The joint torques the force should give: J_p^T f, J_p of the point p in W.
    Eigen::VectorXd expected = Eigen::VectorXd::Zero(n);
    if (where > 0) {
      Eigen::MatrixXd J_B(6, n);
      frame_jacobian(model, data, LinkIndex{where == 1 ? tcp_link : forearm_link}, J_B);
      expected = J_B.topRows(3).transpose() * (X_WB.linear().transpose() * f_W);
    }
    SCOPED_TRACE("trial " + std::to_string(trial) + ", force at " + std::to_string(where));
    worst_joint_error = std::max(worst_joint_error, (tau_ext - expected).cwiseAbs().maxCoeff());
    EXPECT_LT((tau_ext - expected).cwiseAbs().maxCoeff(), 1e-6) << tau_ext.transpose() << "\n"
                                                                << expected.transpose();
    if (where == 1) {
      // The damped solution is biased by lambda^2 (J J^T + lambda^2 I)^-1 F: at most
      // lambda^2 / (sigma_min^2 + lambda^2) of |F| (near a singular pose, most of it).
      const double lambda = 1e-3;
      const Vector6d F = tip_wrench_from_joint_torques(model, data, chain, X_WB, tau_ext, lambda);
      Eigen::MatrixXd J_W(6, n);
      chain_jacobian_W(model, data, chain, X_WB, J_W);
      const double sigma_min = Eigen::JacobiSVD<Eigen::MatrixXd>(J_W).singularValues()[5];
      const double bias = lambda * lambda / (sigma_min * sigma_min + lambda * lambda);
      Vector6d F_true = Vector6d::Zero();
      F_true.head<3>() = f_W;
      worst_relative_error = std::max(worst_relative_error, (F - F_true).norm() / f_W.norm());
      EXPECT_LE((F - F_true).norm(), bias * f_W.norm() + 1e-6)
          << F.transpose() << " vs " << f_W.transpose() << ", sigma_min " << sigma_min;
    }
  }
  RecordProperty("worst_relative_tcp_force_error", std::to_string(worst_relative_error));
  std::printf("worst joint residual error %g N m, worst relative TCP force error %g\n",
              worst_joint_error, worst_relative_error);
}

// How much of a push on the LWR's elbow (lwr_link_4, proximal to the wrist sensor) the TCP wrench
// from joint torques recovers, at table-wipe's start posture q = (0, 0.7, 0, -1.3, 0, 1.1, 0): the
// arm in the x-z plane of W, its wrist spherical (joints 5-7 meet at lwr_link_6's origin). A push
// f along x at the elbow's centre has torques on joint 2 only (joints 1 and 3 lie in the plane
// with it, joint 4's axis passes through the point, joints 5-7 are beyond it). The one TCP wrench
// with those torques is a force a u along the forearm's line, through the elbow and the wrist
// (zero torque on joints 3-7), with the push's moment about joint 2: a = (r x f).e2 / (r x u).e2,
// r from the shoulder to the elbow. So the least squares is exact (J^T F = tau) and what the TCP
// feels of the push is a u_x / f_x along x (72 %) and a u_z / f_x along z (33 %, up). Tolerance:
// the damped inverse's bias lambda^2 / (sigma_min^2 + lambda^2) of |F| (sigma_min at this pose).
// A push across the plane (along y) moves the elbow along the arm's self-motion, which no TCP
// wrench can explain: the least squares leaves out exactly tau's part along J's null space n,
// |tau - J^T F| = |n . tau| (same tolerance).
TEST(Dynamics, APushOnTheElbowMapsToTheTcpAlongTheForearm) {
  const UrdfModel urdf = load_urdf(kSource / "robots/lwr/lwr.urdf");
  const RobotModel model(urdf, load_chain_specs(kSource / "robots/lwr/lwr.chains.toml"));
  const KinematicChain& chain = model.chain("arm");
  RobotData data(model);
  const int n = model.num_dofs();
  Eigen::VectorXd q(n);
  q << 0.0, 0.7, 0.0, -1.3, 0.0, 1.1, 0.0;
  const Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  forward_kinematics(model, data, q);
  const LinkIndex elbow = model.link_index("lwr_link_4");
  const Eigen::Vector3d p_shoulder =
      link_pose_W(data, X_WB, model.link_index("lwr_link_2")).translation();
  const Eigen::Vector3d p_elbow = link_pose_W(data, X_WB, elbow).translation();
  const Eigen::Vector3d p_wrist =
      link_pose_W(data, X_WB, model.link_index("lwr_link_6")).translation();
  const Eigen::Vector3d p_tcp = link_pose_W(data, X_WB, model.link_index("lwr_tcp")).translation();
  ASSERT_LT(std::abs(p_elbow.y()) + std::abs(p_wrist.y()) + std::abs(p_tcp.y()), 1e-12);

  Eigen::MatrixXd J_elbow(6, n);
  frame_jacobian(model, data, elbow, J_elbow);
  Eigen::MatrixXd J_W(6, n);
  chain_jacobian_W(model, data, chain, X_WB, J_W);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J_W, Eigen::ComputeFullV);
  const double lambda = 1e-3;
  const double sigma_min = svd.singularValues()[5];
  const double bias = lambda * lambda / (sigma_min * sigma_min + lambda * lambda);

  const double push_n = 15.0;
  const Eigen::Vector3d f_W(push_n, 0.0, 0.0);
  const Eigen::VectorXd tau = J_elbow.topRows(3).transpose() * f_W;
  const Vector6d F = tip_wrench_from_joint_torques(model, data, chain, X_WB, tau, lambda);
  const Eigen::Vector3d u = (p_wrist - p_elbow).normalized();
  const Eigen::Vector3d e2 = Eigen::Vector3d::UnitY();  // joint 2's axis at q1 = 0, up to sign
  const Eigen::Vector3d r = p_elbow - p_shoulder;
  const double a = r.cross(f_W).dot(e2) / r.cross(u).dot(e2);
  Vector6d F_expected;
  F_expected << a * u, (p_wrist - p_tcp).cross(a * u);
  EXPECT_LE((F - F_expected).norm(), bias * F_expected.norm() + 1e-9)
      << F.transpose() << "\nexpected " << F_expected.transpose();
  EXPECT_LT((J_W.transpose() * F - tau).norm(), bias * tau.norm() + 1e-9);
  RecordProperty("tcp_share_x", std::to_string(F.x() / push_n));
  RecordProperty("tcp_share_z", std::to_string(F.z() / push_n));
  std::printf(
      "an x push on the elbow maps to the TCP as %.3f of it along x, %.3f along z "
      "(sigma_min %.3g)\n",
      F.x() / push_n, F.z() / push_n, sigma_min);
  EXPECT_NEAR(F.x() / push_n, 0.72, 0.01);  // the hand computation in the comment above

  const Eigen::VectorXd tau_y = J_elbow.topRows(3).transpose() * Eigen::Vector3d(0.0, push_n, 0.0);
  const Vector6d F_y = tip_wrench_from_joint_torques(model, data, chain, X_WB, tau_y, lambda);
  const Eigen::VectorXd null = svd.matrixV().col(6);
  EXPECT_NEAR((tau_y - J_W.transpose() * F_y).norm(), std::abs(null.dot(tau_y)),
              bias * tau_y.norm() + 1e-9);
  EXPECT_GT(std::abs(null.dot(tau_y)), 0.1 * tau_y.norm());  // a real loss, not rounding
  std::printf(
      "a y push on the elbow: %.3f of its joint torques lie along the self-motion, lost; "
      "the TCP feels %.3f of it along y\n",
      std::abs(null.dot(tau_y)) / tau_y.norm(), F_y.y() / push_n);
}

}  // namespace
}  // namespace tandem
