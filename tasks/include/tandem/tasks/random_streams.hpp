#pragma once

#include <cstdint>
#include <random>
#include <string_view>

namespace tandem {

/// The named sources of randomness of a run. Each has its own generator derived from the run's
/// seed and the stream's name, so that what one stream draws never shifts another: `compare`
/// gives every controller the same sensor noise for the same seed even when one controller's
/// channel drops messages and another's has no channel at all.
enum class RngStream {
  kInit,     ///< initial states and offsets
  kNoise,    ///< sensor noise (positions, forces, F/T)
  kChannel,  ///< peer-channel drops
  kTutor,    ///< a simulated tutor's pushes and gestures
  kVision,   ///< vision estimates of object poses
};

/// Name of a stream as used in documentation ("noise", "channel", ...).
std::string_view rng_stream_name(RngStream stream);

/// One std::mt19937_64 per RngStream, each seeded with std::seed_seq{seed (two 32-bit words),
/// stream index, a tag}: a portable, documented derivation, the same on every platform.
class RandomStreams {
 public:
  explicit RandomStreams(std::uint64_t seed);
  std::uint64_t seed() const { return seed_; }
  std::mt19937_64& operator[](RngStream stream) { return generators_[static_cast<int>(stream)]; }

 private:
  static constexpr int kStreams = 5;
  std::uint64_t seed_;
  std::mt19937_64 generators_[kStreams];
};

/// Uniform sample in [-half_width, half_width]; draws nothing when half_width is 0.
double uniform_symmetric(std::mt19937_64& rng, double half_width);

}  // namespace tandem
