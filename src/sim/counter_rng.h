#pragma once

// Counter-based random numbers for the simulator: every value is a hash of (seed, stream,
// counter), so a frame's noise does not depend on which frames were rendered before it.

#include <cstdint>

namespace pipescan::sim::detail {

/// SplitMix64's finaliser: a bijective 64-bit mix with full avalanche.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// A key for one stream of values (e.g. one camera of one frame).
inline std::uint64_t streamKey(std::uint64_t seed, std::uint64_t stream, std::uint64_t counter) {
  return mix64(mix64(seed ^ 0x5EED5EED5EEDull) + mix64(stream * 0xD1B54A32D192ED03ull) + counter);
}

/// Uniform double in [0, 1) from a hash value.
inline double unitFromHash(std::uint64_t hash) {
  return static_cast<double>(hash >> 11) * 0x1.0p-53;
}

/// Standard normal quantile (inverse CDF) for p in (0, 1): Acklam's rational approximation,
/// relative error below 1.2e-9.
double normalQuantile(double p);

}  // namespace pipescan::sim::detail
