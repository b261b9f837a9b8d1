#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace pipescan::map {

/// One ring point as the deviation map sees it, in slot order. Plain value type.
struct SectionSample {
  float clockDeg = 0.0f;     ///< Clock position about the ring centre, [0, 360).
  float axialMm = 0.0f;      ///< Offset along the pipe axis from the ring centre.
  float deviationMm = 0.0f;  ///< Deviation from round (RingPoint::deviationMm); not changed.
  /// In: the scan core's local deviation (RingPoint::localDeviationMm, wall minus fitted oval).
  /// Out: the same minus any smooth low-order shape left in it (see RingFilterOptions).
  float localMm = 0.0f;
  bool valid = false;     ///< Input: the point was measured.
  bool accepted = false;  ///< Output: valid and not rejected as a spike.
};

/// What RingDeviationFilter removes. Plain value type; validated by the filter's constructor.
struct RingFilterOptions {
  /// A point is a spike when it differs by more than this (mm) from the median of the valid
  /// points within despikeHalfWidth slots on either side. The median outvotes clusters of up
  /// to despikeHalfWidth outliers; real features wider than despikeHalfWidth + 1 slots are kept
  /// whole (their own side is the majority of the window). With 3000 rays on a 300 mm pipe a
  /// slot is 0.31 mm, so only features under 1.3 mm wide along the ring are removed.
  double outlierMm = 1.5;
  int despikeHalfWidth = 3;  ///< 1..8 slots.
  /// Harmonic orders of smooth shape removed from the local deviation before segmentation: the
  /// constant and orders 1..N, fitted robustly (points beyond 3 robust sigma excluded, so
  /// defects do not pull the fit). The scan core's local deviation already has its fitted oval
  /// removed; this second pass removes what a misfit left (a large defect pulling the scan
  /// core's fit, a centre error), so that it is not reported as a defect. 0: none. 0..4.
  int shapeHarmonics = 2;
};

/// Per-ring robust clean-up of the local deviation: rejects isolated spikes (an outlier among
/// its neighbours) and removes the ring's remaining smooth low-order shape. Rings covering less
/// than 10 of 12 clock sectors fall back to removing only the constant (the harmonics would be
/// ill-determined). Real-time: no allocation after the first ring of the largest size, no
/// exceptions in apply(). Bound to one thread.
class RingDeviationFilter {
 public:
  /// Throws InputError naming the option when `options` is out of range.
  explicit RingDeviationFilter(const RingFilterOptions& options);

  /// Filters one ring; `samples` in slot order, wrapping around. Sets `accepted` and `localMm`
  /// of every sample. Returns the number accepted.
  std::size_t apply(std::span<SectionSample> samples);

  /// Harmonic orders actually removed from the last ring (shapeHarmonics, or 0 on fall-back).
  int lastHarmonicsUsed() const { return lastHarmonics_; }
  const RingFilterOptions& options() const { return options_; }  ///< As constructed.

 private:
  void fitShape(std::span<SectionSample> samples);

  RingFilterOptions options_;
  std::vector<float> scratch_;
  std::vector<float> cosines_;  // of each sample's clock angle
  std::vector<float> sines_;
  int lastHarmonics_ = 0;
};

}  // namespace pipescan::map
