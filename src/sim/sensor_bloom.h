#pragma once

// Saturation of an IR sensor's pixels: blooming along the columns and a halo around hot spots.

#include <cstdint>
#include <vector>

#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim::detail {

/// Applied to the signal after the optical blur and before the noise: every pixel whose charge
/// (signal above black) exceeds the full well keeps the full well; of the excess E,
/// spill_fraction spills along the column (half up, half down), filling each pixel it reaches
/// to the full well and passing through full ones, until spent or max_spread_px from its pixel
/// (the rest is drained); halo_fraction spreads as a Gaussian of halo_sigma_px (cut at 3 sigma,
/// normalised over the cut); the rest goes to the anti-blooming drain. No pixel ends above the
/// full well. Bound to one thread (scratch buffers); apply() allocates only the first time it
/// meets more over-full pixels than before.
class SensorBloom {
 public:
  SensorBloom(const BloomParams& bloom, double blackLevelDn);

  bool active() const { return fullWellDn_ > 0.0f; }
  /// Blooms `signal` (DN including the black level, row-major `width` x `height`) in place.
  void apply(float* signal, int width, int height);
  /// The halo's reach from an over-full pixel, px (3 sigma, rounded up).
  int haloRadiusPx() const { return haloRadius_; }

 private:
  struct Excess {
    std::uint32_t pixel;
    float charge;
  };
  void spill(float* signal, int width, int height, const Excess& excess, int direction) const;

  float black_;
  float fullWellDn_;
  float spillFraction_;
  int maxSpreadPx_;
  float haloFraction_;
  int haloRadius_;
  std::vector<float> haloKernel_;  // (2 r + 1)^2, sums to 1
  std::vector<Excess> excess_;
};

}  // namespace pipescan::sim::detail
