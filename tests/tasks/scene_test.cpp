#include "tandem/tasks/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "input_error_message.hpp"
#include "tandem/tasks/assets.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/schema_pieces.hpp"

namespace tandem {
namespace {

namespace fs = std::filesystem;
using test::message_of;

const fs::path kSource(TANDEM_SOURCE_DIR);

Eigen::Isometry3d pose(double x, double y, double z, double yaw_rad) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  X.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

double pose_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

// Two LWRs facing each other across a table-top gap, a box falling beside them, a static mesh
// (the cup, scaled) on the floor and a wrist sensor on the left arm.
SceneSpec two_arm_spec() {
  SceneSpec spec;
  RobotSpec left;
  left.name = "left";
  left.urdf = "robots/lwr/lwr.urdf";
  left.X_WB = pose(0.0, 0.6, 0.1, -0.5 * M_PI);
  RobotSpec right = left;
  right.name = "right";
  right.X_WB = pose(0.3, -0.6, 0.0, 0.5 * M_PI + 0.2);
  spec.robots = {left, right};

  BodySpec box;
  box.name = "box";
  box.size_m = Eigen::Vector3d(0.2, 0.2, 0.2);
  box.mass_kg = 2.0;
  box.X_WB = pose(2.0, 0.0, 0.3, 0.0);
  BodySpec cup;
  cup.name = "cup";
  cup.shape = BodyShape::kMesh;
  cup.mesh = "meshes/cup.obj";
  cup.mesh_scale = Eigen::Vector3d(0.5, 0.5, 0.5);
  cup.mass_kg = 0.0;
  cup.X_WB = pose(-2.0, 0.0, 0.0, 0.0);
  spec.bodies = {box, cup};

  SensorSpec ft;
  ft.name = "ft_left";
  ft.robot = "left";
  ft.link = "lwr_flange";
  spec.sensors = {ft};
  return spec;
}

AssetCache source_assets() { return AssetCache(DataDir{kSource, DataDirOrigin::kBuildTree}); }

TEST(BuildScene, TwoArmsABoxAndASensorBuildAndStep) {
  AssetCache assets = source_assets();
  const SceneSpec spec = two_arm_spec();
  Scene scene = build_scene(spec, assets);
  World& world = scene.world();
  // One URDF and one robot model shared by both arms, and the mesh.
  EXPECT_EQ(assets.loads(), 3);
  EXPECT_EQ(scene.robot_model("left").get(), scene.robot_model("right").get());
  EXPECT_EQ(scene.robot_model("left").get(), assets.robot_model("robots/lwr/lwr.urdf").get());
  EXPECT_EQ(scene.robot_names(), (std::vector<std::string>{"left", "right"}));
  EXPECT_EQ(scene.body_names(), (std::vector<std::string>{"box", "cup"}));
  EXPECT_EQ(scene.sensor_names(), (std::vector<std::string>{"ft_left"}));
  EXPECT_EQ(world.body_name(scene.body("box")), "box");
  EXPECT_EQ(world.body_name(scene.ground()), "ground");

  const MultiBody& left = world.multibody(scene.robot("left"));
  const MultiBody& right = world.multibody(scene.robot("right"));
  EXPECT_EQ(left.name(), "left");
  EXPECT_EQ(right.name(), "right");
  // The root link sits at the spec's base pose; every link seen from its own base is the same
  // for both arms (same q = 0). A composition of a few rigid transforms of size ~1 m: rounding
  // stays near 1e-15, so 1e-12 leaves a wide margin.
  EXPECT_LT(pose_error(left.base_pose(), spec.robots[0].X_WB), 1e-12);
  EXPECT_LT(pose_error(right.base_pose(), spec.robots[1].X_WB), 1e-12);
  for (int link = 0; link < left.num_links(); ++link) {
    EXPECT_LT(pose_error(spec.robots[0].X_WB.inverse() * left.link_pose(link),
                         spec.robots[1].X_WB.inverse() * right.link_pose(link)),
              1e-12)
        << "link " << link;
  }
  EXPECT_LT(pose_error(world.body_pose(scene.body("box")), spec.bodies[0].X_WB), 1e-12);

  constexpr int kSteps = 50;
  for (int i = 0; i < kSteps; ++i) ASSERT_TRUE(world.step()) << world.status().to_string();
  EXPECT_TRUE(world.status().is_ok()) << world.status().to_string();
  // Fixed bases stay put.
  EXPECT_LT(pose_error(left.base_pose(), spec.robots[0].X_WB), 1e-12);
  EXPECT_LT(pose_error(right.base_pose(), spec.robots[1].X_WB), 1e-12);
  // The box falls freely (its bottom is 0.2 m above the floor and drops about 12 mm): Bullet's
  // semi-implicit Euler gives z0 - g dt^2 n (n + 1) / 2, which differs from z0 - g t^2 / 2 by
  // g dt t / 2 = 0.25 mm; 1e-9 covers the rounding of 50 steps.
  const double dt = spec.world.step_s;
  const double g = 9.81;
  const double z_euler = 0.3 - g * dt * dt * kSteps * (kSteps + 1) / 2.0;
  EXPECT_NEAR(world.body_pose(scene.body("box")).translation().z(), z_euler, 1e-9);
  // Nothing touches the left arm's tool and the arm stands still upright: its sensor reads the
  // tool's weight (the flange and every link distal to it), force and moment about S, in S.
  const int flange = left.link_index("lwr_flange");
  const Eigen::Isometry3d X_WS = left.link_pose(flange);
  const Eigen::Vector3d g_W = spec.world.gravity_W;
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d moment_W = Eigen::Vector3d::Zero();
  for (int link = flange; link < left.num_links(); ++link) {
    if (!left.is_in_subtree(link, flange)) continue;
    const double m = left.model().links[static_cast<std::size_t>(link)].mass_kg;
    force_W += m * g_W;
    moment_W += (left.com_pose(link).translation() - X_WS.translation()).cross(m * g_W);
  }
  ASSERT_GT(force_W.norm(), 1.0);  // the tool has weight
  const Wrench& F = world.sensor_wrench(scene.sensor("ft_left"));
  // The arm at rest: accelerations of rounding size only; 1e-9 N on a 3 N weight.
  EXPECT_LT((X_WS.linear() * F.head<3>() - force_W).norm(), 1e-9) << F.transpose();
  EXPECT_LT((X_WS.linear() * F.tail<3>() - moment_W).norm(), 1e-9) << F.transpose();
}

TEST(BuildScene, ASceneMovesWithItsHandles) {
  AssetCache assets = source_assets();
  Scene built = build_scene(two_arm_spec(), assets);
  const World* world = &built.world();
  const Scene moved = std::move(built);
  EXPECT_EQ(&moved.world(), world);
  EXPECT_EQ(moved.world().multibody(moved.robot("right")).name(), "right");
}

TEST(BuildScene, NoGroundFreesTheName) {
  AssetCache assets = source_assets();
  SceneSpec spec;
  spec.has_ground = false;
  BodySpec ball;
  ball.name = "ground";
  ball.shape = BodyShape::kSphere;
  spec.bodies = {ball};
  const Scene scene = build_scene(spec, assets);
  EXPECT_EQ(scene.ground().index, -1);
  EXPECT_EQ(scene.world().num_bodies(), 1);
  EXPECT_EQ(assets.loads(), 0);
}

TEST(BuildScene, UnknownNamesInABuiltSceneListTheKnownOnes) {
  AssetCache assets = source_assets();
  const Scene scene = build_scene(two_arm_spec(), assets);
  EXPECT_EQ(message_of([&] { scene.robot("middle"); }),
            "scene has no robot 'middle'; robots: left, right");
  EXPECT_EQ(message_of([&] { scene.robot_model("middle"); }),
            "scene has no robot 'middle'; robots: left, right");
  EXPECT_EQ(message_of([&] { scene.body("table"); }),
            "scene has no body 'table'; bodies: box, cup");
  EXPECT_EQ(message_of([&] { scene.sensor("ft_right"); }),
            "scene has no sensor 'ft_right'; sensors: ft_left");
}

// The message of build_scene on `spec` changed by `edit`.
template <class Edit>
std::string error_of(const Edit& edit) {
  SceneSpec spec = two_arm_spec();
  edit(spec);
  AssetCache assets = source_assets();
  return message_of([&] { build_scene(spec, assets); });
}

TEST(BuildScene, BadNamesAreInputErrors) {
  EXPECT_EQ(error_of([](SceneSpec& s) { s.robots[1].name = "left"; }),
            "scene: robot name 'left' is already used");
  EXPECT_EQ(error_of([](SceneSpec& s) { s.bodies[0].name = "right"; }),
            "scene: body name 'right' is already used");
  EXPECT_EQ(error_of([](SceneSpec& s) { s.bodies[1].name = "ground"; }),
            "scene: body name 'ground' is already used (by the ground)");
  EXPECT_EQ(error_of([](SceneSpec& s) { s.robots[0].name.clear(); }),
            "scene: a robot has an empty name");
  EXPECT_EQ(error_of([](SceneSpec& s) { s.sensors.push_back(s.sensors[0]); }),
            "scene: sensor name 'ft_left' is already used");
}

TEST(BuildScene, SensorsOnUnknownRobotsOrLinksAreInputErrors) {
  EXPECT_EQ(error_of([](SceneSpec& s) { s.sensors[0].robot = "middle"; }),
            "scene: sensor 'ft_left': no robot 'middle'; robots: left, right");
  const std::string urdf = (kSource / "robots/lwr/lwr.urdf").string();
  EXPECT_EQ(error_of([](SceneSpec& s) { s.sensors[0].link = "lwr_hand"; }),
            "scene: sensor 'ft_left': robot 'left' (" + urdf +
                ") has no link 'lwr_hand'; links: lwr_base, lwr_link_1, lwr_link_2, lwr_link_3, "
                "lwr_link_4, lwr_link_5, lwr_link_6, lwr_link_7, lwr_flange, lwr_pad, lwr_tcp");
}

TEST(BuildScene, MissingFilesAreInputErrors) {
  const std::string source = kSource.string();
  EXPECT_EQ(error_of([](SceneSpec& s) { s.robots[1].urdf = "robots/ur5/ur5.urdf"; }),
            "scene: robot 'right': asset 'robots/ur5/ur5.urdf' not found: no file " + source +
                "/robots/ur5/ur5.urdf; the data folder " + source +
                " is the source tree tandem was built from; set TANDEM_DATA_DIR to choose "
                "another");
  EXPECT_EQ(error_of([](SceneSpec& s) { s.bodies[1].mesh = "meshes/mug.obj"; }),
            "scene: body 'cup': asset 'meshes/mug.obj' not found: no file " + source +
                "/meshes/mug.obj; the data folder " + source +
                " is the source tree tandem was built from; set TANDEM_DATA_DIR to choose "
                "another");
  EXPECT_EQ(error_of([](SceneSpec& s) { s.robots[0].urdf.clear(); }),
            "scene: robot 'left': no URDF file given");
  EXPECT_EQ(error_of([](SceneSpec& s) { s.bodies[1].mesh.clear(); }),
            "scene: body 'cup': shape mesh needs a mesh file");
}

TEST(BuildScene, AFloatingBaseWithoutMassIsAnInputError) {
  const fs::path pendulum = kSource / "tests/engine/data/pendulum.urdf";
  EXPECT_EQ(error_of([&](SceneSpec& s) {
              s.robots[1].urdf = pendulum;
              s.robots[1].fixed_base = false;
            }),
            "scene: robot 'right': a floating base needs a root link with mass; 'world' of " +
                pendulum.string() + " has none");
}

TEST(BuildScene, BadNumbersAreInputErrors) {
  EXPECT_EQ(error_of([](SceneSpec& s) { s.bodies[0].size_m.y() = 0.0; }),
            "scene: body 'box': size_m must be > 0 on each axis, got 0.2 0 0.2");
  EXPECT_EQ(error_of([](SceneSpec& s) {
              s.bodies[0].shape = BodyShape::kSphere;
              s.bodies[0].radius_m = -0.1;
            }),
            "scene: body 'box': radius_m must be > 0, got -0.1");
  EXPECT_EQ(error_of([](SceneSpec& s) { s.bodies[0].mass_kg = -1.0; }),
            "scene: body 'box': mass_kg must be >= 0, got -1");
  EXPECT_EQ(error_of([](SceneSpec& s) { s.bodies[1].mesh_scale.z() = 0.0; }),
            "scene: body 'cup': mesh_scale must be > 0 on each axis, got 0.5 0.5 0");
  // diag(1, 1, 1.5): R^T R - I = diag(0, 0, 1.25), exact in binary.
  EXPECT_EQ(error_of([](SceneSpec& s) {
              s.robots[0].X_WB.linear() = Eigen::Vector3d(1.0, 1.0, 1.5).asDiagonal();
            }),
            "scene: robot 'left': X_WB has a rotation that is not orthonormal (|R^T R - I| = "
            "1.25)");
  EXPECT_EQ(error_of([](SceneSpec& s) {
              s.bodies[0].X_WB.linear() = Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal();
            }),
            "scene: body 'box': X_WB has a reflection, not a rotation (det R = -1)");
  EXPECT_EQ(error_of([](SceneSpec& s) { s.bodies[0].X_WB.translation().x() = NAN; }),
            "scene: body 'box': X_WB is not finite");
  EXPECT_EQ(error_of([](SceneSpec& s) { s.sensors[0].X_LS.translation().z() = INFINITY; }),
            "scene: sensor 'ft_left': X_LS is not finite");
  EXPECT_EQ(error_of([](SceneSpec& s) { s.ground_height_m = NAN; }),
            "scene: ground_height_m must be finite, got nan");
}

// The scene as scenario parameters (schema_pieces.hpp): a robot and a mesh body placed by
// `--set`-style overrides land where the parameters say, with their files from the data folder.
TEST(BuildScene, RobotsAndBodiesPlacedByScenarioParameters) {
  struct Config {
    RobotPlacement arm;
    BodyPlacement cup;
  };
  ParamBinding<Config> binding;
  binding.include(&Config::arm, robot_binding("arm", {"robots/lwr/lwr.urdf"}));
  BodyPlacement cup_defaults;
  cup_defaults.shape = BodyShape::kMesh;
  cup_defaults.mesh = "meshes/cup.obj";
  cup_defaults.mass_kg = 0.2;
  binding.include(&Config::cup, body_binding("cup", cup_defaults));
  TaskDescription description;
  description.params = binding.specs();
  std::vector<ParamOverride> overrides;
  for (const char* set : {"arm.base_x_m=1.5", "arm.base_yaw_deg=90", "cup.x_m=0.7", "cup.z_m=0.4",
                          "cup.mesh_scale=2", "cup.friction=0.9"}) {
    overrides.push_back(parse_set_argument(set));
  }
  const Config c = binding.read(resolve_params(description, overrides));
  SceneSpec spec;
  spec.robots.push_back(c.arm.spec("arm"));
  spec.bodies.push_back(c.cup.spec("cup"));
  AssetCache assets = source_assets();
  Scene scene = build_scene(spec, assets);
  const Eigen::Isometry3d X_WB = scene.world().multibody(scene.robot("arm")).base_pose();
  EXPECT_LT((X_WB.translation() - Eigen::Vector3d(1.5, 0.0, 0.0)).norm(), 1e-12);
  // Turned 90 deg about z: the base's x axis is W's y.
  EXPECT_LT((X_WB.linear().col(0) - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  const Eigen::Isometry3d X_WCup = scene.world().body_pose(scene.body("cup"));
  EXPECT_LT((X_WCup.translation() - Eigen::Vector3d(0.7, 0.0, 0.4)).norm(), 1e-12);
  EXPECT_EQ(spec.bodies[0].mesh_scale, Eigen::Vector3d::Constant(2.0));
  EXPECT_EQ(spec.bodies[0].material.friction, 0.9);
  // A file the data folder lacks is named with the entry.
  overrides.push_back(parse_set_argument("cup.mesh=meshes/none.obj"));
  SceneSpec missing;
  missing.bodies.push_back(binding.read(resolve_params(description, overrides)).cup.spec("cup"));
  const std::string message = message_of([&] { build_scene(missing, assets); });
  EXPECT_NE(message.find("scene: body 'cup'"), std::string::npos) << message;
  EXPECT_NE(message.find("meshes/none.obj"), std::string::npos) << message;
}

}  // namespace
}  // namespace tandem
