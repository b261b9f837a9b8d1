#include "laser_sheet.h"

#include <algorithm>
#include <array>
#include <numbers>

#include "counter_rng.h"
#include "ring_sectors.h"

namespace pipescan::sim::detail {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kPeakTableSize = 3600;
// Stream of the hot spots' phases (see counter_rng.h).
constexpr std::uint64_t kPeakStream = 0x1A5E4ull;

// Laser peak radiance around the ring: smooth, a few hot spots, between min and max; then the
// sectors' factors.
std::vector<float> peakTable(const ImagingParams& imaging, std::uint64_t seed,
                             const std::vector<RingSector>& sectors, double sectorEdgeDeg) {
  std::vector<float> table(kPeakTableSize);
  std::array<double, 4> phase{};
  for (std::size_t k = 0; k < phase.size(); ++k) {
    phase[k] = kTwoPi * unitFromHash(streamKey(seed, kPeakStream, k));
  }
  std::vector<double> shape(kPeakTableSize);
  double lo = 1e300;
  double hi = -1e300;
  for (int i = 0; i < kPeakTableSize; ++i) {
    const double a = kTwoPi * i / kPeakTableSize;
    shape[static_cast<std::size_t>(i)] =
        0.5 * std::cos(a + phase[0]) + 0.35 * std::cos(2 * a + phase[1]) +
        0.3 * std::cos(3 * a + phase[2]) + 0.15 * std::cos(5 * a + phase[3]);
    lo = std::min(lo, shape[static_cast<std::size_t>(i)]);
    hi = std::max(hi, shape[static_cast<std::size_t>(i)]);
  }
  for (int i = 0; i < kPeakTableSize; ++i) {
    const double s = (shape[static_cast<std::size_t>(i)] - lo) / (hi - lo);
    table[static_cast<std::size_t>(i)] = static_cast<float>(
        imaging.laserPeakMinDn + s * (imaging.laserPeakMaxDn - imaging.laserPeakMinDn));
  }
  if (sectors.empty()) return table;
  for (int i = 0; i < kPeakTableSize; ++i) {
    const double clockDeg = 360.0 * i / kPeakTableSize;
    float& value = table[static_cast<std::size_t>(i)];
    value = static_cast<float>(static_cast<double>(value) *
                               sectorFactor(sectors, sectorEdgeDeg, clockDeg));
  }
  return table;
}

}  // namespace

LaserSheet::LaserSheet(const LaserParams& laser, const ImagingParams& imaging,
                       const HarshParams& harsh, std::uint64_t seed, double nominalRadiusMm,
                       const WallTexture& texture, const std::vector<RingSector>& sectors,
                       double sectorEdgeDeg, double waterLaserAlbedo, double debrisAlbedo)
    : plane_(laser.planeInRig),
      emitterInRigMm_(laser.emitterInRigMm),
      sigmaMm_(imaging.laserSigmaMm),
      ghostRelativeIntensity_(harsh.ghostRelativeIntensity),
      ghostClockFromDeg_(harsh.ghostClockFromDeg),
      ghostClockToDeg_(harsh.ghostClockToDeg),
      ghostOffsetMm_(harsh.ghostOffsetMm),
      ghost_(harsh.ghostRelativeIntensity > 0.0),
      reachMm_(static_cast<float>(4.5 * imaging.laserSigmaMm + 4.0)),
      ghostOffsetMmF_(static_cast<float>(harsh.ghostOffsetMm)),
      nominalRadiusMm_(nominalRadiusMm),
      texture_(texture),
      waterLaserAlbedo_(waterLaserAlbedo),
      debrisAlbedo_(debrisAlbedo),
      peakTable_(peakTable(imaging, seed, sectors, sectorEdgeDeg)) {
  const Eigen::Vector3d n = plane_.normal;
  emitterAxisX_ = (Eigen::Vector3d::UnitX() - n.x() * n).normalized();
  emitterAxisUp_ = (-Eigen::Vector3d::UnitY() + n.y() * n).normalized();
}

double LaserSheet::peakAt(double clockTurns) const {
  const double position = clockTurns * kPeakTableSize;
  const int i0 = std::min(kPeakTableSize - 1, static_cast<int>(position));
  const int i1 = i0 + 1 == kPeakTableSize ? 0 : i0 + 1;
  const double f = position - i0;
  return static_cast<double>(peakTable_[static_cast<std::size_t>(i0)]) * (1.0 - f) +
         static_cast<double>(peakTable_[static_cast<std::size_t>(i1)]) * f;
}

