#pragma once

// Pixel noise of the simulated cameras: standard normal deviates from a counter-based hash of
// (seed, camera, frame, pixel), so a frame's noise does not depend on the frames before it.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "counter_rng.h"

namespace pipescan::sim::detail {

/// Noise streams, one per camera.
enum NoiseStream : std::uint64_t { kLeftNoise = 1, kRightNoise = 2, kRgbNoise = 3 };

/// A table of standard normal quantiles indexed by the top bits of a hash. Immutable after
/// construction; thread-safe.
class SensorNoise {
 public:
  SensorNoise();

  /// The key of camera `stream`'s noise in frame `frame` (pixels count on from it).
  static std::uint64_t frameKey(std::uint64_t seed, NoiseStream stream, std::int64_t frame) {
    return streamKey(seed, stream, static_cast<std::uint64_t>(frame) << 24);
  }

  /// Standard normal deviate of pixel `pixel` under `key`.
  float sample(std::uint64_t key, std::size_t pixel) const {
    const std::uint64_t h = mix64(key + pixel);
    return normalTable_[static_cast<std::size_t>(h >> (64 - kTableBits))];
  }

 private:
  static constexpr int kTableBits = 16;
  std::vector<float> normalTable_;
};

}  // namespace pipescan::sim::detail
