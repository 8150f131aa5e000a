// The peer channel between per-arm controllers: fixed latency, seeded drops, and two controllers
// that keep a virtual spring between them (P2 eq 10) only through the channel.
#include "tandem/tasks/peer_channel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "tandem/core/input_error.hpp"
#include "tandem/primitives/coupling.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/primitives/periodic_dmp.hpp"
#include "tandem/tasks/scenario.hpp"
#include "tandem/tasks/schema_pieces.hpp"

namespace tandem {
namespace {

PeerMessage message_at(int tick) {
  PeerMessage m;
  m.sent_time_s = tick * 1e-3;
  m.p_WC_W.x() = tick;
  return m;
}

// Against the channel's definition written out plainly: at tick n the receiver gets the newest
// message of a tick <= n - latency that was not dropped (nothing before the first), over
// latencies 0-5 ticks and drop rates 0-0.9, with the drops the channel itself drew.
TEST(PeerChannel, AgreesWithItsDefinitionOverLatenciesAndDropRates) {
  for (int latency = 0; latency <= 5; ++latency) {
    for (const double drop_rate : {0.0, 0.1, 0.5, 0.9}) {
      std::mt19937_64 rng(static_cast<std::uint64_t>(17 + latency));
      PeerChannel channel({latency * 1e-3, drop_rate, 1e-3});
      std::vector<bool> delivered;  // per sent tick: not dropped
      for (int tick = 0; tick < 300; ++tick) {
        const std::int64_t dropped_before = channel.dropped();
        channel.send(message_at(tick), rng);
        delivered.push_back(channel.dropped() == dropped_before);
        int expected = -1;
        for (int k = tick - latency; k >= 0; --k) {
          if (delivered[static_cast<std::size_t>(k)]) {
            expected = k;
            break;
          }
        }
        const PeerMessage* got = channel.receive();
        if (expected < 0) {
          EXPECT_EQ(got, nullptr) << "latency " << latency << " drop " << drop_rate << " tick "
                                  << tick;
        } else {
          ASSERT_NE(got, nullptr) << "latency " << latency << " drop " << drop_rate << " tick "
                                  << tick;
          EXPECT_EQ(got->p_WC_W.x(), expected)
              << "latency " << latency << " drop " << drop_rate << " tick " << tick;
        }
      }
    }
  }
}

TEST(PeerChannel, DeliversEachMessageExactlyLatencyTicksLater) {
  std::mt19937_64 rng(1);
  PeerChannel channel({0.003, 0.0, 1e-3});
  for (int tick = 0; tick < 20; ++tick) {
    channel.send(message_at(tick), rng);
    const PeerMessage* received = channel.receive();
    if (tick < 3) {
      EXPECT_EQ(received, nullptr) << tick;
    } else {
      ASSERT_NE(received, nullptr) << tick;
      EXPECT_EQ(received->p_WC_W.x(), tick - 3);
    }
  }
}

TEST(PeerChannel, ZeroLatencyDeliversTheSameTick) {
  std::mt19937_64 rng(1);
  PeerChannel channel({0.0, 0.0, 1e-3});
  channel.send(message_at(5), rng);
  ASSERT_NE(channel.receive(), nullptr);
  EXPECT_EQ(channel.receive()->p_WC_W.x(), 5);
}

TEST(PeerChannel, DropsAtTheGivenRateKeepTheLastMessageAndRepeatWithTheSeed) {
  auto run = [](std::uint64_t seed) {
    constexpr int kTicks = 20000;
    std::mt19937_64 rng(seed);
    PeerChannel channel({0.002, 0.3, 1e-3});
    std::vector<double> received;
    for (int tick = 0; tick < kTicks; ++tick) {
      channel.send(message_at(tick), rng);
      const PeerMessage* m = channel.receive();
      received.push_back(m == nullptr ? -1.0 : m->p_WC_W.x());
      // Never newer than the latency allows, never older than what was already delivered.
      if (m != nullptr) {
        EXPECT_LE(m->p_WC_W.x(), tick - 2);
      }
      if (tick > 0) {
        EXPECT_GE(received[tick], received[tick - 1]);
      }
    }
    EXPECT_EQ(channel.sent(), kTicks);
    // Binomial(20000, 0.3): standard deviation 0.0032 of the rate; 0.02 is over 6 of them.
    EXPECT_NEAR(static_cast<double>(channel.dropped()) / kTicks, 0.3, 0.02);
    return received;
  };
  const auto a = run(11);
  EXPECT_EQ(a, run(11));
  EXPECT_NE(a, run(12));
}

TEST(PeerChannel, ScenarioParametersResolveIntoChannelParameters) {
  TaskDescription task;
  task.name = "pair";
  const ParamBinding<PeerChannelParams> binding = channel_binding();
  task.params = binding.specs();
  const ParamSet params = resolve_params(task, {parse_set_argument("channel.latency_s=0.003"),
                                                parse_set_argument("channel.drop_rate=0.1")});
  PeerChannelParams channel = binding.read(params);
  channel.tick_s = 1e-3;
  EXPECT_EQ(channel.latency_ticks(), 3);
  EXPECT_EQ(channel.drop_rate, 0.1);
  try {
    resolve_params(task, {parse_set_argument("channel.drop_rate=1.5")});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "--set channel.drop_rate=1.5: 'channel.drop_rate' must be in [0, 1], got 1.5");
  }
}

TEST(PeerChannel, InvalidParametersNameTheField) {
  try {
    PeerChannel channel({0.0, 1.5, 1e-3});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "peer channel: 'channel.drop_rate' must be in [0, 1], got 1.5");
  }
  try {
    PeerChannel channel({-0.1, 0.0, 1e-3});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "peer channel: 'channel.latency_s' must be in [0, inf), got -0.1");
  }
}

