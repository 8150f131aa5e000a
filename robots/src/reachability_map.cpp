#include "tandem/robots/reachability_map.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <string>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/atomic_file.hpp"
#include "tandem/robots/kinematics.hpp"
#include "tandem/robots/robot_data.hpp"

static_assert(std::endian::native == std::endian::little,
              "reachability map files are little-endian; add byte swapping for this host");

namespace tandem {
namespace {

constexpr char kMagic[8] = {'T', 'N', 'D', 'M', 'R', 'M', 'A', 'P'};

class Writer {
 public:
  template <typename T>
  void put(const T& value) {
    const auto* bytes = reinterpret_cast<const char*>(&value);
    out_.append(bytes, sizeof(T));
  }
  void put_string(const std::string& text) {
    put(static_cast<std::uint32_t>(text.size()));
    out_.append(text);
  }
  void put_raw(const void* data, std::size_t size) {
    out_.append(static_cast<const char*>(data), size);
  }
  const std::string& bytes() const { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(const std::string& bytes, const std::filesystem::path& path)
      : bytes_(bytes), path_(path.string()) {}
  void need(std::size_t size, const char* what) const {
    if (bytes_.size() - offset_ < size) {
      throw InputError(path_ + ": reachability map truncated at byte " +
                       std::to_string(bytes_.size()) + " while reading " + what + " (needs " +
                       std::to_string(offset_ + size) + " bytes)");
    }
  }
  template <typename T>
  T get(const char* what) {
    need(sizeof(T), what);
    T value;
    std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }
  std::string get_string(const char* what) {
    const auto size = get<std::uint32_t>(what);
    need(size, what);
    std::string text = bytes_.substr(offset_, size);
    offset_ += size;
    return text;
  }
  void get_raw(void* data, std::size_t size, const char* what) {
    need(size, what);
    std::memcpy(data, bytes_.data() + offset_, size);
    offset_ += size;
  }
  std::size_t remaining() const { return bytes_.size() - offset_; }
  const std::string& path() const { return path_; }

 private:
  const std::string& bytes_;
  std::string path_;
  std::size_t offset_ = 0;
};

// The orientation bins' directions (a Fibonacci lattice on the sphere), a frame (u, v, d) for
// each to measure the roll in, and the centre orientation of every bin.
struct OrientationBins {
  std::array<Eigen::Vector3d, kDirectionBins> d;
  std::array<Eigen::Vector3d, kDirectionBins> u;
  std::array<Eigen::Vector3d, kDirectionBins> v;
  std::array<Eigen::Matrix3d, kOrientationBins> centre;

