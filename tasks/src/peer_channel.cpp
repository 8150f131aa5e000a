#include "tandem/tasks/peer_channel.hpp"

#include <cmath>
#include <string>

#include "tandem/engine/trace_recorder.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {

void PeerChannelParams::validate() const {
  if (!(tick_s > 0.0) || !std::isfinite(tick_s)) {
    throw InputError("peer channel: 'tick_s' must be in (0, inf), got " + format_double(tick_s));
  }
  if (!(latency_s >= 0.0) || !std::isfinite(latency_s)) {
    throw InputError("peer channel: 'channel.latency_s' must be in [0, inf), got " +
                     format_double(latency_s));
  }
  if (!(drop_rate >= 0.0 && drop_rate < 1.0)) {
    throw InputError("peer channel: 'channel.drop_rate' must be in [0, 1), got " +
                     format_double(drop_rate));
  }
}

int PeerChannelParams::latency_ticks() const {
  return static_cast<int>(std::lround(latency_s / tick_s));
}

void add_peer_channel_params(std::vector<ParamSpec>& schema, double latency_s, double drop_rate) {
  schema.push_back(ParamSpec::real("channel.latency_s", latency_s, ParamRange::closed(0.0, 10.0),
                                   "s", "delay of peer messages, rounded to control ticks"));
  schema.push_back(ParamSpec::real("channel.drop_rate", drop_rate, {0.0, 1.0, false, true}, "",
                                   "probability that a peer message is lost"));
}

PeerChannelParams peer_channel_params(const ParamSet& params, double tick_s) {
  PeerChannelParams out;
  out.latency_s = params.real("channel.latency_s");
  out.drop_rate = params.real("channel.drop_rate");
  out.tick_s = tick_s;
  return out;
}

PeerChannel::PeerChannel(const PeerChannelParams& params) : params_(params) {
  params_.validate();
  ring_.resize(static_cast<std::size_t>(params_.latency_ticks()) + 1);
}

void PeerChannel::send(const PeerMessage& message, std::mt19937_64& rng) {
  Slot& slot = ring_[head_];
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
  head_ = (head_ + 1) % ring_.size();
  ++sent_;
}

const PeerMessage* PeerChannel::receive() {
  // After the send of tick n, head_ holds the message of tick n - latency (ring of latency + 1).
  if (sent_ >= static_cast<std::int64_t>(ring_.size())) {
    const Slot& slot = ring_[head_];
    if (slot.valid) {
      last_ = slot.message;
      has_last_ = true;
    }
  }
  return has_last_ ? &last_ : nullptr;
}

}  // namespace tandem
