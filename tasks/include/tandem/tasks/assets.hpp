#pragma once

#include <Eigen/Core>
#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>

#include "tandem/engine/triangle_mesh.hpp"
#include "tandem/engine/urdf_model.hpp"
#include "tandem/robots/reachability_map.hpp"
#include "tandem/robots/robot_model.hpp"

namespace tandem {

/// What chose the data folder.
enum class DataDirOrigin {
  kEnvironment,  ///< the TANDEM_DATA_DIR environment variable
  kInstalled,    ///< `<prefix>/share/tandem`, beside the running executable's `bin/`
  kBuildTree,    ///< the source tree tandem was built from (compiled in by CMake)
};

/// The folder that holds `robots/` and `meshes/`, and what chose it.
struct DataDir {
  std::filesystem::path path;  ///< absolute
  DataDirOrigin origin = DataDirOrigin::kBuildTree;
};

/// The rule of data_dir() on explicit inputs, for tests. `env_value` is TANDEM_DATA_DIR (nullptr
/// or "" when unset): it wins when set, used as is (made absolute against the working directory)
/// whether or not it holds any assets. Else `executable`'s `../share/tandem` (seen from its
/// folder) when that is a folder; else `build_tree`.
DataDir choose_data_dir(const char* env_value, const std::filesystem::path& executable,
                        const std::filesystem::path& build_tree);

/// The data folder of this process: choose_data_dir() on TANDEM_DATA_DIR, /proc/self/exe and the
/// source tree compiled in. Independent of the working directory; never throws.
DataDir find_data_dir();

/// find_data_dir().path.
std::filesystem::path data_dir();

/// Immutable assets (URDFs, robot models, meshes, reachability maps) loaded once per process
/// and shared by every run. Not a singleton: the command line makes one and passes it to each
/// run. Nothing is read before it is first asked for. Thread safe: one mutex guards the maps
/// (loads are serialized; a run that asks for a loaded asset only waits for the lock).
///
/// Paths are relative to the data folder, or absolute. An asset that is not there is an
/// InputError naming the path asked for, the full path tried and the data folder with what
/// chose it; a malformed file throws the loader's InputError (file:line:col).
class AssetCache {
 public:
  /// Uses find_data_dir().
  AssetCache();
  explicit AssetCache(DataDir data_dir);
  AssetCache(const AssetCache&) = delete;
  AssetCache& operator=(const AssetCache&) = delete;

  const DataDir& data_dir() const { return data_dir_; }
  /// The full path of `path`: itself when absolute, else under the data folder.
  std::filesystem::path resolve(const std::filesystem::path& path) const;

  /// A URDF read by load_urdf().
  std::shared_ptr<const UrdfModel> urdf(const std::filesystem::path& path);
  /// The RobotModel of a URDF (its cached UrdfModel) with the chains file beside it when there
  /// is one (load_robot_model()'s rule).
  std::shared_ptr<const RobotModel> robot_model(const std::filesystem::path& path);
  /// An OBJ or STL mesh read by load_mesh() with a per-axis `scale` (each scale is its own asset;
  /// a scale that is not finite and > 0 on each axis is an InputError).
  std::shared_ptr<const TriangleMesh> mesh(const std::filesystem::path& path,
                                           const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());
  /// A reachability map read by ReachabilityMap::load().
  std::shared_ptr<const ReachabilityMap> reachability_map(const std::filesystem::path& path);

  /// The reachability map of chain `chain` of the robot model at `urdf`, built in memory by
  /// build_reachability_map() from `samples` configurations drawn with a generator seeded by
  /// `seed` around the model's neutral configuration, once per process for each (urdf, chain,
  /// grid, samples, seed): an asset of the model, not of a run, and the same on every machine.
  std::shared_ptr<const ReachabilityMap> reachability_map(const std::filesystem::path& urdf,
                                                          const std::string& chain,
                                                          const ReachabilityGrid& grid,
                                                          std::uint64_t samples,
                                                          std::uint64_t seed);

  /// Number of files actually read so far (a robot model counts once besides its URDF).
  int loads() const;

 private:
  std::filesystem::path existing_file(const std::filesystem::path& path) const;

  DataDir data_dir_;
  std::mutex mutex_;  // guards the maps
  std::atomic<int> loads_ = 0;
  std::map<std::filesystem::path, std::shared_ptr<const UrdfModel>> urdfs_;
  std::map<std::filesystem::path, std::shared_ptr<const RobotModel>> robot_models_;
  std::map<std::tuple<std::filesystem::path, double, double, double>,
           std::shared_ptr<const TriangleMesh>>
      meshes_;
  std::map<std::filesystem::path, std::shared_ptr<const ReachabilityMap>> reachability_maps_;
  std::map<std::string, std::shared_ptr<const ReachabilityMap>> built_maps_;
};

}  // namespace tandem
