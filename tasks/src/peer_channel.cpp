#include "tandem/tasks/peer_channel.hpp"

#include <cmath>
#include <string>

#include "tandem/core/input_error.hpp"
#include "tandem/engine/trace_recorder.hpp"

namespace tandem {

void PeerChannelParams::validate() const {
  if (!(tick_s > 0.0) || !std::isfinite(tick_s)) {
    throw InputError("peer channel: 'tick_s' must be in (0, inf), got " + format_double(tick_s));
  }
  if (!(latency_s >= 0.0) || !std::isfinite(latency_s)) {
    throw InputError("peer channel: 'channel.latency_s' must be in [0, inf), got " +
                     format_double(latency_s));
  }
  if (!(drop_rate >= 0.0 && drop_rate <= 1.0)) {
    throw InputError("peer channel: 'channel.drop_rate' must be in [0, 1], got " +
                     format_double(drop_rate));
  }
}

int PeerChannelParams::latency_ticks() const {
  return static_cast<int>(std::lround(latency_s / tick_s));
}

PeerChannel::PeerChannel(const PeerChannelParams& params) : params_(params) {
  params_.validate();
  lag_ = static_cast<std::size_t>(params_.latency_ticks());
  ring_.resize(lag_ + 2);
}

void PeerChannel::send(const PeerMessage& message, std::mt19937_64& rng) {
  Slot& slot = ring_[head_];
  // The last delivered message is about to be overwritten (its successor was dropped): keep it.
  if (last_ == static_cast<std::ptrdiff_t>(head_)) {
    held_ = slot.message;
    last_ = kHeld;
  }
  slot.message = message;
  // Draw only when drops are possible, so a loss-free channel leaves the rng untouched.
  slot.valid = true;
  if (params_.drop_rate > 0.0) {
    const double u = std::generate_canonical<double, 53>(rng);
    if (u < params_.drop_rate) {
      slot.valid = false;
      ++dropped_;
    }
  }
  if (++head_ == ring_.size()) head_ = 0;  // no division on the tick path
  ++sent_;
}

const PeerMessage* PeerChannel::receive() {
  // After the send of tick n the message of tick n - lag sits lag + 1 slots behind head_.
  if (sent_ > static_cast<std::int64_t>(lag_)) {
    const std::size_t back = lag_ + 1;
    const std::size_t index = head_ >= back ? head_ - back : head_ + ring_.size() - back;
    if (ring_[index].valid) last_ = static_cast<std::ptrdiff_t>(index);
  }
  if (last_ == kNone) return nullptr;
  return last_ == kHeld ? &held_ : &ring_[static_cast<std::size_t>(last_)].message;
}

}  // namespace tandem