  OrientationBins() {
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (int k = 0; k < kDirectionBins; ++k) {
      const double z = 1.0 - (2.0 * k + 1.0) / kDirectionBins;
      const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
      const double phi = golden * k;
      const auto i = static_cast<std::size_t>(k);
      d[i] = Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
      const Eigen::Vector3d helper =
          std::abs(d[i].z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
      u[i] = helper.cross(d[i]).normalized();
      v[i] = d[i].cross(u[i]);
      for (int s = 0; s < kRollBins; ++s) {
        const double roll = -std::numbers::pi + (s + 0.5) * 2.0 * std::numbers::pi / kRollBins;
        Eigen::Matrix3d R;
        R.col(0) = std::cos(roll) * u[i] + std::sin(roll) * v[i];
        R.col(2) = d[i];
        R.col(1) = R.col(2).cross(R.col(0));
        centre[static_cast<std::size_t>(k * kRollBins + s)] = R;
      }
    }
  }
};

const OrientationBins& orientation_bins() {
  static const OrientationBins bins;
  return bins;
}

double manipulability_index(const Eigen::Ref<const Eigen::MatrixXd>& J) {
  const Eigen::Matrix3d JJt = J.topRows<3>() * J.topRows<3>().transpose();
  return std::sqrt(std::max(JJt.determinant(), 0.0));
}

}  // namespace

int orientation_bin(const Eigen::Matrix3d& R_RT) {
  const OrientationBins& bins = orientation_bins();
  const Eigen::Vector3d z = R_RT.col(2);
  int best = 0;
  double best_dot = -2.0;
  for (int k = 0; k < kDirectionBins; ++k) {
    const double dot = bins.d[static_cast<std::size_t>(k)].dot(z);
    if (dot > best_dot) {
      best_dot = dot;
      best = k;
    }
  }
  const auto i = static_cast<std::size_t>(best);
  const Eigen::Vector3d x = R_RT.col(0);
  const double roll = std::atan2(x.dot(bins.v[i]), x.dot(bins.u[i]));
  const int sector = std::clamp(static_cast<int>(std::floor((roll + std::numbers::pi) /
                                                            (2.0 * std::numbers::pi) * kRollBins)),
                                0, kRollBins - 1);
  return best * kRollBins + sector;
}

const Eigen::Matrix3d& orientation_bin_center(int bin) {
  if (bin < 0 || bin >= kOrientationBins) {
    throw InputError("orientation_bin_center: bin " + std::to_string(bin) + " is not in [0, " +
                     std::to_string(kOrientationBins) + ")");
  }
  return orientation_bins().centre[static_cast<std::size_t>(bin)];
}

void ReachabilityGrid::validate() const {
  if (!(cell_size_m > 0.0) || !std::isfinite(cell_size_m) || !min_corner_m.allFinite() ||
      (cells.array() <= 0).any()) {
    throw InputError(
        "ReachabilityGrid: needs cell_size_m > 0, positive cell counts and a finite "
        "corner, got cell size " +
        std::to_string(cell_size_m) + " m and cells " + std::to_string(cells.x()) + " x " +
        std::to_string(cells.y()) + " x " + std::to_string(cells.z()));
  }
  if (static_cast<long long>(cells.x()) * cells.y() * cells.z() > (1LL << 28)) {
    throw InputError("ReachabilityGrid: more than 2^28 cells");
  }
}

int ReachabilityGrid::cell_index(const Eigen::Vector3d& p_R) const {
  const Eigen::Vector3d u = (p_R - min_corner_m) / cell_size_m;
  int index[3];
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor(u[a]);
    if (!(f >= 0.0) || f >= cells[a]) {
      return -1;
    }
    index[a] = static_cast<int>(f);
  }
  return index[0] + cells.x() * (index[1] + cells.y() * index[2]);
}

Eigen::Vector3d ReachabilityGrid::cell_center(int index) const {
  const int ix = index % cells.x();
  const int iy = (index / cells.x()) % cells.y();
  const int iz = index / (cells.x() * cells.y());
  return min_corner_m + cell_size_m * Eigen::Vector3d(ix + 0.5, iy + 0.5, iz + 0.5);
}

ReachabilityMap::ReachabilityMap(const ReachabilityGrid& grid, std::string chain_name,
                                 std::string root_link_name, std::uint64_t model_fingerprint,
                                 std::uint64_t num_samples)
    : grid_(grid),
      chain_name_(std::move(chain_name)),
      root_link_name_(std::move(root_link_name)),
      model_fingerprint_(model_fingerprint),
      num_samples_(num_samples) {
  grid_.validate();
  manipulability_.assign(static_cast<std::size_t>(grid_.num_cells()), 0.0F);
  hits_.assign(static_cast<std::size_t>(grid_.num_cells()), 0U);
  orientations_.assign(static_cast<std::size_t>(grid_.num_cells()) * kOrientationWords, 0U);
}

double ReachabilityMap::manipulability_at(const Eigen::Vector3d& p_R) const {
  const int index = grid_.cell_index(p_R);
  return index < 0 ? 0.0 : manipulability_[static_cast<std::size_t>(index)];
}

int ReachabilityMap::reached_cells() const {
  int count = 0;
  for (std::uint32_t h : hits_) {
    count += h > 0 ? 1 : 0;
  }
  return count;
}

void ReachabilityMap::add_sample(const Eigen::Vector3d& p_R, double manipulability) {
  const int index = grid_.cell_index(p_R);
  if (index < 0) {
    return;
  }
  const auto i = static_cast<std::size_t>(index);
  hits_[i] += 1;
  manipulability_[i] = std::max(manipulability_[i], static_cast<float>(manipulability));
}

void ReachabilityMap::add_sample(const Eigen::Isometry3d& X_RT, double manipulability) {
  const int index = grid_.cell_index(X_RT.translation());
  if (index < 0) {
    return;
  }
  add_sample(Eigen::Vector3d(X_RT.translation()), manipulability);
  const int bin = orientation_bin(X_RT.linear());
  orientations_[static_cast<std::size_t>(index) * kOrientationWords +
                static_cast<std::size_t>(bin / 64)] |= std::uint64_t{1} << (bin % 64);
}

bool ReachabilityMap::reaches_pose(const Eigen::Isometry3d& X_RT, double tolerance_rad) const {
  const int index = grid_.cell_index(X_RT.translation());
  if (index < 0 || hits_[static_cast<std::size_t>(index)] == 0) {
    return false;
  }
  // angle(R_bin^T R) <= tolerance  <=>  (trace(R_bin^T R) - 1) / 2 >= cos(tolerance).
  const double min_cos = std::cos(std::min(tolerance_rad, std::numbers::pi));
  const Eigen::Matrix3d& R = X_RT.linear();
  const OrientationBins& bins = orientation_bins();
  for (int w = 0; w < kOrientationWords; ++w) {
    std::uint64_t bits = orientations_[static_cast<std::size_t>(index) * kOrientationWords +
                                       static_cast<std::size_t>(w)];
    while (bits != 0) {
      const int bin = 64 * w + std::countr_zero(bits);
      bits &= bits - 1;
      const double trace = bins.centre[static_cast<std::size_t>(bin)].cwiseProduct(R).sum();
      if (0.5 * (trace - 1.0) >= min_cos) return true;
    }
  }
  return false;
}

double ReachabilityMap::manipulability_at_pose(const Eigen::Isometry3d& X_RT,
                                               double tolerance_rad) const {
  return reaches_pose(X_RT, tolerance_rad) ? manipulability_at(X_RT.translation()) : 0.0;
}

int ReachabilityMap::cell_orientations(int index) const {
  int count = 0;
  for (int w = 0; w < kOrientationWords; ++w) {
    count += std::popcount(orientations_[static_cast<std::size_t>(index) * kOrientationWords +
                                         static_cast<std::size_t>(w)]);
  }
  return count;
}

void ReachabilityMap::save(const std::filesystem::path& path) const {
  Writer w;
  w.put_raw(kMagic, sizeof kMagic);
  w.put(kVersion);
  w.put(model_fingerprint_);
  w.put_string(chain_name_);
  w.put_string(root_link_name_);
  for (int a = 0; a < 3; ++a) {
    w.put(grid_.min_corner_m[a]);
  }
  w.put(grid_.cell_size_m);
  for (int a = 0; a < 3; ++a) {
    w.put(static_cast<std::int32_t>(grid_.cells[a]));
  }
  w.put(num_samples_);
  w.put(static_cast<std::uint64_t>(manipulability_.size()));
  w.put_raw(manipulability_.data(), manipulability_.size() * sizeof(float));
  w.put_raw(hits_.data(), hits_.size() * sizeof(std::uint32_t));
  w.put_raw(orientations_.data(), orientations_.size() * sizeof(std::uint64_t));
  write_file_atomically(path, w.bytes());
}

ReachabilityMap ReachabilityMap::load(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path.string() + ": cannot open reachability map");
  }
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Reader r(bytes, path);
  char magic[8];
  r.get_raw(magic, sizeof magic, "the magic");
  if (std::memcmp(magic, kMagic, sizeof magic) != 0) {
    throw InputError(path.string() +
                     ": not a tandem reachability map (expected magic 'TNDMRMAP' at byte 0)");
  }
  const auto version = r.get<std::uint32_t>("the version");
  if (version != kVersion) {
    throw InputError(path.string() + ": reachability map version " + std::to_string(version) +
                     ", expected version " + std::to_string(kVersion));
  }
  const auto fingerprint = r.get<std::uint64_t>("the model fingerprint");
  std::string chain = r.get_string("the chain name");
  std::string root = r.get_string("the root link name");
  ReachabilityGrid grid;
  for (int a = 0; a < 3; ++a) {
    grid.min_corner_m[a] = r.get<double>("the grid");
  }
  grid.cell_size_m = r.get<double>("the grid");
  for (int a = 0; a < 3; ++a) {
    grid.cells[a] = r.get<std::int32_t>("the grid");
  }
  const auto samples = r.get<std::uint64_t>("the sample count");
  const auto count = r.get<std::uint64_t>("the cell count");
  try {
    grid.validate();
  } catch (const InputError& e) {
    throw InputError(path.string() + ": bad grid in reachability map: " + e.what());
  }
  if (count != static_cast<std::uint64_t>(grid.num_cells())) {
    throw InputError(path.string() + ": reachability map has " + std::to_string(count) +
                     " cells, its grid has " + std::to_string(grid.num_cells()));
  }
  ReachabilityMap map(grid, std::move(chain), std::move(root), fingerprint, samples);
  r.get_raw(map.manipulability_.data(), map.manipulability_.size() * sizeof(float),
            "the manipulability data");
  r.get_raw(map.hits_.data(), map.hits_.size() * sizeof(std::uint32_t), "the hit counts");
  r.get_raw(map.orientations_.data(), map.orientations_.size() * sizeof(std::uint64_t),
            "the orientation bins");
  if (r.remaining() != 0) {
    throw InputError(path.string() + ": " + std::to_string(r.remaining()) +
                     " unexpected bytes after the reachability map data");
  }
  return map;
}

