#pragma once

#include <cstdint>
#include <optional>

#include "pipescan/profile/ring_scan.h"

namespace pipescan::map {

/// Figures of one ring computed here (the diameters and ovality come from the scan core's
/// RingScan). Plain value type.
struct RingMetrics {
  /// Area enclosed by the measured cross-section (mm^2): the polygon of the valid points in slot
  /// order, in the plane perpendicular to the axis. nullopt when a gap between valid points
  /// exceeds kMaxAreaGapDeg (the chord would cut off more than 0.4 % of the area) or fewer than
  /// 16 points are valid.
  std::optional<double> areaMm2;
  /// 100 (1 - area / nominal area), + when the section is smaller than nominal; nullopt when
  /// the area or the nominal diameter is unknown.
  std::optional<double> capacityLossPct;
};

/// Largest angular gap between consecutive valid points for which an area is reported, deg.
/// A chord over a gap of angle a cuts off R^2 (a - sin a) / 2 of pi R^2: 0.38 % at 30 deg.
inline constexpr double kMaxAreaGapDeg = 30.0;

/// The cross-section area and the capacity loss of `ring` against a nominal inside diameter.
/// Pure; no allocation.
RingMetrics computeRingMetrics(const profile::RingScan& ring,
                               std::optional<double> nominalDiameterMm);

/// Per-run figures accumulated ring by ring in constant memory. Plain value type.
class RunMetrics {
 public:
  /// Adds one ring (valid or not) and its RingMetrics.
  void addRing(const profile::RingScan& ring, const RingMetrics& metrics);

  std::int64_t rings() const { return rings_; }            ///< Rings added (one per frame).
  std::int64_t validRings() const { return validRings_; }  ///< Rings with a fitted section.
  /// Over valid rings: mean of the fitted diameter, the smallest min diameter and the largest
  /// max diameter through the centre, max and mean ASTM F1216 ovality. nullopt without one.
  std::optional<double> meanDiameterMm() const;
  std::optional<double> minDiameterMm() const;
  std::optional<double> maxDiameterMm() const;
  std::optional<double> maxOvalityPct() const;
  std::optional<double> meanOvalityPct() const;
  /// Mean share of rays that gave a point, over all rings (valid or not).
  std::optional<double> meanCoveragePct() const;
  /// Over rings with an area: smallest and mean area, largest and mean capacity loss.
  std::optional<double> minAreaMm2() const;
  std::optional<double> meanAreaMm2() const;
  std::optional<double> maxCapacityLossPct() const;
  std::optional<double> meanCapacityLossPct() const;
  /// Distance range of the valid rings, mm.
  std::optional<double> firstDistanceMm() const;
  std::optional<double> lastDistanceMm() const;
  std::optional<double> minDistanceMm() const;
  std::optional<double> maxDistanceMm() const;

 private:
  std::int64_t rings_ = 0;
  std::int64_t validRings_ = 0;
  double diameterSum_ = 0.0;
  double minDiameter_ = 0.0;
  double maxDiameter_ = 0.0;
  double ovalitySum_ = 0.0;
  double maxOvality_ = 0.0;
  double coverageSum_ = 0.0;
  std::int64_t areaRings_ = 0;
  double areaSum_ = 0.0;
  double minArea_ = 0.0;
  std::int64_t capacityRings_ = 0;
  double capacitySum_ = 0.0;
  double maxCapacity_ = 0.0;
  double firstDistance_ = 0.0;
  double lastDistance_ = 0.0;
  double minDistance_ = 0.0;
  double maxDistance_ = 0.0;
};

}  // namespace pipescan::map
