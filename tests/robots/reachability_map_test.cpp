#include "tandem/robots/reachability_map.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <vector>

#include "input_error_message.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/robots/ik.hpp"
#include "tandem/robots/kinematics.hpp"

namespace tandem {
namespace {

const std::filesystem::path kSource = TANDEM_SOURCE_DIR;
constexpr std::uint64_t kSeed = 99;

std::filesystem::path temp_path(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("tandem_reachability_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

using test::message_of;

std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

class ReachabilityMapTest : public ::testing::Test {
 protected:
  ReachabilityMapTest()
      : model_(load_robot_model(kSource / "robots/armar3/armar3.urdf")),
        chain_(model_.chain("right_torso_arm")) {
    grid_.min_corner_m = Eigen::Vector3d(-0.6, -1.2, 0.2);
    grid_.cell_size_m = 0.1;
    grid_.cells = Eigen::Vector3i(18, 24, 17);
  }
  ReachabilityMap build(std::uint64_t samples) const {
    std::mt19937_64 rng(kSeed);
    return build_reachability_map(model_, chain_, grid_, samples, model_.neutral_configuration(),
                                  rng);
  }
  RobotModel model_;
  const KinematicChain& chain_;
  ReachabilityGrid grid_;
};

TEST_F(ReachabilityMapTest, CellsHoldSampledManipulability) {
  const ReachabilityMap map = build(20000);
  EXPECT_GT(map.reached_cells(), 100);
  // Every reached cell's value is a manipulability of a sample inside it: recompute one.
  RobotData data(model_);
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd q = model_.neutral_configuration();
  for (const DofIndex d : chain_.dofs) {
    const int dof = d.value;
    q[dof] = model_.lower_limits()[dof] +
             (model_.upper_limits()[dof] - model_.lower_limits()[dof]) * unit(rng);
  }
  forward_kinematics(model_, data, q);
  Matrix6Xd J(6, chain_.num_dofs());
  chain_jacobian(model_, data, chain_, J);
  const Eigen::Matrix3d JJt = J.topRows<3>() * J.topRows<3>().transpose();
  const Eigen::Vector3d p_R =
      (link_pose(data, chain_.root_link).inverse() * link_pose(data, chain_.tip_link))
          .translation();
  const int cell = grid_.cell_index(p_R);
  ASSERT_GE(cell, 0);
  EXPECT_GE(map.cell_hits(cell), 1U);
  // The cell keeps the maximum; stored as float (relative rounding 6e-8).
  EXPECT_GE(map.cell_manipulability(cell), std::sqrt(JJt.determinant()) * (1 - 1e-6));
  // Far behind the robot nothing is reachable.
  EXPECT_EQ(map.manipulability_at(Eigen::Vector3d(-0.55, 0.0, 0.25)), 0.0);
}

TEST_F(ReachabilityMapTest, SaveLoadRoundTripAndReuse) {
  const ReachabilityMap map = build(5000);
  const auto path = temp_path("round_trip.rmap");
  map.save(path);
  const ReachabilityMap back = ReachabilityMap::load(path);
  EXPECT_EQ(back.chain_name(), "right_torso_arm");
  EXPECT_EQ(back.root_link_name(), "platform");
  EXPECT_EQ(back.model_fingerprint(), model_.fingerprint());
  EXPECT_EQ(back.num_samples(), 5000U);
  EXPECT_EQ(back.grid().cells, grid_.cells);
  for (int c = 0; c < grid_.num_cells(); ++c) {
    EXPECT_EQ(back.cell_manipulability(c), map.cell_manipulability(c));
    EXPECT_EQ(back.cell_hits(c), map.cell_hits(c));
  }
  // load_or_build reuses a matching file: same bytes, no rebuild (a different seed would give a
  // different map if it rebuilt).
  const std::string before = read_bytes(path);
  const ReachabilityMap reused =
      load_or_build_reachability_map(path, model_, chain_, grid_, 5000, kSeed + 1);
  EXPECT_EQ(read_bytes(path), before);
  EXPECT_EQ(reused.reached_cells(), map.reached_cells());
  // A different sample count makes it stale: rebuilt and saved.
  const ReachabilityMap rebuilt =
      load_or_build_reachability_map(path, model_, chain_, grid_, 6000, kSeed);
  EXPECT_EQ(ReachabilityMap::load(path).num_samples(), 6000U);
  EXPECT_EQ(rebuilt.num_samples(), 6000U);
}

TEST_F(ReachabilityMapTest, CorruptFilesAreInputErrorsNamingTheFile) {
  const auto path = temp_path("good.rmap");
  build(100).save(path);
  const std::string bytes = read_bytes(path);

  const auto version = temp_path("version.rmap");
  std::string v = bytes;
  v[8] = 3;  // the u32 version follows the 8-byte magic
  write_bytes(version, v);
  EXPECT_EQ(message_of([&] { (void)ReachabilityMap::load(version); }),
            version.string() + ": reachability map version 3, expected version 2");

  const auto truncated = temp_path("truncated.rmap");
  write_bytes(truncated, bytes.substr(0, bytes.size() - 10));
  EXPECT_EQ(message_of([&] { (void)ReachabilityMap::load(truncated); }),
            truncated.string() + ": reachability map truncated at byte " +
                std::to_string(bytes.size() - 10) + " while reading the orientation bins (needs " +
                std::to_string(bytes.size()) + " bytes)");

  const auto magic = temp_path("magic.rmap");
  write_bytes(magic, "PK" + bytes.substr(2));
  EXPECT_EQ(
      message_of([&] { (void)ReachabilityMap::load(magic); }),
      magic.string() + ": not a tandem reachability map (expected magic 'TNDMRMAP' at byte 0)");

  const auto longer = temp_path("longer.rmap");
  write_bytes(longer, bytes + "xy");
  EXPECT_EQ(message_of([&] { (void)ReachabilityMap::load(longer); }),
            longer.string() + ": 2 unexpected bytes after the reachability map data");

  EXPECT_EQ(message_of([&] { (void)ReachabilityMap::load(temp_path("missing.rmap")); }),
            temp_path("missing.rmap").string() + ": cannot open reachability map");
  // A corrupt file is not silently replaced by load_or_build.
  EXPECT_THROW(load_or_build_reachability_map(truncated, model_, chain_, grid_, 100, kSeed),
               InputError);
}

// End to end (R 2.2): the map of the right torso + arm chooses where the platform stands; from
// there the 9-dof chain reaches the grasp by IK within 1 mm.
TEST_F(ReachabilityMapTest, BestBasePoseLetsIkReachTheGrasp) {
  const ReachabilityMap map = build(50000);
  BasePoseQuery query;
  query.p_WGrasp = Eigen::Vector3d(2.0, 1.0, 0.9);
  query.xy_step_m = 0.05;
  query.yaw_steps = 36;
  query.footprint_radius_m = 0.4;
  query.obstacles.push_back({Eigen::Vector2d(2.2, -5.0), Eigen::Vector2d(5.0, 5.0)});  // wall
  const BasePose pose = best_base_pose(map, query);
  ASSERT_TRUE(pose.found);
  EXPECT_LT(pose.x_m + query.footprint_radius_m, 2.2 + 1e-9);

  Eigen::VectorXd q = model_.neutral_configuration();
  q[model_.dof_index("platform_x").value] = pose.x_m;
  q[model_.dof_index("platform_y").value] = pose.y_m;
  q[model_.dof_index("platform_yaw").value] = pose.yaw_rad;
  q[model_.dof_index("right_elbow").value] = -0.5;  // off the stretched-arm singularity
  RobotData data(model_);
  IkParams params;
  params.orientation = false;
  Eigen::Isometry3d X_WGrasp = Eigen::Isometry3d::Identity();
  X_WGrasp.translation() = query.p_WGrasp;
  const IkResult result = solve_ik(model_, data, chain_, X_WGrasp, params, q);
  EXPECT_EQ(result.status, IkStatus::kConverged);
  EXPECT_LT(result.position_error_m, 1e-3);
}

// The map over orientation too (R 2.2, Simox's 6D maps): for random full poses (a position in a
// reached cell, any orientation) IK with the 9-dof chain, from four random starts, decides which
// the arm reaches; the map's orientation bins must predict that far better than the position
// alone, which says yes to every one of them.
TEST_F(ReachabilityMapTest, OrientationBinsPredictWhereIkReachesAFullPose) {
  const ReachabilityMap map = build(300000);
  RobotData data(model_);
  const Eigen::VectorXd q0 = model_.neutral_configuration();
  forward_kinematics(model_, data, q0);
  const auto root = static_cast<std::size_t>(chain_.root_link.value);
  Eigen::Isometry3d X_BR = Eigen::Isometry3d::Identity();
  X_BR.linear() = data.R_BL[root];
  X_BR.translation() = data.p_BL[root];
  std::vector<int> reached;
  for (int i = 0; i < map.grid().num_cells(); ++i) {
    if (map.cell_hits(i) > 0) reached.push_back(i);
  }
  ASSERT_GT(reached.size(), 500U);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  IkParams params;
  params.max_iterations = 300;
  params.position_tolerance_m = 5e-3;
  params.orientation_tolerance_rad = 0.05;
  int reachable = 0;
  int predicted = 0;
  int both = 0;
  constexpr int kPoses = 300;
  for (int n = 0; n < kPoses; ++n) {
    const int cell = reached[static_cast<std::size_t>(unit(rng) * reached.size())];
    Eigen::Isometry3d X_RT = Eigen::Isometry3d::Identity();
    X_RT.translation() =
        map.grid().cell_center(cell) +
        map.grid().cell_size_m * Eigen::Vector3d(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
    X_RT.linear() = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng))
                        .normalized()
                        .matrix();
    bool ik = false;
    for (int start = 0; start < 4 && !ik; ++start) {
      Eigen::VectorXd q = q0;
      for (const DofIndex d : chain_.dofs) {
        const double lo = model_.lower_limits()[d.value];
        const double hi = model_.upper_limits()[d.value];
        q[d.value] = lo + (hi - lo) * unit(rng);
      }
      ik = solve_ik(model_, data, chain_, X_BR * X_RT, params, q).status == IkStatus::kConverged;
    }
    const bool says = map.reaches_pose(X_RT, 0.5);
    reachable += ik ? 1 : 0;
    predicted += says ? 1 : 0;
    both += ik && says ? 1 : 0;
  }
  const double base_rate = static_cast<double>(reachable) / kPoses;
  const double precision = static_cast<double>(both) / predicted;
  const double recall = static_cast<double>(both) / reachable;
  SCOPED_TRACE("reachable " + std::to_string(reachable) + ", predicted " +
               std::to_string(predicted) + ", both " + std::to_string(both));
  // Measured: 72 of the 300 reachable (24 %); the map says yes to 55, of which 46 are (precision
  // 0.84), and finds 46 of the 72 (recall 0.64: 300000 samples leave bins of reachable cells
  // unvisited). The bounds sit 2.5 to 3 binomial standard deviations below.
  EXPECT_GT(precision, 0.7);
  EXPECT_GT(precision, base_rate + 0.4);
  EXPECT_GT(recall, 0.5);
}

// Orientation bins: every orientation falls in the bin whose centre is nearest to it on the
// sphere of directions, and no rotation is further than the bin's reach from its centre: the
// direction within 20 degrees (the 64-point lattice's covering radius, measured over 100000
// random rotations: 19.4), and a bin's centre falls in its own bin.
TEST(ReachabilityMap, OrientationBinsCoverEveryRotation) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  double worst_rad = 0.0;
  for (int n = 0; n < 100000; ++n) {
    const Eigen::Matrix3d R = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng))
                                  .normalized()
                                  .matrix();
    const int bin = orientation_bin(R);
    ASSERT_GE(bin, 0);
    ASSERT_LT(bin, kOrientationBins);
    const Eigen::Matrix3d& C = orientation_bin_center(bin);
    worst_rad = std::max(worst_rad, std::acos(std::clamp(C.col(2).dot(R.col(2)), -1.0, 1.0)));
    EXPECT_EQ(orientation_bin(C), bin);
  }
  EXPECT_LT(worst_rad, 20.0 * std::numbers::pi / 180.0);
}