ReachabilityMap build_reachability_map(const RobotModel& model, const KinematicChain& chain,
                                       const ReachabilityGrid& grid, std::uint64_t num_samples,
                                       const Eigen::Ref<const Eigen::VectorXd>& q_rest,
                                       std::mt19937_64& rng) {
  if (q_rest.size() != model.num_dofs()) {
    throw InputError("build_reachability_map: robot '" + model.name() + "' has " +
                     std::to_string(model.num_dofs()) + " dofs, got q_rest of size " +
                     std::to_string(q_rest.size()));
  }
  for (const DofIndex d : chain.dofs) {
    const int dof = d.value;
    if (!std::isfinite(model.lower_limits()[dof]) || !std::isfinite(model.upper_limits()[dof])) {
      throw InputError("build_reachability_map: chain '" + chain.name + "' dof '" +
                       model.dof(d).joint_name + "' has no finite limits to sample");
    }
  }
  ReachabilityMap map(grid, chain.name, model.link(chain.root_link).name, model.fingerprint(),
                      num_samples);
  RobotData data(model);
  Eigen::VectorXd q = q_rest;
  Matrix6Xd J(6, chain.num_dofs());
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto root = static_cast<std::size_t>(chain.root_link.value);
  const auto tip = static_cast<std::size_t>(chain.tip_link.value);
  for (std::uint64_t s = 0; s < num_samples; ++s) {
    for (const DofIndex d : chain.dofs) {
      const int dof = d.value;
      const double lo = model.lower_limits()[dof];
      const double hi = model.upper_limits()[dof];
      q[dof] = lo + (hi - lo) * unit(rng);
    }
    forward_kinematics(model, data, q, chain);
    chain_jacobian(model, data, chain, J);
    // The Jacobian is in B; manipulability is invariant to the frame's rotation.
    Eigen::Isometry3d X_RT = Eigen::Isometry3d::Identity();
    X_RT.linear() = data.R_BL[root].transpose() * data.R_BL[tip];
    X_RT.translation() = data.R_BL[root].transpose() * (data.p_BL[tip] - data.p_BL[root]);
    map.add_sample(X_RT, manipulability_index(J));
  }
  return map;
}