// One arm's controller: its own periodic DMP, coupled at velocity level (P2 eq 6-8) to the
// virtual spring towards its peer (P2 eq 10), which it sees only through received messages.
class SpringArm {
 public:
  SpringArm(double centre_m, double amplitude_m, double rest_distance_m, double gain_m_per_n,
            double stiffness_n_per_m, double omega, double dt_s)
      : fit_(make_fit(centre_m, amplitude_m, omega, dt_s)),
        state_(fit_.initial_state),
        workspace_(fit_.dmp.make_workspace()),
        coupling_(1, gain_m_per_n),
        spring_{stiffness_n_per_m, rest_distance_m} {}

  double position_m() const { return state_.y[0]; }

  PeerMessage message(double t) const {
    PeerMessage m;
    m.sent_time_s = t;
    m.p_WC_W.z() = state_.y[0];
    m.phase_rad = state_.phase_rad;
    return m;
  }

  // Eq 10, F = k (d - (y_self - y_peer)), falls as this arm moves up; its negation is the force
  // that grows along +z, as ForceCoupling expects. The desired spring force is 0 (rest length d).
  void step(const PeerMessage* peer, double dt_s) {
    Eigen::VectorXd pressing = Eigen::VectorXd::Zero(1);
    if (peer != nullptr) {
      pressing[0] = -peer_spring_force_n(spring_, state_.y[0], peer->p_WC_W.z());
    }
    Eigen::VectorXd c = Eigen::VectorXd::Zero(1);
    if (peer != nullptr) coupling_.feedback(Eigen::VectorXd::Zero(1), pressing, c);
    fit_.dmp.step(state_, dt_s, workspace_, c, Eigen::VectorXd::Zero(1));
  }

 private:
  static PeriodicDmpFit make_fit(double centre_m, double amplitude_m, double omega, double dt_s) {
    const int n = static_cast<int>(std::lround(2.0 * std::numbers::pi / omega / dt_s));
    Eigen::MatrixXd demo(n, 1);
    for (int i = 0; i < n; ++i) demo(i, 0) = centre_m + amplitude_m * std::sin(omega * i * dt_s);
    return fit_periodic_dmp(PeriodicDmpParams{}, demo, dt_s, omega);
  }

  PeriodicDmpFit fit_;
  PeriodicDmpState state_;
  PeriodicDmpWorkspace workspace_;
  ForceCoupling coupling_;
  VirtualSpringParams spring_;
};

// Two arms carry something between them: arm 1 above arm 2 by d = 0.3 m. Their DMPs disagree
// (amplitudes 0.10 and 0.06 m), so uncoupled the distance error swings by 0.04 m. Each arm only
// reads the other's messages. Returns the RMS distance error over the last two periods.
double distance_error_rms(double gain_m_per_n, double latency_s, double drop_rate,
                          std::uint64_t seed) {
  constexpr double kDt = 1e-3;
  constexpr double kOmega = std::numbers::pi;  // 0.5 Hz
  constexpr double kRest = 0.3;
  constexpr int kTicks = 10000;  // 5 periods
  std::mt19937_64 rng(seed);
  const double k_env = 500.0;
  SpringArm upper(0.8, 0.10, kRest, gain_m_per_n, k_env, kOmega, kDt);
  SpringArm lower(0.5, 0.06, -kRest, gain_m_per_n, k_env, kOmega, kDt);
  PeerChannel up_to_down({latency_s, drop_rate, kDt});
  PeerChannel down_to_up({latency_s, drop_rate, kDt});
  double squares = 0.0;
  int count = 0;
  for (int tick = 0; tick < kTicks; ++tick) {
    const double t = tick * kDt;
    up_to_down.send(upper.message(t), rng);
    down_to_up.send(lower.message(t), rng);
    upper.step(down_to_up.receive(), kDt);
    lower.step(up_to_down.receive(), kDt);
    if (tick >= kTicks - 4000) {
      const double e = (upper.position_m() - lower.position_m()) - kRest;
      squares += e * e;
      ++count;
    }
  }
  return std::sqrt(squares / count);
}

TEST(PeerChannel, TwoControllersKeepAVirtualSpringThroughTheChannelUnderLatency) {
  const double uncoupled = distance_error_rms(0.0, 0.0, 0.0, 3);
  const double coupled = distance_error_rms(0.05, 0.0, 0.0, 3);
  const double delayed = distance_error_rms(0.05, 0.004, 0.05, 3);  // 4 ticks, 5 % lost
  // Uncoupled: half the 0.04 m amplitude difference as RMS is 0.028 m.
  EXPECT_NEAR(uncoupled, 0.04 / std::sqrt(2.0), 0.003);
  // The spring loop gain 2 k k_env / beta_z = 4.2 shrinks the error about five times; ask 3.
  EXPECT_LT(coupled, uncoupled / 3.0) << coupled;
  // A few ticks of latency and some lost messages barely matter at this loop bandwidth.
  EXPECT_LT(delayed, uncoupled / 3.0) << delayed;
  EXPECT_NEAR(delayed, coupled, 0.25 * coupled);
}

}  // namespace
}  // namespace tandem
