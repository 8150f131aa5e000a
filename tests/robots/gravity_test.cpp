#include "tandem/robots/gravity.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>
#include <random>

#include "tandem/robots/kinematics.hpp"

namespace tandem {
namespace {

const std::filesystem::path kSource = TANDEM_SOURCE_DIR;
constexpr std::uint64_t kSeed = 7;

// Potential energy U(q) = -sum m_b g_W . c_W,b with the centres of mass c_W in W (base at
// X_WB); the holding torque is dU/dq.
double potential_energy(const RobotModel& model, RobotData& data, const Eigen::VectorXd& q,
                        const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& g_W) {
  forward_kinematics(model, data, q);
  double u = 0.0;
  for (int l = 0; l < model.num_links(); ++l) {
    const RobotLink& link = model.link(LinkIndex(l));
    const Eigen::Vector3d c_W = link_pose_W(data, X_WB, LinkIndex(l)) * link.p_LCom_L;
    u -= link.mass_kg * g_W.dot(c_W);
  }
  return u;
}

void expect_gradient_of_potential(const std::filesystem::path& urdf, const Eigen::Isometry3d& X_WB,
                                  std::uint64_t seed) {
  const RobotModel model = load_robot_model(urdf);
  RobotData data(model);
  std::mt19937_64 rng(seed);
  SCOPED_TRACE(urdf.filename().string() + ", seed " + std::to_string(seed));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d g_W(0.3, -0.2, -9.81);  // tilted to exercise every axis
  Eigen::VectorXd tau(model.num_dofs());
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q(model.num_dofs());
    for (int k = 0; k < model.num_dofs(); ++k) {
      const double lo = std::max(model.lower_limits()[k], -3.0);
      const double hi = std::min(model.upper_limits()[k], 3.0);
      q[k] = lo + (hi - lo) * unit(rng);
    }
    forward_kinematics(model, data, q);
    gravity_torques(model, data, X_WB, g_W, tau);
    for (int k = 0; k < model.num_dofs(); ++k) {
      Eigen::VectorXd qp = q;
      Eigen::VectorXd qm = q;
      qp[k] += h;
      qm[k] -= h;
      const double numeric = (potential_energy(model, data, qp, X_WB, g_W) -
                              potential_energy(model, data, qm, X_WB, g_W)) /
                             (2 * h);
      // U is ~1e3 J for ARMAR-III: rounding of U costs ~1e3 * 1e-16 / 1e-6 = 1e-7 N m, the
      // O(h^2) truncation ~1e-9; 1e-5 N m (relative 1e-7 of the largest torques) leaves margin.
      EXPECT_NEAR(tau[k], numeric, 1e-5) << "dof " << k;
    }
  }
}

TEST(Gravity, TorquesAreTheGradientOfPotentialEnergy) {
  expect_gradient_of_potential(kSource / "robots/lwr/lwr.urdf", Eigen::Isometry3d::Identity(),
                               kSeed);
  expect_gradient_of_potential(kSource / "robots/armar3/armar3.urdf", Eigen::Isometry3d::Identity(),
                               kSeed + 1);
}

// A base mounted on a wall and turned (rotated about x by 90 deg, then about z): gravity in W
// reaches the joints through R_WB. The potential is summed in W, so a gravity rotated the wrong
// way (or not at all) misses the gradient by the full torque.
TEST(Gravity, PlacedBaseTorquesAreTheGradientOfPotentialEnergyInW) {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()))
                      .matrix();
  X_WB.translation() = Eigen::Vector3d(0.4, 2.0, 1.1);
  expect_gradient_of_potential(kSource / "robots/lwr/lwr.urdf", X_WB, kSeed + 2);
  expect_gradient_of_potential(kSource / "robots/armar3/armar3.urdf", X_WB, kSeed + 3);
}

TEST(Gravity, StretchedLwrShoulderClosedForm) {
  // Arm horizontal along x (joint 2 at 90 deg): joint 2 holds every link beyond it.
  const RobotModel model = load_robot_model(kSource / "robots/lwr/lwr.urdf");
  RobotData data(model);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q[1] = std::numbers::pi / 2;
  forward_kinematics(model, data, q);
  Eigen::VectorXd tau(7);
  gravity_torques(model, data, Eigen::Isometry3d::Identity(), Eigen::Vector3d(0, 0, -9.81), tau);
  // Lever arms from joint 2 (links 3-7 centres and the pad), all along the arm.
  const double lever_mass =
      2.0 * (0.2 + 0.4 + (0.4 + 0.195) + 0.79 + (0.79 + 0.039)) + 0.3 * (0.79 + 0.078 + 0.005);
  // The holding torque is dU/dq: its sign is that of the tip's rise when q2 grows.
  const LinkIndex tcp = model.link_index("lwr_tcp");
  const double z_at_q = link_pose(data, tcp).translation().z();
  q[1] += 1e-3;
  forward_kinematics(model, data, q);
  const double rise_sign = link_pose(data, tcp).translation().z() > z_at_q ? 1.0 : -1.0;
  EXPECT_NEAR(tau[1], rise_sign * 9.81 * lever_mass, 1e-9);
  // Turned upside down (base hanging from a ceiling), the same joint must hold the opposite way.
  q[1] -= 1e-3;
  forward_kinematics(model, data, q);
  Eigen::Isometry3d X_WCeiling = Eigen::Isometry3d::Identity();
  X_WCeiling.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).matrix();
  gravity_torques(model, data, X_WCeiling, Eigen::Vector3d(0, 0, -9.81), tau);
  EXPECT_NEAR(tau[1], -rise_sign * 9.81 * lever_mass, 1e-9);
}

}  // namespace
}  // namespace tandem
