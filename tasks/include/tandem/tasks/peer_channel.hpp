#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace tandem {

/// What one arm's (or robot's) controller tells its peer each tick: the state of its coupling
/// point C (usually its TCP), in the world frame W.
struct PeerMessage {
  std::int64_t sequence = 0;                                 ///< Sender's tick number.
  double sent_time_s = 0.0;                                  ///< Sender's time at sending [s].
  Eigen::Vector3d p_WC_W = Eigen::Vector3d::Zero();          ///< Coupling point position [m].
  Eigen::Quaterniond q_WC = Eigen::Quaterniond::Identity();  ///< Coupling frame orientation.
  Eigen::Vector3d v_WC_W = Eigen::Vector3d::Zero();          ///< Coupling point velocity [m/s].
  Eigen::Vector3d w_WC_W = Eigen::Vector3d::Zero();          ///< Angular velocity [rad/s].
  Eigen::Vector3d f_C_W = Eigen::Vector3d::Zero();           ///< Force the arm exerts at C [N].
  /// Where the sender commands its coupling point to be (its DMP's output) [m]; the sensed
  /// position unless the controller sends its command.
  Eigen::Vector3d p_WD_W = Eigen::Vector3d::Zero();
  double phase_rad = 0.0;  ///< Sender's DMP phase [rad].
};

/// Parameters of a one-way peer channel (scenario names `channel.latency_s`,
/// `channel.drop_rate`).
struct PeerChannelParams {
  double latency_s = 0.0;  ///< Delay of a message, rounded to whole ticks [s], >= 0.
  double drop_rate = 0.0;  ///< Probability that a message is lost, in [0, 1].
  double tick_s = 1e-3;    ///< Control period at which messages are sent [s], > 0.

  /// Throws InputError naming the field when a value is out of range.
  void validate() const;
  /// latency_s / tick_s rounded to the nearest integer.
  int latency_ticks() const;
};

/// A one-way, fixed-latency, lossy message channel between two controllers, which never call
/// each other. The sender calls send() once per tick; the receiver then calls receive(), which
/// returns the newest message sent latency_ticks() ticks ago or earlier that was not dropped
/// (the last one received stays valid while newer ones are lost). Drops come only from the rng
/// passed in. No allocation after construction.
class PeerChannel {
 public:
  explicit PeerChannel(const PeerChannelParams& params);

  /// Queues this tick's message; it is dropped with probability drop_rate.
  void send(const PeerMessage& message, std::mt19937_64& rng);

  /// The newest delivered message, or nullptr if none has arrived yet. Call once per tick after
  /// send().
  const PeerMessage* receive();

  /// Messages sent and dropped so far.
  std::int64_t sent() const { return sent_; }
  std::int64_t dropped() const { return dropped_; }

 private:
  struct Slot {
    PeerMessage message;
    bool valid = false;
  };
  PeerChannelParams params_;
  // latency_ticks + 2 slots: the slot delivered at tick n is rewritten at tick n + 2, after the
  // receive of tick n + 1, so the last delivered message is read in place and copied aside only
  // when the next one was dropped.
  std::vector<Slot> ring_;
  std::size_t head_ = 0;  // slot written by the next send
  std::size_t lag_ = 0;   // latency_ticks: the slot read lags the one written by this much
  std::int64_t sent_ = 0;
  std::int64_t dropped_ = 0;
  PeerMessage held_;  // the last delivered message, once its slot is reused
  // Where the last delivered message is: a slot index, kHeld (held_) or kNone.
  static constexpr std::ptrdiff_t kNone = -1;
  static constexpr std::ptrdiff_t kHeld = -2;
  std::ptrdiff_t last_ = kNone;
};

}  // namespace tandem
