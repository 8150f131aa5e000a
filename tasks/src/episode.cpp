#include "tandem/tasks/episode.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include "tandem/core/check.hpp"
#include "tandem/core/format.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/tasks/task.hpp"

namespace tandem {

std::string_view plant_name(Plant plant) {
  switch (plant) {
    case Plant::kAnalytic:
      return "analytic";
    case Plant::kBullet:
      return "bullet";
  }
  return "";
}

EpisodeClock EpisodeClock::from_rates(double physics_dt_s, double control_rate_hz) {
  if (!(physics_dt_s > 0.0) || !std::isfinite(physics_dt_s)) {
    throw InputError("'physics.dt_s' must be in (0, inf), got " + format_double(physics_dt_s));
  }
  if (!(control_rate_hz > 0.0) || !std::isfinite(control_rate_hz)) {
    throw InputError("'control.rate_hz' must be in (0, inf), got " +
                     format_double(control_rate_hz));
  }
  const double ratio = 1.0 / (control_rate_hz * physics_dt_s);
  const double steps = std::round(ratio);
  if (steps < 1.0 || std::abs(ratio - steps) > 1e-9 * steps) {
    throw InputError("'control.rate_hz' = " + format_double(control_rate_hz) +
                     " must give a whole number of physics steps of 'physics.dt_s' = " +
                     format_double(physics_dt_s) + " per control tick, got " +
                     format_double(ratio));
  }
  EpisodeClock clock;
  clock.physics_dt_s = physics_dt_s;
  clock.steps_per_tick = static_cast<int>(steps);
  return clock;
}

std::int64_t EpisodeClock::ticks_in(double duration_s) const {
  return static_cast<std::int64_t>(std::llround(duration_s / control_dt_s()));
}

void ArmController::make_message(const ArmObservation& observation, PeerMessage& message) const {
  message.p_WC_W = observation.X_WTcp.translation();
  message.q_WC = Eigen::Quaterniond(observation.X_WTcp.linear());
  message.v_WC_W = observation.V_WTcp_W.head<3>();
  message.w_WC_W = observation.V_WTcp_W.tail<3>();
  message.f_C_W = observation.F_env_W.head<3>();
  message.p_WD_W = message.p_WC_W;
}

EpisodeStats run_episode(const EpisodeClock& clock, EpisodeWorld& world,
                         std::span<ArmController* const> controllers,
                         const PeerChannelParams& channel, const PeerTopology& topology,
                         EpisodeHooks& hooks, TaskContext& context) {
  const int arms = world.arms();
  TANDEM_CHECK(static_cast<int>(controllers.size()) == arms, "one controller per arm");
  TANDEM_CHECK(static_cast<int>(topology.peer_of.size()) == arms, "one peer entry per arm");
  TANDEM_CHECK(clock.steps_per_tick >= 1 && clock.ticks >= 0, "a valid episode clock");
  const auto n = static_cast<std::size_t>(arms);
  std::vector<ArmObservation> observations(n);
  std::vector<ArmCommand> commands(n);
  std::vector<PeerMessage> messages(n);
  // channels[i] carries the messages of arm peer_of[i] to arm i.
  PeerChannelParams channel_params = channel;
  channel_params.tick_s = clock.control_dt_s();
  std::vector<PeerChannel> channels;
  channels.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int peer = topology.peer_of[i];
    TANDEM_CHECK(peer >= -1 && peer < arms && peer != static_cast<int>(i), "a valid peer");
    channels.emplace_back(channel_params);
  }
  // listener_of[i]: the arm that listens to arm i (at most one), or -1.
  std::vector<int> listener_of(n, -1);
  for (std::size_t j = 0; j < n; ++j) {
    const int peer = topology.peer_of[j];
    if (peer < 0) continue;
    TANDEM_CHECK(listener_of[static_cast<std::size_t>(peer)] < 0, "one listener per arm");
    listener_of[static_cast<std::size_t>(peer)] = static_cast<int>(j);
  }
  std::mt19937_64& channel_rng = context.streams[RngStream::kChannel];
  TraceRecorder& trace = context.trace;

