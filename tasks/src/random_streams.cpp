#include "tandem/tasks/random_streams.hpp"

namespace tandem {

std::string_view rng_stream_name(RngStream stream) {
  switch (stream) {
    case RngStream::kInit:
      return "init";
    case RngStream::kNoise:
      return "noise";
    case RngStream::kChannel:
      return "channel";
    case RngStream::kTutor:
      return "tutor";
    case RngStream::kVision:
      return "vision";
  }
  return "";
}

RandomStreams::RandomStreams(std::uint64_t seed) : seed_(seed) {
  constexpr std::uint32_t kTag = 0x74616e64U;  // "tand"
  for (int s = 0; s < kStreams; ++s) {
    std::seed_seq sequence{static_cast<std::uint32_t>(seed & 0xffffffffU),
                           static_cast<std::uint32_t>(seed >> 32U), static_cast<std::uint32_t>(s),
                           kTag};
    generators_[s].seed(sequence);
  }
}

double uniform_symmetric(std::mt19937_64& rng, double half_width) {
  if (half_width == 0.0) return 0.0;
  return half_width * (2.0 * std::generate_canonical<double, 53>(rng) - 1.0);
}

}  // namespace tandem
