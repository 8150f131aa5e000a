#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "tandem/robots/robot_model.hpp"

namespace tandem {

/// A regular grid of cubic cells in the frame R of a chain's root link.
struct ReachabilityGrid {
  Eigen::Vector3d min_corner_m = Eigen::Vector3d(-0.6, -1.2, 0.2);  ///< in R
  double cell_size_m = 0.05;
  Eigen::Vector3i cells = Eigen::Vector3i(36, 48, 34);  ///< count along x, y, z

  /// Throws InputError for a non-positive cell size or cell count or a non-finite corner.
  void validate() const;
  int num_cells() const { return cells.x() * cells.y() * cells.z(); }
  /// Index of the cell holding p_R (x fastest), or -1 outside the grid.
  int cell_index(const Eigen::Vector3d& p_R) const;
  /// Centre of a cell in R.
  Eigen::Vector3d cell_center(int index) const;
};

/// The orientation bins of a 6D reachability map: the tip's z axis (its approach direction) goes
/// to the nearest of kDirectionBins directions spread evenly over the sphere (a Fibonacci
/// lattice: every direction within 20 degrees of one), and the turn of its x axis about it to one
/// of kRollBins sectors of 45 degrees; kOrientationBins = 512 in all.
inline constexpr int kDirectionBins = 64;
inline constexpr int kRollBins = 8;
inline constexpr int kOrientationBins = kDirectionBins * kRollBins;
/// The bin of a tip orientation R_RT (in the chain root frame R).
int orientation_bin(const Eigen::Matrix3d& R_RT);
/// The orientation at the centre of a bin (its direction, its sector's middle).
const Eigen::Matrix3d& orientation_bin_center(int bin);

/// Reachability map of one chain over the tip's position and orientation, as Simox's 6D maps
/// (R 2.2, Fig 2.4): per position cell of the grid the largest manipulability index
/// sqrt(det(J_v J_v^T)) [m^3] (J_v the translational rows of the chain Jacobian) among the
/// sampled configurations whose tip fell into the cell, the number of such samples, and which
/// orientation bins (orientation_bin) they reached.
///
/// File format (little-endian), version 2: 8-byte magic `TNDMRMAP`, u32 version, u64 model
/// fingerprint, u32 length + chain name, u32 length + root link name, 3 f64 min corner [m],
/// f64 cell size [m], 3 i32 cell counts, u64 sample count, u64 cell count, then f32
/// manipulability per cell, u32 hits per cell and per cell kOrientationBins / 64 u64 words of
/// reached orientation bins (bit b of word w: bin 64 w + b).
class ReachabilityMap {
 public:
  static constexpr std::uint32_t kVersion = 2;
  static constexpr int kOrientationWords = kOrientationBins / 64;

  ReachabilityMap(const ReachabilityGrid& grid, std::string chain_name, std::string root_link_name,
                  std::uint64_t model_fingerprint, std::uint64_t num_samples);

  const ReachabilityGrid& grid() const { return grid_; }
  const std::string& chain_name() const { return chain_name_; }
  const std::string& root_link_name() const { return root_link_name_; }
  std::uint64_t model_fingerprint() const { return model_fingerprint_; }
  std::uint64_t num_samples() const { return num_samples_; }

  /// Manipulability at p_R (in the chain root frame), 0 outside the grid or if never reached.
  double manipulability_at(const Eigen::Vector3d& p_R) const;
  double cell_manipulability(int index) const {
    return manipulability_[static_cast<std::size_t>(index)];
  }
  std::uint32_t cell_hits(int index) const { return hits_[static_cast<std::size_t>(index)]; }
  /// Number of cells reached by at least one sample.
  int reached_cells() const;
  /// Adds one sample: the tip position p_R and its manipulability (no orientation).
  void add_sample(const Eigen::Vector3d& p_R, double manipulability);
  /// Adds one sample: the tip pose X_RT, its orientation's bin too.
  void add_sample(const Eigen::Isometry3d& X_RT, double manipulability);
  /// Whether a sample reached the cell of X_RT's position with an orientation whose bin centre
  /// is within `tolerance_rad` of X_RT's (the angle of R_bin^T R_RT).
  bool reaches_pose(const Eigen::Isometry3d& X_RT, double tolerance_rad) const;
  /// The cell's manipulability where reaches_pose(X_RT, tolerance_rad), else 0.
  double manipulability_at_pose(const Eigen::Isometry3d& X_RT, double tolerance_rad) const;
  /// Number of orientation bins reached in a cell.
  int cell_orientations(int index) const;