ReachabilityMap load_or_build_reachability_map(const std::filesystem::path& path,
                                               const RobotModel& model, const KinematicChain& chain,
                                               const ReachabilityGrid& grid,
                                               std::uint64_t num_samples, std::uint64_t seed) {
  if (std::filesystem::exists(path)) {
    ReachabilityMap map = ReachabilityMap::load(path);
    const ReachabilityGrid& g = map.grid();
    const bool same = map.model_fingerprint() == model.fingerprint() &&
                      map.chain_name() == chain.name && map.num_samples() == num_samples &&
                      g.min_corner_m == grid.min_corner_m && g.cell_size_m == grid.cell_size_m &&
                      g.cells == grid.cells;
    if (same) {
      return map;
    }
  }
  std::mt19937_64 rng(seed);
  ReachabilityMap map =
      build_reachability_map(model, chain, grid, num_samples, model.neutral_configuration(), rng);
  map.save(path);
  return map;
}

void BasePoseQuery::validate() const {
  if (!(search_radius_m > 0.0) || !(xy_step_m > 0.0) || yaw_steps <= 0 ||
      !(footprint_radius_m >= 0.0) || !p_WGrasp.allFinite()) {
    throw InputError(
        "BasePoseQuery: needs search_radius_m > 0, xy_step_m > 0, yaw_steps > 0, "
        "footprint_radius_m >= 0 and a finite grasp point");
  }
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if ((obstacles[i].min_W_m.array() > obstacles[i].max_W_m.array()).any()) {
      throw InputError("BasePoseQuery: obstacle " + std::to_string(i) +
                       " has min_W_m above max_W_m");
    }
  }
}