double LaserSheet::reflectanceAt(const Hit& hit) const {
  if (hit.surface == Surface::Wall) {
    const double turns = detail::clockTurns(hit.clockRad);
    return static_cast<double>(
        texture_.laserAlbedo(static_cast<float>(turns), static_cast<float>(hit.pointPipe.z())));
  }
  return hit.surface == Surface::Debris ? debrisAlbedo_ : waterLaserAlbedo_;
}

double LaserSheet::emitterClockTurns(const Eigen::Vector3d& point, double* inPlaneMm) const {
  const Eigen::Vector3d fromEmitter = point - emitterInRigMm_;
  const Eigen::Vector3d inPlane = fromEmitter - plane_.normal.dot(fromEmitter) * plane_.normal;
  if (inPlaneMm) *inPlaneMm = inPlane.norm();
  double turns = std::atan2(inPlane.dot(emitterAxisX_), inPlane.dot(emitterAxisUp_)) / kTwoPi;
  turns -= std::floor(turns);
  return turns;
}

double LaserSheet::profileDn(double clockDeg) const {
  double turns = clockDeg / 360.0;
  turns -= std::floor(turns);
  return peakAt(turns);
}

double LaserSheet::peakRadiance(const Hit& hit, const geometry::RigidTransform& rigFromPipe) const {
  const Eigen::Vector3d point = rigFromPipe * hit.pointPipe;
  double emitterMm = 0.0;
  const double turns = emitterClockTurns(point, &emitterMm);
  if (!(emitterMm > 1e-6)) return 0.0;
  const Eigen::Vector3d fromEmitter = point - emitterInRigMm_;
  const Eigen::Vector3d inPlane = fromEmitter - plane_.normal.dot(fromEmitter) * plane_.normal;
  const Eigen::Vector3d normalRig = rigFromPipe.rotation * hit.normalPipe;
  const double cosLaser = std::max(0.0, -(inPlane / emitterMm).dot(normalRig));
  return peakAt(turns) * (nominalRadiusMm_ / emitterMm) * cosLaser * reflectanceAt(hit);
}

std::optional<double> LaserSheet::ghostTaper(double clockDeg) const {
  double from = std::fmod(ghostClockFromDeg_, 360.0);
  if (from < 0.0) from += 360.0;
  double span = std::fmod(ghostClockToDeg_ - ghostClockFromDeg_, 360.0);
  if (span < 0.0) span += 360.0;
  double into = clockDeg - from;
  if (into < 0.0) into += 360.0;
  if (!(into <= span)) return std::nullopt;
  constexpr double kTaperDeg = 10.0;
  const double edge = std::min(into, span - into);
  return edge >= kTaperDeg ? 1.0 : 0.5 * (1.0 - std::cos(kPi * edge / kTaperDeg));
}

double LaserSheet::radiance(const Hit& hit, const geometry::RigidTransform& rigFromPipe,
                            double footprintMm) const {
  const Eigen::Vector3d point = rigFromPipe * hit.pointPipe;
  const double distance = plane_.signedDistance(point);
  const double sigma = sigmaMm_;
  const double variance = sigma * sigma + footprintMm * footprintMm;
  const double amplitude = sigma / std::sqrt(variance);
  const double ghostDistance = distance - ghostOffsetMm_;
  const double reach2 = 4.5 * 4.5 * variance;
  if (distance * distance > reach2 && (!ghost_ || ghostDistance * ghostDistance > reach2)) {
    return 0.0;
  }
  const Eigen::Vector3d fromEmitter = point - emitterInRigMm_;
  const Eigen::Vector3d inPlane = fromEmitter - plane_.normal.dot(fromEmitter) * plane_.normal;
  const double emitterMm = inPlane.norm();
  if (!(emitterMm > 1e-6)) return 0.0;
  const Eigen::Vector3d normalRig = rigFromPipe.rotation * hit.normalPipe;
  // The sheet travels outward from the emitter; the surface faces back towards it.
  const double cosLaser = std::max(0.0, -(inPlane / emitterMm).dot(normalRig));
  double clockTurns = std::atan2(inPlane.dot(emitterAxisX_), inPlane.dot(emitterAxisUp_)) / kTwoPi;
  clockTurns -= std::floor(clockTurns);
  const double peak = peakAt(clockTurns);
  const double reflectance = reflectanceAt(hit);
  const double common = amplitude * peak * (nominalRadiusMm_ / emitterMm) * cosLaser * reflectance;
  double radiance = common * std::exp(-0.5 * distance * distance / variance);
  if (ghost_ && ghostDistance * ghostDistance <= reach2) {
    if (const std::optional<double> taper = ghostTaper(clockTurns * 360.0)) {
      radiance += ghostRelativeIntensity_ * *taper * common *
                  std::exp(-0.5 * ghostDistance * ghostDistance / variance);
    }
  }
  return radiance;
}

}  // namespace pipescan::sim::detail