  /// Writes the map (atomically); throws InputError naming the path if it cannot.
  void save(const std::filesystem::path& path) const;
  /// Reads a map; throws InputError naming the file for a missing file, a wrong magic, another
  /// version, or a truncated or over-long file.
  static ReachabilityMap load(const std::filesystem::path& path);

 private:
  ReachabilityGrid grid_;
  std::string chain_name_;
  std::string root_link_name_;
  std::uint64_t model_fingerprint_ = 0;
  std::uint64_t num_samples_ = 0;
  std::vector<float> manipulability_;
  std::vector<std::uint32_t> hits_;
  std::vector<std::uint64_t> orientations_;  // kOrientationWords per cell
};

/// Samples num_samples configurations of the chain dofs uniformly inside their limits (the
/// other dofs keep q_rest, size num_dofs), and records the tip pose in the chain root frame
/// with its manipulability. Randomness only from rng.
ReachabilityMap build_reachability_map(const RobotModel& model, const KinematicChain& chain,
                                       const ReachabilityGrid& grid, std::uint64_t num_samples,
                                       const Eigen::Ref<const Eigen::VectorXd>& q_rest,
                                       std::mt19937_64& rng);

/// Loads the map at `path` if it was built for this model (fingerprint), chain, grid and sample
/// count; otherwise builds it with a generator seeded by `seed` and saves it there. A file that
/// is corrupt (bad magic, version, truncated) is an InputError, not silently replaced.
ReachabilityMap load_or_build_reachability_map(const std::filesystem::path& path,
                                               const RobotModel& model, const KinematicChain& chain,
                                               const ReachabilityGrid& grid,
                                               std::uint64_t num_samples, std::uint64_t seed);

/// An axis-aligned box on the floor that the robot base must not overlap, in W [m].
struct FloorObstacle {
  Eigen::Vector2d min_W_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d max_W_m = Eigen::Vector2d::Zero();
};

/// Search for a base pose that reaches a grasp point.
struct BasePoseQuery {
  Eigen::Vector3d p_WGrasp = Eigen::Vector3d::Zero();  ///< grasp point in W [m]
  double search_radius_m = 1.5;     ///< base positions within this distance of the grasp (xy)
  double xy_step_m = 0.05;          ///< spacing of candidate base positions
  int yaw_steps = 72;               ///< candidate headings over [-pi, pi)
  double footprint_radius_m = 0.4;  ///< the base is a disc of this radius on the floor
  double min_manipulability = 0.0;  ///< cells at or below this do not count as reachable
  std::vector<FloorObstacle> obstacles;
  /// Further conditions on a candidate (x, y, yaw) of the chain root frame R in W (the robot must
  /// stay behind the object it will push, clear of a rotated footprint); empty: none.
  std::function<bool(double x_m, double y_m, double yaw_rad)> admissible;

  /// Throws InputError for non-positive radius, step or yaw count, or an inverted obstacle.
  void validate() const;
};

/// Result of best_base_pose(): the chain root frame R at (x, y, yaw) in W, i.e. X_WR =
/// Trans(x, y, 0) Rz(yaw), and the manipulability there.
struct BasePose {
  bool found = false;
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
  double manipulability = 0.0;
};

/// The collision-free base pose with the largest map manipulability at the grasp point (R 2.2:
/// "maximal manipulability without violating collision constraints"). found = false if no
/// candidate reaches the grasp.
BasePose best_base_pose(const ReachabilityMap& map, const BasePoseQuery& query);

/// One hand of a multi-hand grasp: the map of its chain and its grasp point in W [m], and, when
/// `orientation` is set, the hand's orientation there (the tip frame's, in W): the map must then
/// have reached it within `orientation_tolerance_rad` too.
struct GraspTarget {
  const ReachabilityMap* map = nullptr;
  Eigen::Vector3d p_WGrasp = Eigen::Vector3d::Zero();
  bool orientation = false;
  Eigen::Matrix3d R_WGrasp = Eigen::Matrix3d::Identity();
  double orientation_tolerance_rad = 0.5;
};

/// The collision-free, admissible base poses (chain root frames R in W; every map's chain
/// roots at the same link) from which every target's hand reaches its grasp point (and, where
/// the target says so, its orientation), ranked by
/// their smallest map manipulability over the targets, best first, at most `max_count` of them
/// (R 2.2: a one- or two-handed grasp, "maximal manipulability without violating collision
/// constraints"). The search centres on query.p_WGrasp (its z is ignored); a candidate's z in R
/// is each grasp point's z in W less `root_height_m`, the height of R above W's floor.
std::vector<BasePose> ranked_base_poses(const std::vector<GraspTarget>& targets,
                                        const BasePoseQuery& query, double root_height_m,
                                        int max_count);

}  // namespace tandem
