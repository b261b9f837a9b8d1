#include "mirror_sheet.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pipescan::sim::detail {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kWaterIndex = 1.333;
constexpr double kTaperDeg = 10.0;
// Consecutive landing points further apart than this are not one curve (the fan jumps from the
// wall to the water, or across a defect's edge).
constexpr double kMaxSegmentMm = 15.0;

}  // namespace

double waterFresnel(double cosIncidence) {
  const double ci = std::clamp(cosIncidence, 0.0, 1.0);
  const double si2 = 1.0 - ci * ci;
  const double ct = std::sqrt(std::max(0.0, 1.0 - si2 / (kWaterIndex * kWaterIndex)));
  const double rs = (ci - kWaterIndex * ct) / (ci + kWaterIndex * ct);
  const double rp = (ct - kWaterIndex * ci) / (ct + kWaterIndex * ci);
  return 0.5 * (rs * rs + rp * rp);
}

MirrorSheet::MirrorSheet(const WallRayCaster& caster, const LaserSheet& laser,
                         const ReflectionParams& reflection)
    : caster_(caster),
      laser_(laser),
      wallReflectance_(reflection.wallReflectance),
      wetFromDeg_(std::fmod(std::fmod(reflection.wetClockFromDeg, 360.0) + 360.0, 360.0)),
      wetSpanDeg_(std::fmod(
          std::fmod(reflection.wetClockToDeg - reflection.wetClockFromDeg, 360.0) + 360.0, 360.0)),
      wet_(reflection.wetClockToDeg != reflection.wetClockFromDeg),
      waterMirror_(reflection.waterMirror && caster.pipe().waterSurfaceYMm().has_value()),
      active_(wet_ || waterMirror_),
      reachMm_(static_cast<float>(4.5 * laser.sigmaMm() + 4.0)) {
  // A span that wraps to 0 (e.g. 0 to 360) is the whole circle.
  if (wet_ && wetSpanDeg_ == 0.0) wetSpanDeg_ = 360.0;
  samples_.resize(kSamples);
  binLowMm_.resize(kBins);
  binHighMm_.resize(kBins);
  binStart_.resize(kBins + 1);
  binCounts_.resize(kBins);
  binSegments_.reserve(4 * kSamples);
}

double MirrorSheet::wetTaper(double clockDeg) const {
  if (!wet_) return 0.0;
  if (wetSpanDeg_ >= 360.0) return 1.0;
  double into = std::fmod(clockDeg - wetFromDeg_, 360.0);
  if (into < 0.0) into += 360.0;
  if (into > wetSpanDeg_) return 0.0;
  const double edge = std::min(into, wetSpanDeg_ - into);
  return edge >= kTaperDeg ? 1.0 : 0.5 * (1.0 - std::cos(kPi * edge / kTaperDeg));
}

