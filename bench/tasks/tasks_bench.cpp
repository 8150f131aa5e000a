// Whole task episodes through the runner (what `tandem run` costs without file output), and the
// peer channel's per-tick cost.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "tandem/tasks/assets.hpp"
#include "tandem/tasks/peer_channel.hpp"
#include "tandem/tasks/runner.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/task_registry.hpp"

namespace {

// One episode of a task at its defaults; reports simulated control ticks per second.
void run_episode(benchmark::State& state, const char* task_name, const char* controller) {
  const tandem::TaskRegistry registry = tandem::make_builtin_registry();
  const tandem::Task& task = registry.get(task_name);
  const tandem::ParamSet params(task.describe().params);
  std::int64_t ticks = 0;
  for (auto _ : state) {
    const tandem::RunOutcome outcome = tandem::run_task(task, controller, params, 1);
    ticks += outcome.result.physics_steps;
    benchmark::DoNotOptimize(outcome.result.metrics.get("force_rms_n"));
  }
  state.counters["ticks_per_s"] =
      benchmark::Counter(static_cast<double>(ticks), benchmark::Counter::kIsRate);
}

void BM_MovingContactFbFf(benchmark::State& state) {
  run_episode(state, "moving-contact", "fb+ff");
}
BENCHMARK(BM_MovingContactFbFf)->Unit(benchmark::kMillisecond);

void BM_ForceAdaptDiff(benchmark::State& state) { run_episode(state, "force-adapt", "diff"); }
BENCHMARK(BM_ForceAdaptDiff)->Unit(benchmark::kMillisecond);

void BM_CoachingForce(benchmark::State& state) { run_episode(state, "coaching", "coaching"); }
BENCHMARK(BM_CoachingForce)->Unit(benchmark::kMillisecond);

// Bullet tasks: one run at the defaults (box-carry and carpet-carry: one epoch), with the
// real-time factor (simulated over wall time) as a counter, the asset cache shared as `tandem
// compare` shares it.
void run_bullet(benchmark::State& state, const char* task_name, const char* controller,
                std::vector<tandem::ParamOverride> overrides) {
  const tandem::TaskRegistry registry = tandem::make_builtin_registry();
  const tandem::Task& task = registry.get(task_name);
  const tandem::ParamSet params = tandem::resolve_params(task.describe(), overrides);
  tandem::AssetCache assets;
  tandem::RunSettings settings;
  settings.assets = &assets;
  double sim_s = 0.0;
  double wall_s = 0.0;
  double physics_s = 0.0;
  double loop_s = 0.0;
  std::int64_t steps = 0;
  for (auto _ : state) {
    const tandem::RunOutcome outcome = tandem::run_task(task, controller, params, 1, settings);
    sim_s += outcome.result.sim_time_s;
    steps += outcome.result.physics_steps;
    wall_s += outcome.wall_time_s;
    physics_s += outcome.result.physics_wall_s;
    loop_s += outcome.result.loop_wall_s;
  }
  // The loop's control ticks with their physics steps against the bare physics steps alone
  // (the world's step of the same scene, with the arms' held torques and joint servos): what
  // sensing, control, hooks and the trace add per tick. The run's setup (world building, DMP
  // fitting) is outside the loop.
  state.counters["physics_share"] = physics_s / wall_s;
  state.counters["tick_over_physics"] = loop_s / physics_s - 1.0;
  state.counters["real_time_factor"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
  state.counters["physics_steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}

void BM_LwrPairCoupled(benchmark::State& state) { run_bullet(state, "lwr-pair", "coupled", {}); }
BENCHMARK(BM_LwrPairCoupled)->Unit(benchmark::kMillisecond);

void BM_BoxCarryEpochIlc(benchmark::State& state) {
  run_bullet(state, "box-carry", "ilc", {tandem::parse_set_argument("epochs=1")});
}
BENCHMARK(BM_BoxCarryEpochIlc)->Unit(benchmark::kMillisecond);

// One carpet-carry epoch (9.8 s simulated): two ARMAR-IIIs with driven platforms and a soft
// carpet of 85 nodes.
void BM_CarpetCarryEpoch(benchmark::State& state) {
  run_bullet(state, "carpet-carry", "ilc", {tandem::parse_set_argument("epochs=1")});
}
BENCHMARK(BM_CarpetCarryEpoch)->Unit(benchmark::kMillisecond);

// table-wipe with one wiping period after the approach (its real-time factor covers both).
void BM_TableWipePeriodDiff(benchmark::State& state) {
  run_bullet(state, "table-wipe", "diff", {tandem::parse_set_argument("periods=1")});
}
BENCHMARK(BM_TableWipePeriodDiff)->Unit(benchmark::kMillisecond);

// table-wipe coached by a push on the forearm, sensed through the joint-torque residual (a
// Newton-Euler pass and a 6x6 solve per control tick, the state read before every physics step):
// three periods, the second coached, against the same with the wrist's sensing.
void run_coached_wipe(benchmark::State& state, const char* sensing) {
  run_bullet(
      state, "table-wipe", "diff",
      {tandem::parse_set_argument("periods=3"), tandem::parse_set_argument("coach.mode=force"),
       tandem::parse_set_argument("coach.first_period=1"),
       tandem::parse_set_argument("coach.periods=1"),
       tandem::parse_set_argument("coach.push_link=forearm"),
       tandem::parse_set_argument(std::string("coach.sensing=") + sensing)});
}
void BM_TableWipeCoachedTorque(benchmark::State& state) { run_coached_wipe(state, "torque"); }
void BM_TableWipeCoachedWrist(benchmark::State& state) { run_coached_wipe(state, "wrist"); }
BENCHMARK(BM_TableWipeCoachedTorque)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TableWipeCoachedWrist)->Unit(benchmark::kMillisecond);

// chair-push: the whole statechart (plan, approach, grasp, push, release) with a one-hand grasp
// (the 12-dof weighted IK every tick) and with both hands.
void BM_ChairPushOneHand(benchmark::State& state) {
  run_bullet(state, "chair-push", "chair-control",
             {tandem::parse_set_argument("grasp.hands=right")});
}
BENCHMARK(BM_ChairPushOneHand)->Unit(benchmark::kMillisecond);
void BM_ChairPushTwoHands(benchmark::State& state) {
  run_bullet(state, "chair-push", "chair-control", {});
}
BENCHMARK(BM_ChairPushTwoHands)->Unit(benchmark::kMillisecond);

// surface-follow's five cycles (21 s simulated) with RRILC, five fresh worlds built before the
// loop.
void BM_SurfaceFollowRrilc(benchmark::State& state) {
  run_bullet(state, "surface-follow", "rrilc", {});
}
BENCHMARK(BM_SurfaceFollowRrilc)->Unit(benchmark::kMillisecond);

// pot-stir's eight cycles (16 s simulated) with RRRC, one world.
void BM_PotStirRrrc(benchmark::State& state) { run_bullet(state, "pot-stir", "rrrc", {}); }
BENCHMARK(BM_PotStirRrrc)->Unit(benchmark::kMillisecond);

// pedal-crank's 25 periods (50 s simulated) with fb+ff: two LWRs, the crank multibody, the
// paddles' contacts with the pedals.
void BM_PedalCrankFbFf(benchmark::State& state) { run_bullet(state, "pedal-crank", "fb+ff", {}); }
BENCHMARK(BM_PedalCrankFbFf)->Unit(benchmark::kMillisecond);

// One tick of a lossy, delayed channel: send, then receive.
void BM_PeerChannelTick(benchmark::State& state) {
  std::mt19937_64 rng(1);
  tandem::PeerChannel channel({0.004, 0.05, 1e-3});
  tandem::PeerMessage message;
  for (auto _ : state) {
    message.sent_time_s += 1e-3;
    channel.send(message, rng);
    benchmark::DoNotOptimize(channel.receive());
  }
}
BENCHMARK(BM_PeerChannelTick);

}  // namespace