namespace {

// Calls visit(x, y, yaw) for every collision-free, admissible candidate of the query.
template <class Visit>
void for_each_base_candidate(const BasePoseQuery& query, Visit&& visit) {
  query.validate();
  const int steps = static_cast<int>(std::floor(query.search_radius_m / query.xy_step_m));
  const Eigen::Vector2d g(query.p_WGrasp.x(), query.p_WGrasp.y());
  for (int ix = -steps; ix <= steps; ++ix) {
    for (int iy = -steps; iy <= steps; ++iy) {
      const Eigen::Vector2d base = g + query.xy_step_m * Eigen::Vector2d(ix, iy);
      if ((base - g).norm() > query.search_radius_m) {
        continue;
      }
      bool collides = false;
      for (const FloorObstacle& o : query.obstacles) {
        const Eigen::Vector2d nearest = base.cwiseMax(o.min_W_m).cwiseMin(o.max_W_m);
        if ((nearest - base).norm() < query.footprint_radius_m) {
          collides = true;
          break;
        }
      }
      if (collides) {
        continue;
      }
      for (int k = 0; k < query.yaw_steps; ++k) {
        const double yaw = -std::numbers::pi + 2.0 * std::numbers::pi * k / query.yaw_steps;
        if (query.admissible && !query.admissible(base.x(), base.y(), yaw)) continue;
        visit(base.x(), base.y(), yaw);
      }
    }
  }
}

// The grasp point p_W in the frame R at (x, y, yaw), R's origin `height_m` above the floor.
Eigen::Vector3d in_root_frame(const Eigen::Vector3d& p_W, double x, double y, double yaw,
                              double height_m) {
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  const Eigen::Vector3d d(p_W.x() - x, p_W.y() - y, p_W.z() - height_m);
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z()};
}

}  // namespace

BasePose best_base_pose(const ReachabilityMap& map, const BasePoseQuery& query) {
  BasePose best;
  for_each_base_candidate(query, [&](double x, double y, double yaw) {
    const double m = map.manipulability_at(in_root_frame(query.p_WGrasp, x, y, yaw, 0.0));
    if (m > query.min_manipulability && m > best.manipulability) {
      best = BasePose{true, x, y, yaw, m};
    }
  });
  return best;
}

std::vector<BasePose> ranked_base_poses(const std::vector<GraspTarget>& targets,
                                        const BasePoseQuery& query, double root_height_m,
                                        int max_count) {
  if (targets.empty() || max_count < 1) {
    throw InputError("ranked_base_poses: needs at least one target and max_count >= 1");
  }
  for (const GraspTarget& t : targets) {
    if (t.map == nullptr) throw InputError("ranked_base_poses: a target without a map");
  }
  std::vector<BasePose> found;
  for_each_base_candidate(query, [&](double x, double y, double yaw) {
    double m = std::numeric_limits<double>::infinity();
    for (const GraspTarget& t : targets) {
      const Eigen::Vector3d p_R = in_root_frame(t.p_WGrasp, x, y, yaw, root_height_m);
      if (t.orientation) {
        Eigen::Isometry3d X_RT = Eigen::Isometry3d::Identity();
        X_RT.translation() = p_R;
        X_RT.linear() =
            Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * t.R_WGrasp;
        m = std::min(m, t.map->manipulability_at_pose(X_RT, t.orientation_tolerance_rad));
      } else {
        m = std::min(m, t.map->manipulability_at(p_R));
      }
      if (!(m > query.min_manipulability)) break;
    }
    if (m > query.min_manipulability) found.push_back(BasePose{true, x, y, yaw, m});
  });
  // Best first; ties keep the search order (x, then y, then yaw), so the ranking is deterministic.
  std::stable_sort(found.begin(), found.end(), [](const BasePose& a, const BasePose& b) {
    return a.manipulability > b.manipulability;
  });
  if (found.size() > static_cast<std::size_t>(max_count))
    found.resize(static_cast<std::size_t>(max_count));
  return found;
}

}  // namespace tandem