void MirrorSheet::build(const geometry::RigidTransform& pipeFromRig) {
  const Eigen::Vector3d emitter = pipeFromRig * laser_.emitterInRigMm();
  const Eigen::Vector3d planeNormal = pipeFromRig.rotation * laser_.plane().normal;
  for (int k = 0; k < kSamples; ++k) {
    Sample& sample = samples_[static_cast<std::size_t>(k)];
    sample = Sample{};
    const double clock = kTwoPi * k / kSamples;
    // The sheet's ray at this clock about the emitter (LaserSheet's clock basis).
    const Eigen::Vector3d towardsRig = laser_.emitterClockBasisX() * std::sin(clock) +
                                       laser_.emitterClockBasisUp() * std::cos(clock);
    const Eigen::Vector3d dir = (pipeFromRig.rotation * towardsRig).normalized();
    const Hit first = caster_.cast(emitter, dir);
    if (first.surface == Surface::None) continue;
    double share = 0.0;
    if (first.surface == Surface::Wall) {
      share = wetTaper(first.clockRad * 180.0 / kPi + (first.clockRad < 0.0 ? 360.0 : 0.0));
    } else if (waterMirror_) {
      share = 1.0;
    }
    if (!(share > 0.0)) continue;
    const Eigen::Vector3d& n = first.normalPipe;  // into the pipe
    const double cosIncidence = -dir.dot(n);
    if (!(cosIncidence > 0.0)) continue;
    const Eigen::Vector3d reflected = dir + 2.0 * cosIncidence * n;
    const Hit landing = caster_.cast(first.pointPipe + 1e-3 * reflected, reflected);
    if (landing.surface == Surface::None) continue;
    sample.valid = true;
    sample.reflectedAtMm = first.pointPipe;
    sample.landsAtMm = landing.pointPipe;
    sample.sheetNormal = (planeNormal - 2.0 * planeNormal.dot(n) * n).normalized();
    sample.fresnel = share * waterFresnel(cosIncidence);
    // The profile at this clock, over the wall's diffuse reflectance (the direct ring's peak is
    // that of a wall of reflectance 1 in these units).
    sample.peakDn = laser_.profileDn(360.0 * k / kSamples) * sample.fresnel / wallReflectance_;
    sample.landClockTurns = clockTurns(landing.clockRad);
  }
  // The landing points' distances from the laser plane: the pixels' first screen.
  nearFromMm_ = 1e30f;
  nearToMm_ = -1e30f;
  const geometry::RigidTransform rigFromPipe = pipeFromRig.inverse();
  for (const Sample& sample : samples_) {
    if (!sample.valid) continue;
    const float distance =
        static_cast<float>(laser_.plane().signedDistance(rigFromPipe * sample.landsAtMm));
    nearFromMm_ = std::min(nearFromMm_, distance - reachMm_);
    nearToMm_ = std::max(nearToMm_, distance + reachMm_);
  }
  // The reflected fan's spreading: power per unit length of the landing curve, relative to
  // the direct ring's R dphi (the direct model's R / distance x cosine is the same measure).
  const double dPhi = kTwoPi / kSamples;
  for (int k = 0; k < kSamples; ++k) {
    Sample& sample = samples_[static_cast<std::size_t>(k)];
    if (!sample.valid) continue;
    const Sample& before = samples_[static_cast<std::size_t>((k + kSamples - 1) % kSamples)];
    const Sample& after = samples_[static_cast<std::size_t>((k + 1) % kSamples)];
    double length = 0.0;
    double steps = 0.0;
    if (before.valid && (before.landsAtMm - sample.landsAtMm).norm() < kMaxSegmentMm) {
      length += (before.landsAtMm - sample.landsAtMm).norm();
      steps += 1.0;
    }
    if (after.valid && (after.landsAtMm - sample.landsAtMm).norm() < kMaxSegmentMm) {
      length += (after.landsAtMm - sample.landsAtMm).norm();
      steps += 1.0;
    }
    const double focus =
        steps > 0.0
            ? std::min(kMaxFocus, laser_.nominalRadiusMm() * steps * dPhi / std::max(length, 1e-9))
            : 1.0;
    sample.peakDn *= focus;
  }
  // Bin the segments by the landing clock.
  std::fill(binCounts_.begin(), binCounts_.end(), 0u);
  std::fill(binLowMm_.begin(), binLowMm_.end(), 1e30f);
  std::fill(binHighMm_.begin(), binHighMm_.end(), -1e30f);
  auto binsOf = [](double turnsA, double turnsB, int& first, int& count) {
    double a = turnsA * kBins;
    double b = turnsB * kBins;
    if (b - a > 0.5 * kBins) b -= kBins;
    if (a - b > 0.5 * kBins) b += kBins;
    first = static_cast<int>(std::floor(std::min(a, b))) - 1;
    count = static_cast<int>(std::floor(std::max(a, b))) + 2 - first;
  };
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      binStart_[0] = 0;
      for (int b = 0; b < kBins; ++b) binStart_[b + 1] = binStart_[b] + binCounts_[b];
      binSegments_.resize(binStart_[kBins]);
      std::fill(binCounts_.begin(), binCounts_.end(), 0u);
    }
    for (int k = 0; k < kSamples; ++k) {
      const Sample& a = samples_[static_cast<std::size_t>(k)];
      const Sample& b = samples_[static_cast<std::size_t>((k + 1) % kSamples)];
      if (!a.valid || !b.valid || (a.landsAtMm - b.landsAtMm).norm() >= kMaxSegmentMm) continue;
      int first = 0;
      int count = 0;
      binsOf(a.landClockTurns, b.landClockTurns, first, count);
      const float low = static_cast<float>(std::min(a.landsAtMm.z(), b.landsAtMm.z())) - reachMm_;
      const float high = static_cast<float>(std::max(a.landsAtMm.z(), b.landsAtMm.z())) + reachMm_;
      for (int j = 0; j < count; ++j) {
        const int bin = ((first + j) % kBins + kBins) % kBins;
        if (pass == 0) {
          ++binCounts_[static_cast<std::size_t>(bin)];
          binLowMm_[static_cast<std::size_t>(bin)] =
              std::min(binLowMm_[static_cast<std::size_t>(bin)], low);
          binHighMm_[static_cast<std::size_t>(bin)] =
              std::max(binHighMm_[static_cast<std::size_t>(bin)], high);
        } else {
          binSegments_[binStart_[static_cast<std::size_t>(bin)] +
                       binCounts_[static_cast<std::size_t>(bin)]++] = static_cast<std::uint32_t>(k);
        }
      }
    }
  }
}

