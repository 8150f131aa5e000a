// Proves that FK, Jacobians, gravity and the impedance law run without heap allocation: the
// Eigen code instantiated here runs under EIGEN_RUNTIME_NO_MALLOC with assertions on, and a
// malloc counter catches allocations inside the library's own compiled code as well.
#undef NDEBUG
#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdlib>
#include <filesystem>

#include "malloc_counter.hpp"
#include "tandem/robots/cartesian_impedance.hpp"
#include "tandem/robots/gravity.hpp"
#include "tandem/robots/ik.hpp"
#include "tandem/robots/kinematics.hpp"

namespace tandem {
namespace {

const std::filesystem::path kSource = TANDEM_SOURCE_DIR;

TEST(NoAllocation, CounterSeesAllocations) {
  if (!test::kMallocCounterEnabled) {
    GTEST_SKIP() << "malloc is not countable under AddressSanitizer";
  }
  const long mallocs = test::count_mallocs([] {
    void* p = std::malloc(64);
    std::free(p);
  });
  EXPECT_EQ(mallocs, 1);  // the counter works, so the zeros below mean something
}

TEST(NoAllocation, KinematicsGravityImpedance) {
  const RobotModel model = load_robot_model(kSource / "robots/armar3/armar3.urdf");
  RobotData data(model);
  const KinematicChain& chain = model.chain("right_arm_chair");
  Eigen::VectorXd q = model.neutral_configuration();
  q[model.dof_index("right_elbow").value] = -0.7;
  const Eigen::VectorXd qdot = Eigen::VectorXd::Constant(model.num_dofs(), 0.1);
  Matrix6Xd J(6, chain.num_dofs());
  Eigen::MatrixXd J_full(6, model.num_dofs());
  Eigen::VectorXd tau(model.num_dofs());
  Eigen::VectorXd weights = report_ik_weights(model, chain);
  Eigen::VectorXd dq(chain.num_dofs());
  Vector6d e = Vector6d::Constant(0.01);
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()).matrix();
  X_WB.translation() = Eigen::Vector3d(1.0, 2.0, 0.0);
  const Eigen::Vector3d g_W(0.0, 0.0, -9.81);
  CartesianTarget target;
  target.X_WT.translation() = X_WB * Eigen::Vector3d(0.4, -0.3, 0.9);
  CartesianImpedanceParams params;
  params.frame = ImpedanceFrame::kTarget;
  Vector6d V_W = Vector6d::Zero();
  const long mallocs = test::count_mallocs([&] {
    forward_kinematics(model, data, q);
    forward_kinematics(model, data, q, chain);
    chain_jacobian(model, data, chain, J);
    chain_jacobian_W(model, data, chain, X_WB, J);
    frame_jacobian(model, data, chain.tip_link, J_full);
    V_W = tip_twist_W(model, data, chain, X_WB, qdot);
    gravity_torques(model, data, X_WB, g_W, tau);
    cartesian_impedance_torques(model, data, chain, X_WB, q, qdot, target, params, tau);
    weighted_damped_pseudo_inverse(J, weights, 0.01, e, dq);
  });
  EXPECT_EQ(mallocs, 0);
  EXPECT_TRUE(tau.allFinite());
  EXPECT_TRUE(dq.allFinite());
  EXPECT_TRUE(V_W.allFinite());
}

}  // namespace
}  // namespace tandem
