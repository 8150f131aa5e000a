#include "tandem/tasks/assets.hpp"

#include <cstdlib>
#include <random>
#include <sstream>
#include <system_error>
#include <utility>

#include "tandem/core/format.hpp"
#include "tandem/core/input_error.hpp"

#ifndef TANDEM_BUILD_DATA_DIR
#error "TANDEM_BUILD_DATA_DIR (the source tree holding robots/ and meshes/) must be defined"
#endif

namespace tandem {

namespace fs = std::filesystem;

namespace {

// The folder of the running executable's `bin/` sibling `share/tandem`, as installed.
fs::path installed_data_dir(const fs::path& executable) {
  return (executable.parent_path() / ".." / "share" / "tandem").lexically_normal();
}

std::string origin_clause(const DataDir& dir) {
  std::string folder = "the data folder " + dir.path.string();
  switch (dir.origin) {
    case DataDirOrigin::kEnvironment:
      return folder + " was chosen by TANDEM_DATA_DIR";
    case DataDirOrigin::kInstalled:
      return folder + " is the installed one (share/tandem beside bin/); set TANDEM_DATA_DIR to " +
             "choose another";
    case DataDirOrigin::kBuildTree:
      return folder + " is the source tree tandem was built from; set TANDEM_DATA_DIR to " +
             "choose another";
  }
  return folder;
}

}  // namespace

DataDir choose_data_dir(const char* env_value, const fs::path& executable,
                        const fs::path& build_tree) {
  if (env_value != nullptr && env_value[0] != '\0') {
    std::error_code ec;
    fs::path path = fs::absolute(fs::path(env_value), ec);
    if (ec) path = fs::path(env_value);
    return {path.lexically_normal(), DataDirOrigin::kEnvironment};
  }
  if (!executable.empty()) {
    const fs::path installed = installed_data_dir(executable);
    std::error_code ec;
    if (fs::is_directory(installed, ec)) return {installed, DataDirOrigin::kInstalled};
  }
  return {build_tree.lexically_normal(), DataDirOrigin::kBuildTree};
}

DataDir find_data_dir() {
  std::error_code ec;
  fs::path executable = fs::read_symlink("/proc/self/exe", ec);
  if (ec) executable.clear();
  return choose_data_dir(std::getenv("TANDEM_DATA_DIR"), executable,
                         fs::path(TANDEM_BUILD_DATA_DIR));
}

fs::path data_dir() { return find_data_dir().path; }

AssetCache::AssetCache() : AssetCache(find_data_dir()) {}

AssetCache::AssetCache(DataDir data_dir) : data_dir_(std::move(data_dir)) {}

fs::path AssetCache::resolve(const fs::path& path) const {
  if (path.is_absolute()) return path.lexically_normal();
  return (data_dir_.path / path).lexically_normal();
}

fs::path AssetCache::existing_file(const fs::path& path) const {
  fs::path full = resolve(path);
  std::error_code ec;
  if (fs::exists(full, ec)) return full;
  if (path.is_absolute()) {
    throw InputError("asset '" + path.string() + "' not found: no file " + full.string() +
                     " (an absolute path, not looked up in the data folder)");
  }
  throw InputError("asset '" + path.string() + "' not found: no file " + full.string() + "; " +
                   origin_clause(data_dir_));
}

std::shared_ptr<const UrdfModel> AssetCache::urdf(const fs::path& path) {
  const fs::path key = resolve(path);
  const std::lock_guard<std::mutex> lock(mutex_);
  if (const auto it = urdfs_.find(key); it != urdfs_.end()) return it->second;
  auto model = std::make_shared<const UrdfModel>(load_urdf(existing_file(path)));
  ++loads_;
  urdfs_.emplace(key, model);
  return model;
}

std::shared_ptr<const RobotModel> AssetCache::robot_model(const fs::path& path) {
  const fs::path key = resolve(path);
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (const auto it = robot_models_.find(key); it != robot_models_.end()) return it->second;
  }
  // Outside the lock: urdf() takes it itself.
  const std::shared_ptr<const UrdfModel> description = urdf(path);
  const std::lock_guard<std::mutex> lock(mutex_);
  if (const auto it = robot_models_.find(key); it != robot_models_.end()) return it->second;
  const fs::path chains = chains_path_for(key);
  std::vector<ChainSpec> specs;
  std::error_code ec;
  if (fs::exists(chains, ec)) specs = load_chain_specs(chains);
  auto model = std::make_shared<const RobotModel>(*description, specs);
  ++loads_;
  robot_models_.emplace(key, model);
  return model;
}

std::shared_ptr<const TriangleMesh> AssetCache::mesh(const fs::path& path,
                                                     const Eigen::Vector3d& scale) {
  if (!scale.allFinite() || scale.minCoeff() <= 0.0) {
    throw InputError(
        "mesh '" + path.string() + "': scale must be finite and > 0 on each axis, got " +
        format_double(scale.x()) + " " + format_double(scale.y()) + " " + format_double(scale.z()));
  }
  const auto key = std::make_tuple(resolve(path), scale.x(), scale.y(), scale.z());
  const std::lock_guard<std::mutex> lock(mutex_);
  if (const auto it = meshes_.find(key); it != meshes_.end()) return it->second;
  std::shared_ptr<const TriangleMesh> loaded = load_mesh(existing_file(path), scale);
  ++loads_;
  meshes_.emplace(key, loaded);
  return loaded;
}

std::shared_ptr<const ReachabilityMap> AssetCache::reachability_map(const fs::path& path) {
  const fs::path key = resolve(path);
  const std::lock_guard<std::mutex> lock(mutex_);
  if (const auto it = reachability_maps_.find(key); it != reachability_maps_.end()) {
    return it->second;
  }
  auto map = std::make_shared<const ReachabilityMap>(ReachabilityMap::load(existing_file(path)));
  ++loads_;
  reachability_maps_.emplace(key, map);
  return map;
}

std::shared_ptr<const ReachabilityMap> AssetCache::reachability_map(const fs::path& urdf,
                                                                    const std::string& chain,
                                                                    const ReachabilityGrid& grid,
                                                                    std::uint64_t samples,
                                                                    std::uint64_t seed) {
  grid.validate();
  const std::shared_ptr<const RobotModel> model = robot_model(urdf);
  const KinematicChain& kinematic_chain = model->chain(chain);
  std::ostringstream key;
  key.precision(17);
  key << resolve(urdf).string() << '|' << chain << '|' << grid.min_corner_m.transpose() << '|'
      << grid.cell_size_m << '|' << grid.cells.transpose() << '|' << samples << '|' << seed;
  const std::lock_guard<std::mutex> lock(mutex_);
  if (const auto it = built_maps_.find(key.str()); it != built_maps_.end()) return it->second;
  std::mt19937_64 rng(seed);
  auto map = std::make_shared<const ReachabilityMap>(build_reachability_map(
      *model, kinematic_chain, grid, samples, model->neutral_configuration(), rng));
  built_maps_.emplace(key.str(), map);
  return map;
}

int AssetCache::loads() const { return loads_.load(); }

}  // namespace tandem
