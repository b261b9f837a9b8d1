#include "pipescan/map/run_metrics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "pipescan/map/cross_section_frame.h"

namespace pipescan::map {

RingMetrics computeRingMetrics(const profile::RingScan& ring,
                               std::optional<double> nominalDiameterMm) {
  RingMetrics metrics;
  if (!ring.valid || ring.points.empty()) return metrics;
  const CrossSectionFrame frame(ring.centerMm, ring.axis);
  const std::size_t n = ring.points.size();
  const double slotDeg = 360.0 / static_cast<double>(n);
  // Shoelace over the valid points in slot order; slots are cast at equal angles around the
  // ring, so a run of missing slots is the angular gap the closing chord spans.
  double twiceArea = 0.0;
  std::size_t valid = 0;
  std::size_t firstValid = 0;
  std::size_t previousSlot = 0;
  double maxGapDeg = 0.0;
  Eigen::Vector2d first = Eigen::Vector2d::Zero();
  Eigen::Vector2d previous = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const profile::RingPoint& point = ring.points[i];
    if (!point.valid || !point.positionMm.allFinite()) continue;
    const Eigen::Vector3f section = frame.toSection(point.positionMm);
    const Eigen::Vector2d xy(section.x(), section.y());
    if (valid == 0) {
      first = xy;
      firstValid = i;
    } else {
      twiceArea += previous.x() * xy.y() - xy.x() * previous.y();
      maxGapDeg = std::max(maxGapDeg, static_cast<double>(i - previousSlot) * slotDeg);
    }
    previous = xy;
    previousSlot = i;
    ++valid;
  }
  constexpr std::size_t kMinPoints = 16;
  if (valid < kMinPoints) return metrics;
  twiceArea += previous.x() * first.y() - first.x() * previous.y();
  maxGapDeg = std::max(maxGapDeg, static_cast<double>(firstValid + n - previousSlot) * slotDeg);
  if (maxGapDeg > kMaxAreaGapDeg) return metrics;
  metrics.areaMm2 = 0.5 * std::abs(twiceArea);
  if (nominalDiameterMm && *nominalDiameterMm > 0.0) {
    const double nominalArea = std::numbers::pi * 0.25 * *nominalDiameterMm * *nominalDiameterMm;
    metrics.capacityLossPct = 100.0 * (1.0 - *metrics.areaMm2 / nominalArea);
  }
  return metrics;
}

void RunMetrics::addRing(const profile::RingScan& ring, const RingMetrics& metrics) {
  ++rings_;
  if (std::isfinite(ring.coveragePct)) coverageSum_ += ring.coveragePct;
  if (!ring.valid) return;
  const bool first = validRings_ == 0;
  ++validRings_;
  diameterSum_ += ring.diameterMm;
  ovalitySum_ += ring.ovalityPct;
  minDiameter_ = first ? ring.minDiameterMm : std::min(minDiameter_, ring.minDiameterMm);
  maxDiameter_ = first ? ring.maxDiameterMm : std::max(maxDiameter_, ring.maxDiameterMm);
  maxOvality_ = first ? ring.ovalityPct : std::max(maxOvality_, ring.ovalityPct);
  if (first) firstDistance_ = ring.distanceMm;
  lastDistance_ = ring.distanceMm;
  minDistance_ = first ? ring.distanceMm : std::min(minDistance_, ring.distanceMm);
  maxDistance_ = first ? ring.distanceMm : std::max(maxDistance_, ring.distanceMm);
  if (metrics.areaMm2) {
    minArea_ = areaRings_ == 0 ? *metrics.areaMm2 : std::min(minArea_, *metrics.areaMm2);
    areaSum_ += *metrics.areaMm2;
    ++areaRings_;
  }
  if (metrics.capacityLossPct) {
    maxCapacity_ = capacityRings_ == 0 ? *metrics.capacityLossPct
                                       : std::max(maxCapacity_, *metrics.capacityLossPct);
    capacitySum_ += *metrics.capacityLossPct;
    ++capacityRings_;
  }
}

namespace {

std::optional<double> when(bool known, double value) {
  return known ? std::optional<double>(value) : std::nullopt;
}

}  // namespace

std::optional<double> RunMetrics::meanDiameterMm() const {
  return when(validRings_ > 0, diameterSum_ / static_cast<double>(validRings_));
}
std::optional<double> RunMetrics::minDiameterMm() const {
  return when(validRings_ > 0, minDiameter_);
}
std::optional<double> RunMetrics::maxDiameterMm() const {
  return when(validRings_ > 0, maxDiameter_);
}
std::optional<double> RunMetrics::maxOvalityPct() const {
  return when(validRings_ > 0, maxOvality_);
}
std::optional<double> RunMetrics::meanOvalityPct() const {
  return when(validRings_ > 0, ovalitySum_ / static_cast<double>(validRings_));
}
std::optional<double> RunMetrics::meanCoveragePct() const {
  return when(rings_ > 0, coverageSum_ / static_cast<double>(rings_));
}
std::optional<double> RunMetrics::minAreaMm2() const {
  return when(areaRings_ > 0, minArea_);
}
std::optional<double> RunMetrics::meanAreaMm2() const {
  return when(areaRings_ > 0, areaSum_ / static_cast<double>(areaRings_));
}
std::optional<double> RunMetrics::maxCapacityLossPct() const {
  return when(capacityRings_ > 0, maxCapacity_);
}
std::optional<double> RunMetrics::meanCapacityLossPct() const {
  return when(capacityRings_ > 0, capacitySum_ / static_cast<double>(capacityRings_));
}
std::optional<double> RunMetrics::firstDistanceMm() const {
  return when(validRings_ > 0, firstDistance_);
}
std::optional<double> RunMetrics::lastDistanceMm() const {
  return when(validRings_ > 0, lastDistance_);
}
std::optional<double> RunMetrics::minDistanceMm() const {
  return when(validRings_ > 0, minDistance_);
}
std::optional<double> RunMetrics::maxDistanceMm() const {
  return when(validRings_ > 0, maxDistance_);
}

}  // namespace pipescan::map
