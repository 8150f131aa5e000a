// SceneRecorder: the recording read back as JSON holds every shape once and, per frame, the
// poses the World had when the frame was taken, the cloth's nodes, the contacts and the events.
#include "tandem/engine/scene_recording.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

Eigen::Isometry3d translation(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

// Nine significant digits of numbers below 2 m: the pose read back is within 1e-8 m (and the
// quaternion within 1e-8) of the double the World had.
constexpr double kPrinted = 1e-8;

TEST(SceneRecording, ReadsBackAsTheWorldWas) {
  World world;
  world.add_ground();
  const UrdfModel arm_model =
      load_urdf(std::filesystem::path(TANDEM_SOURCE_DIR) / "tests/engine/data/arm2.urdf");
  const MultiBodyHandle arm =
      world.add_multibody(arm_model, translation(0.5, 0.0, 0.0), true, "arm");
  const BodyHandle box =
      world.add_box("box", Eigen::Vector3d(0.2, 0.1, 0.05), 1.0, translation(0.0, 0.0, 0.3));
  world.add_sphere("ball", 0.05, 0.5, translation(-0.5, 0.0, 0.5));
  SoftPatchParams patch;
  patch.corner00_W = Eigen::Vector3d(1.0, 0.0, 1.0);
  patch.corner10_W = Eigen::Vector3d(1.4, 0.0, 1.0);
  patch.corner01_W = Eigen::Vector3d(1.0, 0.2, 1.0);
  patch.nodes_x = 4;
  patch.nodes_y = 3;
  const SoftBodyHandle cloth = world.add_soft_patch("cloth", patch);

  RecordingOptions options;
  options.rate_hz = 100.0;  // a frame every 10 physics steps of 1 ms
  options.contacts = true;
  SceneRecorder recorder(world, options);
  recorder.reserve(40);
  // Expected per frame: the box pose, the hand pose and a cloth node, as the World had them.
  std::vector<Eigen::Isometry3d> box_poses;
  std::vector<Eigen::Isometry3d> hand_poses;
  std::vector<Eigen::Vector3d> node_positions;
  const int hand = world.multibody(arm).link_index("hand");
  auto expect_frame = [&] {
    box_poses.push_back(world.body_pose(box));
    hand_poses.push_back(world.multibody(arm).link_pose(hand));
    node_positions.push_back(world.soft_node_position(cloth, 5));
  };
  recorder.capture(world, world.time_s());
  expect_frame();
  world.multibody(arm).set_joint_velocities(Eigen::Vector2d(1.0, -0.5));
  for (int i = 0; i < 300; ++i) {
    ASSERT_TRUE(world.step());
    if (recorder.maybe_capture(world, world.time_s())) expect_frame();
  }
  ASSERT_EQ(recorder.frames(), 31U);  // t = 0, 0.01, ..., 0.3

  const nlohmann::json json = nlohmann::json::parse(recorder.to_json(world));
  EXPECT_EQ(json["format"], "tandem-recording");
  EXPECT_EQ(json["version"], 1);
  EXPECT_EQ(json["rate_hz"], 100.0);
  // Objects: ground, box, ball (bodies in order), then the arm's links with colliders.
  const auto& objects = json["objects"];
  std::vector<std::string> names;
  for (const auto& o : objects) names.push_back(o["name"]);
  ASSERT_GE(names.size(), 5U);
  EXPECT_EQ(names[0], "ground");
  EXPECT_EQ(objects[0]["kind"], "ground");
  EXPECT_EQ(names[1], "box");
  EXPECT_EQ(objects[1]["shapes"][0]["type"], "box");
  EXPECT_EQ(objects[1]["shapes"][0]["size"], nlohmann::json::array({0.2, 0.1, 0.05}));
  EXPECT_EQ(objects[2]["shapes"][0]["type"], "sphere");
  EXPECT_EQ(objects[2]["shapes"][0]["radius"], 0.05);
  const auto hand_it = std::find(names.begin(), names.end(), "arm/hand");
  ASSERT_NE(hand_it, names.end());
  const std::size_t hand_object = static_cast<std::size_t>(hand_it - names.begin());
  // The hand's box collider sits 0.04 m along the hand's x.
  EXPECT_NEAR(objects[hand_object]["shapes"][0]["pose"][0].get<double>(), 0.04, 1e-12);

  const auto& frames = json["frames"];
  ASSERT_EQ(frames["time_s"].size(), 31U);
  ASSERT_EQ(frames["poses"].size(), 31U);
  for (std::size_t f = 0; f < 31; ++f) {
    EXPECT_NEAR(frames["time_s"][f].get<double>(), 0.01 * static_cast<double>(f), 1e-12);
    const auto& poses = frames["poses"][f];
    ASSERT_EQ(poses.size(), 7 * objects.size());
    auto check = [&](std::size_t object, const Eigen::Isometry3d& X) {
      const Eigen::Quaterniond q(X.linear());
      for (int k = 0; k < 3; ++k) {
        // Positions are rounded to 10 um: within half of it.
        EXPECT_NEAR(poses[7 * object + k].get<double>(), X.translation()[k], 0.5e-5 + kPrinted)
            << names[object] << " frame " << f;
      }
      // q and -q are the same rotation.
      const Eigen::Vector4d read(
          poses[7 * object + 3].get<double>(), poses[7 * object + 4].get<double>(),
          poses[7 * object + 5].get<double>(), poses[7 * object + 6].get<double>());
      const Eigen::Vector4d world_q(q.x(), q.y(), q.z(), q.w());
      // Components rounded to 1e-6: |read - q| <= 1e-6 (four halves), so the dot with the unit
      // q is within 1e-6 of 1, and the rotation within 2e-6 rad.
      EXPECT_NEAR(std::abs(read.dot(world_q.normalized())), 1.0, 1e-6)
          << names[object] << " frame " << f;
    };
    check(1, box_poses[f]);
    check(hand_object, hand_poses[f]);
    const auto& soft = frames["soft"][f];
    ASSERT_EQ(soft.size(), 1U);
    ASSERT_EQ(soft[0].size(), 36U);  // 12 nodes
    for (int k = 0; k < 3; ++k) {
      // Node coordinates are rounded to 0.1 mm: within half of it.
      EXPECT_NEAR(soft[0][15 + k].get<double>(), node_positions[f][k], 0.5e-4 + kPrinted);
    }
  }
  // The arm moved and the box fell onto the ground: it rests on it at the end with contacts.
  EXPECT_GT((hand_poses.back().translation() - hand_poses.front().translation()).norm(), 0.05);
  EXPECT_EQ(json["soft_bodies"][0]["name"], "cloth");
  EXPECT_EQ(json["soft_bodies"][0]["nodes"], 12);
  EXPECT_FALSE(json["soft_bodies"][0]["triangles"].empty());
  EXPECT_TRUE(frames["contacts"][0].empty());  // nothing touches at t = 0
  EXPECT_FALSE(frames["contacts"][30].empty());
  double vertical_n = 0.0;
  for (const auto& c : frames["contacts"][30]) vertical_n += std::abs(c[5].get<double>());
  EXPECT_GT(vertical_n, 1.0);
  EXPECT_TRUE(json["events"].empty());
}

TEST(SceneRecording, GraspsAreEventsAndABadRateIsAnError) {
  World world;
  const UrdfModel arm_model =
      load_urdf(std::filesystem::path(TANDEM_SOURCE_DIR) / "tests/engine/data/arm2.urdf");
  const MultiBodyHandle arm =
      world.add_multibody(arm_model, Eigen::Isometry3d::Identity(), true, "arm");
  const int hand = world.multibody(arm).link_index("hand");
  const BodyHandle box = world.add_box("box", Eigen::Vector3d(0.05, 0.05, 0.05), 0.5,
                                       world.multibody(arm).link_pose(hand));
  const GraspHandle grasp = world.make_grasp(arm, hand, box);
  for (int i = 0; i < 20; ++i) world.step();
  world.release(grasp);
  const nlohmann::json json =
      nlohmann::json::parse(SceneRecorder(world, RecordingOptions{}).to_json(world));
  ASSERT_EQ(json["events"].size(), 2U);
  EXPECT_EQ(json["events"][0]["text"], "grasp arm.hand box");
  EXPECT_EQ(json["events"][0]["time_s"], 0.0);
  EXPECT_EQ(json["events"][1]["text"], "release arm.hand box");
  EXPECT_NEAR(json["events"][1]["time_s"].get<double>(), 0.02, 1e-12);
  EXPECT_FALSE(json["frames"].contains("contacts"));
  RecordingOptions bad;
  bad.rate_hz = 0.0;
  EXPECT_THROW(SceneRecorder(world, bad), InputError);
}

}  // namespace
}  // namespace tandem
