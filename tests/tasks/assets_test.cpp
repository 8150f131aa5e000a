#include "tandem/tasks/assets.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <thread>

#include "input_error_message.hpp"

namespace tandem {
namespace {

namespace fs = std::filesystem;
using test::message_of;

const fs::path kSource(TANDEM_SOURCE_DIR);
constexpr const char* kLwr = "robots/lwr/lwr.urdf";

// Sets (or, with nullptr, unsets) an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = std::string(old);
    if (value != nullptr) {
      setenv(name, value, 1);
    } else {
      unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (old_) {
      setenv(name_, old_->c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

// A fresh empty folder, removed with its contents at the end of the scope.
class TempDir {
 public:
  explicit TempDir(const std::string& tag)
      : path_(fs::temp_directory_path() /
              ("tandem_assets_test_" + tag + "_" + std::to_string(getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

TEST(AssetCache, LoadsAUrdfOnceForTwoRequestsAndSharesIt) {
  AssetCache cache(DataDir{kSource, DataDirOrigin::kBuildTree});
  EXPECT_EQ(cache.loads(), 0);
  const auto first = cache.urdf(kLwr);
  const auto second = cache.urdf(kLwr);
  EXPECT_EQ(cache.loads(), 1);
  EXPECT_EQ(first.get(), second.get());
  EXPECT_EQ(first->name, "lwr");
  // The same file by an absolute or a roundabout path is the same asset.
  EXPECT_EQ(cache.urdf(kSource / kLwr).get(), first.get());
  EXPECT_EQ(cache.urdf("robots/lwr/../lwr/lwr.urdf").get(), first.get());
  EXPECT_EQ(cache.loads(), 1);
}

TEST(AssetCache, RobotModelReusesTheCachedUrdfAndReadsItsChains) {
  AssetCache cache(DataDir{kSource, DataDirOrigin::kBuildTree});
  const auto urdf = cache.urdf(kLwr);
  const auto model = cache.robot_model(kLwr);
  EXPECT_EQ(cache.robot_model(kLwr).get(), model.get());
  EXPECT_EQ(cache.loads(), 2);  // the URDF once, the model built from it once
  EXPECT_EQ(model->num_dofs(), 7);
  EXPECT_NE(model->find_chain("arm"), nullptr);  // from lwr.chains.toml beside the URDF
}

TEST(AssetCache, EachMeshScaleIsItsOwnAsset) {
  AssetCache cache(DataDir{kSource, DataDirOrigin::kBuildTree});
  const auto unit = cache.mesh("meshes/box.obj");
  EXPECT_EQ(cache.mesh("meshes/box.obj").get(), unit.get());
  const auto doubled = cache.mesh("meshes/box.obj", Eigen::Vector3d(2.0, 2.0, 2.0));
  EXPECT_NE(doubled.get(), unit.get());
  EXPECT_EQ(cache.loads(), 2);
  // Scaling by 2 is exact in binary floating point, so the bounds double exactly.
  const MeshStats a = mesh_stats(*unit);
  const MeshStats b = mesh_stats(*doubled);
  EXPECT_EQ(b.max_m, 2.0 * a.max_m);
  EXPECT_EQ(b.min_m, 2.0 * a.min_m);
}

TEST(AssetCache, ABadMeshScaleIsAnInputError) {
  AssetCache cache(DataDir{kSource, DataDirOrigin::kBuildTree});
  EXPECT_EQ(message_of([&] { cache.mesh("meshes/box.obj", Eigen::Vector3d(1.0, 0.0, 1.0)); }),
            "mesh 'meshes/box.obj': scale must be finite and > 0 on each axis, got 1 0 1");
  EXPECT_EQ(cache.loads(), 0);
}

TEST(AssetCache, LoadsAReachabilityMapOnce) {
  const TempDir dir("rmap");
  AssetCache cache(DataDir{dir.path(), DataDirOrigin::kEnvironment});
  const auto model = cache.robot_model(kSource / kLwr);
  const KinematicChain& chain = model->chain("arm");
  ReachabilityGrid grid;
  grid.min_corner_m = Eigen::Vector3d(-1.0, -1.0, -0.5);
  grid.cell_size_m = 0.25;
  grid.cells = Eigen::Vector3i(8, 8, 8);
  std::mt19937_64 rng(7);
  const ReachabilityMap built =
      build_reachability_map(*model, chain, grid, 200, model->neutral_configuration(), rng);
  built.save(dir.path() / "lwr_arm.rmap");

  const auto loaded = cache.reachability_map("lwr_arm.rmap");
  EXPECT_EQ(cache.reachability_map("lwr_arm.rmap").get(), loaded.get());
  EXPECT_EQ(cache.loads(), 3);  // URDF, model, map
  EXPECT_EQ(loaded->chain_name(), "arm");
  EXPECT_EQ(loaded->model_fingerprint(), model->fingerprint());
  EXPECT_EQ(loaded->reached_cells(), built.reached_cells());
}

TEST(AssetCache, ConcurrentRequestsLoadOnce) {
  AssetCache cache(DataDir{kSource, DataDirOrigin::kBuildTree});
  std::shared_ptr<const UrdfModel> a;
  std::shared_ptr<const UrdfModel> b;
  std::thread first([&] { a = cache.urdf(kLwr); });
  std::thread second([&] { b = cache.urdf(kLwr); });
  first.join();
  second.join();
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(cache.loads(), 1);
}

TEST(AssetCache, EmptyDataDirFromTheEnvironmentNamesTheMissingFileAndWhy) {
  const TempDir dir("empty");
  const ScopedEnv env("TANDEM_DATA_DIR", dir.path().c_str());
  EXPECT_EQ(data_dir(), dir.path());
  AssetCache cache;  // loads nothing yet, so an empty folder is fine here
  EXPECT_EQ(cache.data_dir().origin, DataDirOrigin::kEnvironment);
  EXPECT_EQ(cache.loads(), 0);
  const std::string folder = dir.path().string();
  EXPECT_EQ(message_of([&] { cache.urdf(kLwr); }),
            "asset 'robots/lwr/lwr.urdf' not found: no file " + folder +
                "/robots/lwr/lwr.urdf; the data folder " + folder +
                " was chosen by TANDEM_DATA_DIR");
  EXPECT_EQ(message_of([&] { cache.robot_model(kLwr); }), message_of([&] { cache.urdf(kLwr); }));
  EXPECT_EQ(message_of([&] { cache.mesh("meshes/table.obj"); }),
            "asset 'meshes/table.obj' not found: no file " + folder +
                "/meshes/table.obj; the data folder " + folder + " was chosen by TANDEM_DATA_DIR");
  EXPECT_EQ(cache.loads(), 0);
}

TEST(AssetCache, MissingFilesOfTheBuildTreeAndAbsolutePaths) {
  AssetCache cache(DataDir{"/src/tandem", DataDirOrigin::kBuildTree});
  EXPECT_EQ(message_of([&] { cache.urdf("robots/nope/nope.urdf"); }),
            "asset 'robots/nope/nope.urdf' not found: no file /src/tandem/robots/nope/nope.urdf; "
            "the data folder /src/tandem is the source tree tandem was built from; set "
            "TANDEM_DATA_DIR to choose another");
  EXPECT_EQ(message_of([&] { cache.mesh("/nowhere/cup.obj"); }),
            "asset '/nowhere/cup.obj' not found: no file /nowhere/cup.obj (an absolute path, not "
            "looked up in the data folder)");
}

TEST(DataDir, WorksFromAnyWorkingDirectory) {
  const ScopedEnv env("TANDEM_DATA_DIR", nullptr);
  const fs::path cwd = fs::current_path();
  ASSERT_EQ(chdir("/"), 0);
  const DataDir dir = find_data_dir();
  AssetCache cache;
  const bool found = fs::exists(dir.path / kLwr);
  const std::string message = message_of([&] { cache.urdf(kLwr); });
  ASSERT_EQ(chdir(cwd.c_str()), 0);
  EXPECT_TRUE(dir.path.is_absolute()) << dir.path;
  EXPECT_TRUE(found) << dir.path;
  EXPECT_EQ(message, "no InputError");
  // The tests run from the build tree, which has no share/tandem beside its bin folders.
  EXPECT_EQ(dir.origin, DataDirOrigin::kBuildTree);
  EXPECT_EQ(fs::canonical(dir.path), fs::canonical(kSource));
}

TEST(DataDir, TheEnvironmentWinsThenTheInstalledFolderThenTheBuildTree) {
  const TempDir prefix("prefix");
  fs::create_directories(prefix.path() / "bin");
  const fs::path exe = prefix.path() / "bin" / "tandem";
  const fs::path build_tree = "/src/tandem";

  // Without share/tandem the build tree is used.
  DataDir dir = choose_data_dir(nullptr, exe, build_tree);
  EXPECT_EQ(dir.origin, DataDirOrigin::kBuildTree);
  EXPECT_EQ(dir.path, build_tree);
  EXPECT_EQ(choose_data_dir(nullptr, fs::path(), build_tree).origin, DataDirOrigin::kBuildTree);
  EXPECT_EQ(choose_data_dir("", exe, build_tree).origin, DataDirOrigin::kBuildTree);

  fs::create_directories(prefix.path() / "share" / "tandem");
  dir = choose_data_dir(nullptr, exe, build_tree);
  EXPECT_EQ(dir.origin, DataDirOrigin::kInstalled);
  EXPECT_EQ(dir.path, prefix.path() / "share" / "tandem");

  dir = choose_data_dir("/opt/assets", exe, build_tree);
  EXPECT_EQ(dir.origin, DataDirOrigin::kEnvironment);
  EXPECT_EQ(dir.path, fs::path("/opt/assets"));
  // A relative value means the folder it names now, from the working directory.
  dir = choose_data_dir("assets", exe, build_tree);
  EXPECT_EQ(dir.path, fs::current_path() / "assets");
}

}  // namespace
}  // namespace tandem
