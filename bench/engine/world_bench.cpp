// Cost of one 1 ms physics step (World::step) in the scenes of the tasks. Each benchmark builds
// its scene, lets it settle for 0.5 s, then times single steps; joint torques come from a
// joint-space PD hold computed with preallocated vectors.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>
#include <random>

#include "support/pd_hold.hpp"
#include "tandem/engine/ft_noise.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/engine/triangle_mesh.hpp"
#include "tandem/engine/world.hpp"

namespace tandem {
namespace {

using bench::PdHold;

const std::filesystem::path kSource(TANDEM_SOURCE_DIR);

Eigen::Isometry3d translation(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

struct Armar3Scene {
  std::unique_ptr<World> world;
  MultiBodyHandle robot;
  std::unique_ptr<PdHold> hold;
  BodyHandle box;
  int right_wrist = -1;
  int left_wrist = -1;

  explicit Armar3Scene(bool with_box) {
    world = std::make_unique<World>();
    world->add_ground();
    const UrdfModel model = load_urdf(kSource / "robots/armar3/armar3.urdf");
    robot = world->add_multibody(model, Eigen::Isometry3d::Identity(), true);
    MultiBody& mb = world->multibody(robot);
    Eigen::VectorXd q0 = Eigen::VectorXd::Zero(mb.num_dofs());
    q0[mb.dof_index("right_elbow")] = -1.2;
    q0[mb.dof_index("left_elbow")] = -1.2;
    mb.set_joint_positions(q0);
    hold = std::make_unique<PdHold>(mb, q0);
    right_wrist = mb.link_index("right_wrist2_link");
    left_wrist = mb.link_index("left_wrist2_link");
    if (with_box) {
      const int right_hand = mb.link_index("right_hand");
      const int left_hand = mb.link_index("left_hand");
      const Eigen::Vector3d mid =
          0.5 * (mb.link_pose(right_hand).translation() + mb.link_pose(left_hand).translation());
      box = world->add_box("box", Eigen::Vector3d(0.2, 0.3, 0.15), 2.0,
                           translation(mid.x() + 0.05, mid.y(), mid.z()));
      world->make_grasp(robot, right_hand, box);
      world->make_grasp(robot, left_hand, box);
    }
  }
  void settle() {
    for (int i = 0; i < 500; ++i) {
      hold->apply();
      world->step();
    }
  }
};

void run_armar3(benchmark::State& state, bool with_box) {
  Armar3Scene scene(with_box);
  scene.settle();
  for (auto _ : state) {
    scene.hold->apply();
    benchmark::DoNotOptimize(scene.world->step());
  }
  if (scene.world->diverged()) state.SkipWithError(scene.world->status().to_string().c_str());
}

void world_step_armar3_idle(benchmark::State& state) { run_armar3(state, false); }
void world_step_armar3_box(benchmark::State& state) { run_armar3(state, true); }

// The box scene plus what a task adds each step: two wrist F/T sensors with noise and the trace
// row (time, 12 wrench columns, 3 box position columns). The ratio to armar3_box is the cost of
// sensing and recording.
void world_step_armar3_box_sensed(benchmark::State& state) {
  Armar3Scene scene(true);
  World& world = *scene.world;
  const SensorHandle right =
      world.add_ft_sensor(scene.robot, scene.right_wrist, Eigen::Isometry3d::Identity());
  const SensorHandle left =
      world.add_ft_sensor(scene.robot, scene.left_wrist, Eigen::Isometry3d::Identity());
  FtNoiseParams noise;
  noise.force_noise_std_n = 0.2;
  noise.torque_noise_std_n_m = 0.01;
  noise.dropout_probability = 0.001;
  noise.spike_probability = 0.001;
  noise.spike_force_n = 20.0;
  FtNoiseModel right_noise(noise);
  FtNoiseModel left_noise(noise);
  std::mt19937_64 rng(1);
  constexpr std::size_t kRows = 100000;
  auto make_recorder = [] {
    auto recorder = std::make_unique<TraceRecorder>();
    for (const char* arm : {"right", "left"}) {
      for (const char* axis : {"fx_n", "fy_n", "fz_n", "tx_n_m", "ty_n_m", "tz_n_m"}) {
        recorder->add_column(std::string(arm) + ".wrist." + axis);
      }
    }
    for (const char* axis : {"x_m", "y_m", "z_m"}) recorder->add_column(std::string("box.") + axis);
    recorder->reserve(kRows);
    return recorder;
  };
  std::unique_ptr<TraceRecorder> recorder = make_recorder();
  scene.settle();
  for (auto _ : state) {
    if (recorder->rows() == kRows) {
      state.PauseTiming();
      recorder = make_recorder();
      state.ResumeTiming();
    }
    scene.hold->apply();
    benchmark::DoNotOptimize(world.step());
    const FtReading r = right_noise.apply(world.sensor_wrench(right), rng);
    const FtReading l = left_noise.apply(world.sensor_wrench(left), rng);
    recorder->begin_row(world.time_s());
    for (int k = 0; k < 6; ++k) {
      recorder->set(k, r.wrench_S[k]);
      recorder->set(6 + k, l.wrench_S[k]);
    }
    const Eigen::Isometry3d X_WBox = world.body_pose(scene.box);
    for (int k = 0; k < 3; ++k) recorder->set(12 + k, X_WBox.translation()[k]);
  }
  if (world.diverged()) state.SkipWithError(world.status().to_string().c_str());
  // The box is still held at the end (it starts at 0.975 m).
  state.counters["box_z_m"] = world.body_pose(scene.box).translation().z();
}

// One LWR on a table pressing its pad onto the table top (static BVH mesh).
void world_step_lwr_table_contact(benchmark::State& state) {
  World world;
  world.add_ground();
  world.add_mesh_body("table", load_mesh(kSource / "meshes/table.obj"), 0.0,
                      Eigen::Isometry3d::Identity());
  const UrdfModel model = load_urdf(kSource / "robots/lwr/lwr.urdf");
  const MultiBodyHandle h = world.add_multibody(model, translation(0.5, 0.0, 0.76), true);
  MultiBody& arm = world.multibody(h);
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(arm.num_dofs());
  q0[1] = 1.4;
  q0[3] = -0.9;
  q0[5] = 0.85;
  arm.set_joint_positions(q0);
  q0[1] = 1.5;  // 1 cm below the table top: the PD hold presses the pad on it
  q0[3] = -0.8;
  PdHold hold(arm, q0);
  for (int i = 0; i < 500; ++i) {
    hold.apply();
    world.step();
  }
  for (auto _ : state) {
    hold.apply();
    benchmark::DoNotOptimize(world.step());
  }
  if (world.diverged()) state.SkipWithError(world.status().to_string().c_str());
}

// A carpet patch of 21 x 7 = 147 nodes lying on the floor, two of its corners anchored to
// handle bars.
void world_step_carpet_patch(benchmark::State& state) {
  World world;
  world.add_ground();
  SoftPatchParams patch;
  patch.corner00_W = Eigen::Vector3d(-1.0, -0.3, 0.02);
  patch.corner10_W = Eigen::Vector3d(1.0, -0.3, 0.02);
  patch.corner01_W = Eigen::Vector3d(-1.0, 0.3, 0.02);
  patch.nodes_x = 21;
  patch.nodes_y = 7;
  patch.mass_kg = 1.5;
  const SoftBodyHandle carpet = world.add_soft_patch("carpet", patch);
  const BodyHandle a =
      world.add_box("handle_a", Eigen::Vector3d(0.04, 0.6, 0.04), 0.3, translation(-1.0, 0, 0.06));
  const BodyHandle b =
      world.add_box("handle_b", Eigen::Vector3d(0.04, 0.6, 0.04), 0.3, translation(1.0, 0, 0.06));
  world.anchor_soft_node(carpet, Eigen::Vector3d(-1.0, -0.3, 0.02), a);
  world.anchor_soft_node(carpet, Eigen::Vector3d(-1.0, 0.3, 0.02), a);
  world.anchor_soft_node(carpet, Eigen::Vector3d(1.0, -0.3, 0.02), b);
  world.anchor_soft_node(carpet, Eigen::Vector3d(1.0, 0.3, 0.02), b);
  for (int i = 0; i < 500; ++i) world.step();
  for (auto _ : state) benchmark::DoNotOptimize(world.step());
  if (world.diverged()) state.SkipWithError(world.status().to_string().c_str());
}

BENCHMARK(world_step_armar3_idle)->Name("world_step/armar3_idle")->Unit(benchmark::kMicrosecond);
BENCHMARK(world_step_armar3_box)->Name("world_step/armar3_box")->Unit(benchmark::kMicrosecond);
BENCHMARK(world_step_armar3_box_sensed)
    ->Name("world_step/armar3_box_sensed")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(world_step_lwr_table_contact)
    ->Name("world_step/lwr_table_contact")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(world_step_carpet_patch)->Name("world_step/carpet_patch")->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace tandem