TEST(BasePose, ObstaclesDecideTheSide) {
  // A synthetic map: only cells 0.5-0.7 m ahead (x) and 0.2-0.4 m to the right (-y) of the base
  // at 0.8-1.0 m height are reachable, best at x = 0.6.
  ReachabilityGrid grid;
  grid.min_corner_m = Eigen::Vector3d(-1.0, -1.0, 0.0);
  grid.cell_size_m = 0.1;
  grid.cells = Eigen::Vector3i(20, 20, 20);
  ReachabilityMap map(grid, "right_torso_arm", "platform", 0, 1);
  map.add_sample(Eigen::Vector3d(0.55, -0.25, 0.85), 0.01);
  map.add_sample(Eigen::Vector3d(0.65, -0.25, 0.85), 0.02);
  map.add_sample(Eigen::Vector3d(0.55, -0.35, 0.85), 0.01);

  BasePoseQuery query;
  query.p_WGrasp = Eigen::Vector3d(2.0, 1.0, 0.85);
  query.xy_step_m = 0.05;
  query.yaw_steps = 8;  // headings in steps of 45 deg
  const BasePose free = best_base_pose(map, query);
  ASSERT_TRUE(free.found);
  EXPECT_NEAR(free.manipulability, 0.02, 1e-9);
  // The grasp must land in the best cell: 0.6-0.7 ahead, 0.2-0.3 to the right.
  const double c = std::cos(free.yaw_rad);
  const double s = std::sin(free.yaw_rad);
  const Eigen::Vector2d d(2.0 - free.x_m, 1.0 - free.y_m);
  const Eigen::Vector2d p_R(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  EXPECT_GE(p_R.x(), 0.6 - 1e-9);
  EXPECT_LE(p_R.x(), 0.7 + 1e-9);
  EXPECT_GE(p_R.y(), -0.3 - 1e-9);
  EXPECT_LE(p_R.y(), -0.2 + 1e-9);

  // Walls leave a corridor west of the grasp, where only some headings reach it.
  query.obstacles.push_back({Eigen::Vector2d(1.95, -5.0), Eigen::Vector2d(5.0, 5.0)});    // east
  query.obstacles.push_back({Eigen::Vector2d(-5.0, 1.6), Eigen::Vector2d(1.95, 5.0)});    // north
  query.obstacles.push_back({Eigen::Vector2d(-5.0, -5.0), Eigen::Vector2d(1.95, -0.2)});  // south
  query.footprint_radius_m = 0.3;
  const BasePose walled = best_base_pose(map, query);
  ASSERT_TRUE(walled.found);
  // Facing +x from (1.35, 1.25) reaches the best cell inside the corridor.
  EXPECT_NEAR(walled.manipulability, 0.02, 1e-9);
  const Eigen::Vector2d base(walled.x_m, walled.y_m);
  for (const FloorObstacle& o : query.obstacles) {
    EXPECT_GE((base.cwiseMax(o.min_W_m).cwiseMin(o.max_W_m) - base).norm(), 0.3);
  }
  const double cw = std::cos(walled.yaw_rad);
  const double sw = std::sin(walled.yaw_rad);
  const Eigen::Vector2d dw(2.0 - walled.x_m, 1.0 - walled.y_m);
  EXPECT_NEAR(map.manipulability_at(
                  Eigen::Vector3d(cw * dw.x() + sw * dw.y(), -sw * dw.x() + cw * dw.y(), 0.85)),
              0.02, 1e-9);
  // Boxed in on all sides: no pose.
  query.obstacles.push_back({Eigen::Vector2d(-5.0, -5.0), Eigen::Vector2d(1.8, 5.0)});  // west
  EXPECT_FALSE(best_base_pose(map, query).found);
}

}  // namespace
}  // namespace tandem
