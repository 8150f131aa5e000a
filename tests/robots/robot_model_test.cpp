#include "tandem/robots/robot_model.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "input_error_message.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

const std::filesystem::path kSource = TANDEM_SOURCE_DIR;
const std::filesystem::path kArmar = kSource / "robots/armar3/armar3.urdf";
const std::filesystem::path kLwr = kSource / "robots/lwr/lwr.urdf";

double deg(double d) { return d * std::numbers::pi / 180.0; }

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("tandem_robot_model_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / name;
  std::ofstream(path) << text;
  return path;
}

using test::message_of;

TEST(RobotModel, Armar3RoundTripLinksMassesLimits) {
  const RobotModel model = load_robot_model(kArmar);
  EXPECT_EQ(model.name(), "armar3");
  // 3 platform + 3 hip + 2 x 7 arm dofs; head and hands fixed.
  EXPECT_EQ(model.num_dofs(), 20);
  const LinkIndex platform = model.link_index("platform");
  ASSERT_TRUE(platform.valid());
  EXPECT_DOUBLE_EQ(model.link(platform).mass_kg, 100.0);
  EXPECT_NEAR(model.link(platform).p_LCom_L.z(), 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(model.link(model.link_index("torso")).mass_kg, 15.4);
  EXPECT_DOUBLE_EQ(model.link(model.link_index("right_upperarm_link")).mass_kg, 1.557);
  EXPECT_DOUBLE_EQ(model.link(model.link_index("left_underarm_link")).mass_kg, 2.266);
  // Masses of REFERENCE.md (platform, hip, two arms) plus the assumed hands, head, carriers.
  const double arm = 3.65 + 2.5 + 1.557 + 1.157 + 2.266 + 1.299 + 0.2;
  EXPECT_NEAR(model.total_mass_kg(), 100.0 + 10.0 + 10.0 + 15.4 + 2 * arm + 2 * 0.7 + 4.5 + 0.02,
              1e-9);

  // Limits are given in degrees with two decimals; the URDF stores radians to full precision.
  const DofIndex elbow = model.dof_index("right_elbow");
  ASSERT_TRUE(elbow.valid());
  EXPECT_NEAR(model.lower_limits()[elbow.value], deg(-114.58), 1e-9);
  EXPECT_NEAR(model.upper_limits()[elbow.value], deg(55.0), 1e-9);
  EXPECT_EQ(model.link(model.dof(elbow).link).name, "right_elbow_link");
  const DofIndex wrist2 = model.dof_index("left_wrist2");
  EXPECT_NEAR(model.lower_limits()[wrist2.value], deg(-30.9), 1e-9);
  EXPECT_NEAR(model.upper_limits()[wrist2.value], deg(50.87), 1e-9);
  const DofIndex x = model.dof_index("platform_x");
  EXPECT_EQ(model.dof(x).type, JointType::kPrismatic);
  EXPECT_DOUBLE_EQ(model.upper_limits()[x.value], 5.0);
  EXPECT_FALSE(model.dof_index("head_fixed").valid());
  EXPECT_FALSE(model.link_index("tail").valid());

  // Hip pitch sits 158 mm ahead and 890 mm above the platform origin.
  const RobotLink& hip = model.link(model.link_index("hip_pitch_link"));
  EXPECT_TRUE(hip.p_PJ.isApprox(Eigen::Vector3d(0.158, 0.0, 0.89)));
}

TEST(RobotModel, Armar3NamedChains) {
  const RobotModel model = load_robot_model(kArmar);
  const KinematicChain& chair = model.chain("right_arm_chair");
  // Base (3) + torso (2) + arm (7) = 12 dofs: the report (R 2.2) calls the chain "13 DOF" but
  // lists 3 + 2 + 7 and a 12 x 12 weight matrix diag(100 I3, 10 I2, I7); the weights decide.
  ASSERT_EQ(chair.num_dofs(), 12);
  const char* expected[] = {"platform_x",  "platform_y",      "platform_yaw",    "hip_pitch",
                            "hip_yaw",     "right_shoulder1", "right_shoulder2", "right_upperarm",
                            "right_elbow", "right_underarm",  "right_wrist1",    "right_wrist2"};
  for (int k = 0; k < 12; ++k) {
    EXPECT_EQ(model.dof(chair.dofs[static_cast<std::size_t>(k)]).joint_name, expected[k]);
  }
  ASSERT_EQ(chair.locked_dofs.size(), 1U);
  EXPECT_EQ(chair.locked_dofs[0], model.dof_index("hip_roll"));
  EXPECT_EQ(model.chain("left_arm").num_dofs(), 7);
  EXPECT_EQ(model.chain("right_torso_arm").num_dofs(), 9);
  EXPECT_EQ(model.link(model.chain("right_arm").tip_link).name, "right_tcp");
  EXPECT_EQ(message_of([&] { (void)model.chain("tail"); }),
            kArmar.string() +
                ": robot 'armar3' has no chain 'tail' (chains: right_arm, left_arm, "
                "right_torso_arm, left_torso_arm, right_arm_chair, left_arm_chair)");
}

TEST(RobotModel, LwrRoundTrip) {
  const RobotModel model = load_robot_model(kLwr);
  EXPECT_EQ(model.num_dofs(), 7);
  const double lim[] = {170, 120, 170, 120, 170, 120, 170};
  for (int k = 0; k < 7; ++k) {
    EXPECT_NEAR(model.upper_limits()[k], deg(lim[k]), 1e-9);
    EXPECT_NEAR(model.lower_limits()[k], -deg(lim[k]), 1e-9);
    EXPECT_DOUBLE_EQ(model.link(model.dof(DofIndex(k)).link).mass_kg, 2.0);
  }
  EXPECT_NEAR(model.total_mass_kg(), 4.0 + 7 * 2.0 + 0.3, 1e-12);
  EXPECT_EQ(model.chain("arm").num_dofs(), 7);
}

TEST(RobotModel, FingerprintDependsOnNumbers) {
  UrdfModel urdf = load_urdf(kLwr);
  const RobotModel a(urdf);
  urdf.joints[2].X_PJ.translation().z() += 1e-6;
  const RobotModel b(urdf);
  EXPECT_EQ(a.fingerprint(), RobotModel(load_urdf(kLwr)).fingerprint());
  EXPECT_NE(a.fingerprint(), b.fingerprint());
}

TEST(RobotModel, ChainFileErrorsNameTheDeclaration) {
  const UrdfModel urdf = load_urdf(kLwr);
  const auto bad_link = write_temp(
      "bad_link.chains.toml", "[[chain]]\nname = \"arm\"\nroot = \"lwr_base\"\ntip = \"hand\"\n");
  EXPECT_EQ(message_of([&] { RobotModel(urdf, load_chain_specs(bad_link)); }),
            bad_link.string() + ":1:1: chain 'arm': tip link 'hand' is not a link of robot 'lwr'");

  const auto bad_lock =
      write_temp("bad_lock.chains.toml",
                 "# c\n[[chain]]\nname = \"arm\"\nroot = \"lwr_link_3\"\ntip = \"lwr_tcp\"\n"
                 "locked = [\"lwr_joint_2\"]\n");
  EXPECT_EQ(message_of([&] { RobotModel(urdf, load_chain_specs(bad_lock)); }),
            bad_lock.string() +
                ":2:1: chain 'arm': locked joint 'lwr_joint_2' is not a movable joint between "
                "'lwr_link_3' and 'lwr_tcp'");

  const auto not_ancestor =
      write_temp("not_ancestor.chains.toml",
                 "[[chain]]\nname = \"arm\"\nroot = \"lwr_link_5\"\ntip = \"lwr_link_2\"\n");
  EXPECT_EQ(message_of([&] { RobotModel(urdf, load_chain_specs(not_ancestor)); }),
            not_ancestor.string() +
                ":1:1: chain 'arm': root link 'lwr_link_5' is not an ancestor of tip link "
                "'lwr_link_2'");

  const auto twice =
      write_temp("twice.chains.toml",
                 "[[chain]]\nname = \"a\"\nroot = \"lwr_base\"\ntip = \"lwr_tcp\"\n"
                 "[[chain]]\nname = \"a\"\nroot = \"lwr_base\"\ntip = \"lwr_tcp\"\n");
  EXPECT_EQ(message_of([&] { RobotModel(urdf, load_chain_specs(twice)); }),
            twice.string() + ":5:1: chain 'a' is declared twice");

  const auto typed =
      write_temp("typed.chains.toml", "[[chain]]\nname = \"a\"\nroot = 3\ntip = \"lwr_tcp\"\n");
  EXPECT_EQ(message_of([&] { (void)load_chain_specs(typed); }),
            typed.string() + ":3:8: 'root' must be a string, got integer");

  const auto unknown =
      write_temp("unknown.chains.toml",
                 "[[chain]]\nname = \"a\"\nroot = \"lwr_base\"\ntip = \"lwr_tcp\"\n"
                 "lock = [\"x\"]\n");
  EXPECT_EQ(message_of([&] { (void)load_chain_specs(unknown); }),
            unknown.string() + ":5:8: unknown chain key 'lock' (expected name, root, tip, locked)");

  const auto syntax = write_temp("syntax.chains.toml", "[[chain]]\nname = \n");
  const std::string syntax_message = message_of([&] { (void)load_chain_specs(syntax); });
  EXPECT_EQ(syntax_message.rfind(syntax.string() + ":2:", 0), 0U) << syntax_message;
}

// q = 0 where 0 is inside the limits, the nearer limit where it is not (a clamp that did
// nothing, or clamped to the wrong side, would fail).
TEST(RobotModel, NeutralConfigurationIsZeroMovedToTheNearestLimit) {
  const std::string urdf = R"(<robot name="offset">
  <link name="base"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="l1"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="l2"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="l3"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="0.2" upper="0.5" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="-0.1" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
)";
  const RobotModel model(load_urdf(write_temp("offset.urdf", urdf)));
  ASSERT_EQ(model.num_dofs(), 3);
  const Eigen::VectorXd q = model.neutral_configuration();
  EXPECT_EQ(q, Eigen::Vector3d(0.2, -0.1, 0.0));
}

}  // namespace
}  // namespace tandem