  // An in-memory trace gets its rows up front, so recording does not allocate.
  trace.reserve(static_cast<std::size_t>(clock.ticks / trace.decimation() + 1));
  const World* bullet = world.bullet_world();
  std::unique_ptr<SceneRecorder> recorder;
  if (context.record != nullptr && bullet != nullptr) {
    recorder = std::make_unique<SceneRecorder>(*bullet, *context.record);
    const double duration_s = static_cast<double>(clock.ticks) * clock.control_dt_s();
    recorder->reserve(static_cast<std::size_t>(duration_s * context.record->rate_hz) + 2);
    recorder->capture(*bullet, bullet->time_s());
  }
  EpisodeStats stats;
  const double dt_s = clock.control_dt_s();
  // Time of the recorded world's clock zero on the episode's clock.
  double bullet_offset_s = 0.0;
  const std::int64_t window_ticks =
      clock.ticks_per_window > 0 ? clock.ticks_per_window : std::max<std::int64_t>(clock.ticks, 1);
  const std::int64_t progress_every = std::max<std::int64_t>(1, clock.ticks / 100);
  // Counters instead of integer divisions per tick (three 64-bit divisions cost about as much as
  // a plant step).
  int window = 0;
  std::int64_t tick_in_window = 0;
  std::int64_t until_progress = 0;
  const double window_ticks_d = static_cast<double>(window_ticks);
  const auto loop_start = std::chrono::steady_clock::now();
  using Clock = std::chrono::steady_clock;
  const auto seconds_since = [](Clock::time_point from, Clock::time_point to) {
    return std::chrono::duration<double>(to - from).count();
  };
  for (std::int64_t tick = 0; tick < clock.ticks; ++tick) {
    const auto sensing_start = Clock::now();
    const double t = static_cast<double>(tick) * dt_s;
    const double phase = static_cast<double>(tick_in_window) / window_ticks_d;
    for (std::size_t i = 0; i < n; ++i) {
      ArmObservation& o = observations[i];
      o.time_s = t;
      o.tick = tick;
      o.window = window;
      o.window_tick = tick_in_window;
      o.window_phase = phase;
      world.observe(static_cast<int>(i), o);
    }
    const auto control_start = Clock::now();
    stats.sensing_wall_s += seconds_since(sensing_start, control_start);
    for (std::size_t i = 0; i < n; ++i) {
      const int listener = listener_of[i];
      if (listener < 0) continue;
      PeerMessage& m = messages[i];
      controllers[i]->make_message(observations[i], m);
      m.sequence = tick;
      m.sent_time_s = t;
      channels[static_cast<std::size_t>(listener)].send(m, channel_rng);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const PeerMessage* peer = topology.peer_of[i] >= 0 ? channels[i].receive() : nullptr;
      controllers[i]->step(observations[i], peer, commands[i]);
      world.command(static_cast<int>(i), commands[i]);
    }
    const auto task_start = Clock::now();
    stats.control_wall_s += seconds_since(control_start, task_start);
    const bool recording = trace.begin_row(t);
    stats.control_ticks = tick + 1;
    Status status = hooks.after_tick(observations[0], recording);
    stats.task_wall_s += seconds_since(task_start, Clock::now());
    if (!status.is_ok()) {
      stats.status = std::move(status);
      break;
    }
    for (int s = 0; s < clock.steps_per_tick; ++s) {
      const auto physics_start = Clock::now();
      world.step();
      const auto physics_end = Clock::now();
      stats.physics_wall_s += seconds_since(physics_start, physics_end);
      ++stats.physics_steps;
      if (!world.status().is_ok()) break;
      if (recorder) {
        recorder->maybe_capture(*bullet, bullet_offset_s + bullet->time_s());
        stats.recording_wall_s += seconds_since(physics_end, Clock::now());
      }
    }
    if (!world.status().is_ok()) {
      stats.status = world.status();
      break;
    }
    if (++tick_in_window == window_ticks) {
      const auto window_start = Clock::now();
      hooks.end_window(window);
      stats.task_wall_s += seconds_since(window_start, Clock::now());
      // A task may step a new world in the next window (one per epoch): the recording goes on
      // with it, on the episode's clock.
      const World* next = world.bullet_world();
      if (recorder && next != bullet && next != nullptr) {
        recorder->keep_events(*bullet, bullet_offset_s);
        bullet = next;
        bullet_offset_s = static_cast<double>(tick + 1) * dt_s - bullet->time_s();
      }
      stats.windows = window + 1;
      ++window;
      tick_in_window = 0;
    }
    if (until_progress-- == 0) {
      until_progress = progress_every - 1;
      if (context.progress) {
        context.progress(static_cast<double>(tick) / static_cast<double>(clock.ticks));
      }
    }
    if (hooks.finished()) break;
  }
  stats.loop_wall_s = seconds_since(loop_start, Clock::now());
  if (context.progress) context.progress(1.0);
  if (recorder && context.recording_json != nullptr) {
    *context.recording_json = recorder->to_json(*bullet, bullet_offset_s);
  }
  stats.sim_time_s = static_cast<double>(stats.control_ticks) * dt_s;
  return stats;
}

WindowMetrics::WindowMetrics(int windows, std::initializer_list<std::string_view> names)
    : sets_(static_cast<std::size_t>(std::max(windows, 0))) {
  for (MetricSet& set : sets_) {
    for (const std::string_view name : names) set.set(name, std::nan(""));
  }
}

MetricSet& WindowMetrics::operator[](int window) {
  TANDEM_CHECK(window >= 0 && static_cast<std::size_t>(window) < sets_.size(), "a window index");
  return sets_[static_cast<std::size_t>(window)];
}

std::vector<MetricSet> WindowMetrics::take(int windows) {
  sets_.resize(std::min(sets_.size(), static_cast<std::size_t>(std::max(windows, 0))));
  return std::move(sets_);
}

void WindowStats::add(double value) {
  sum += value;
  squares += value * value;
  max_abs = std::max(max_abs, std::abs(value));
  ++count;
}

double WindowStats::rms() const {
  return count > 0 ? std::sqrt(squares / static_cast<double>(count)) : 0.0;
}

}  // namespace tandem