bool MirrorSheet::mayLight(float clockTurns, float zMm) const {
  const int bin = std::min(kBins - 1, static_cast<int>(clockTurns * kBins));
  return zMm >= binLowMm_[static_cast<std::size_t>(bin)] &&
         zMm <= binHighMm_[static_cast<std::size_t>(bin)];
}

template <typename Visit>
void MirrorSheet::forEachSegment(const Eigen::Vector3d& p, Visit visit) const {
  double turns = std::atan2(p.x(), -p.y()) / kTwoPi;
  turns -= std::floor(turns);
  const int bin = std::min(kBins - 1, static_cast<int>(turns * kBins));
  for (std::uint32_t j = binStart_[static_cast<std::size_t>(bin)];
       j < binStart_[static_cast<std::size_t>(bin) + 1]; ++j) {
    const std::uint32_t k = binSegments_[j];
    const Sample& a = samples_[k];
    const Sample& b = samples_[(k + 1) % kSamples];
    const Eigen::Vector3d d = b.landsAtMm - a.landsAtMm;
    const double u = (p - a.landsAtMm).dot(d) / d.squaredNorm();
    if (!(u >= 0.0 && u < 1.0)) continue;
    const Eigen::Vector3d normal = ((1.0 - u) * a.sheetNormal + u * b.sheetNormal).normalized();
    const double delta = (p - (a.landsAtMm + u * d)).dot(normal);
    visit(a, b, u, delta);
  }
}

double MirrorSheet::radiance(const Eigen::Vector3d& pointPipe, double reflectance,
                             double footprintMm) const {
  const double sigma = laser_.sigmaMm();
  const double variance = sigma * sigma + footprintMm * footprintMm;
  const double amplitude = sigma / std::sqrt(variance);
  const double reach2 = 4.5 * 4.5 * variance;
  double light = 0.0;
  forEachSegment(pointPipe, [&](const Sample& a, const Sample& b, double u, double delta) {
    if (delta * delta > reach2) return;
    const double peak = (1.0 - u) * a.peakDn + u * b.peakDn;
    light += amplitude * peak * reflectance * std::exp(-0.5 * delta * delta / variance);
  });
  return light;
}

double MirrorSheet::distanceMm(const Eigen::Vector3d& pointPipe) const {
  double nearest = 1e30;
  forEachSegment(pointPipe, [&](const Sample&, const Sample&, double, double delta) {
    nearest = std::min(nearest, std::abs(delta));
  });
  return nearest;
}

}  // namespace pipescan::sim::detail
