#include "glare_patches.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "counter_rng.h"

namespace pipescan::sim::detail {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadPerDeg = kPi / 180.0;
// Stream of the patch draws (see counter_rng.h).
constexpr std::uint64_t kGlareStream = 0x61A4Eull;

}  // namespace

GlarePatches::GlarePatches(const ReflectionParams& r, double nominalRadiusMm, std::uint64_t seed)
    : film_(r.glareFilmReflectance),
      roughness_(std::tan(r.glareRoughnessDeg * kRadPerDeg)),
      wallReflectance_(r.wallReflectance) {
  if (r.glarePatchCount <= 0) return;
  std::uint64_t draw = 0;
  auto uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * unitFromHash(streamKey(seed, kGlareStream, draw++));
  };
  for (int k = 0; k < r.glarePatchCount; ++k) {
    GlarePatch patch;
    patch.axialMm = uniform(r.glareAxialFromMm, r.glareAxialToMm);
    patch.clockDeg = uniform(0.0, 360.0);
    patch.radiusMm = uniform(r.glareRadiusMinMm, r.glareRadiusMaxMm);
    patches_.push_back(patch);
  }
  circumferenceMm_ = static_cast<float>(2.0 * kPi * nominalRadiusMm);
  fromMm_ = static_cast<float>(r.glareAxialFromMm - r.glareRadiusMaxMm);
  toMm_ = static_cast<float>(r.glareAxialToMm + r.glareRadiusMaxMm);
  cellsAround_ = std::max(8, static_cast<int>(std::ceil(circumferenceMm_ / cellMm_)));
  cellsAlong_ = static_cast<int>(std::ceil((toMm_ - fromMm_) / cellMm_)) + 2;
  map_.assign(static_cast<std::size_t>(cellsAround_) * static_cast<std::size_t>(cellsAlong_), 0.0f);
  const double arcPerCell = static_cast<double>(circumferenceMm_) / cellsAround_;
  for (int v = 0; v < cellsAlong_; ++v) {
    const double z = static_cast<double>(fromMm_) + v * static_cast<double>(cellMm_);
    for (int u = 0; u < cellsAround_; ++u) {
      const double arc = u * arcPerCell;
      float& cell = map_[static_cast<std::size_t>(v) * static_cast<std::size_t>(cellsAround_) +
                         static_cast<std::size_t>(u)];
      for (const GlarePatch& patch : patches_) {
        double dArc = std::fmod(std::abs(arc - patch.clockDeg * kRadPerDeg * nominalRadiusMm),
                                static_cast<double>(circumferenceMm_));
        dArc = std::min(dArc, static_cast<double>(circumferenceMm_) - dArc);
        const double distance = std::hypot(dArc, z - patch.axialMm);
        if (distance >= patch.radiusMm) continue;
        const double half = 0.5 * patch.radiusMm;
        const double w =
            distance <= half ? 1.0 : 0.5 * (1.0 + std::cos(kPi * (distance - half) / half));
        cell = std::max(cell, static_cast<float>(w));
      }
    }
  }
}

float GlarePatches::wetness(float clockTurns, float axialMm) const {
  if (map_.empty() || !(axialMm > fromMm_ && axialMm < toMm_)) return 0.0f;
  const float fu = clockTurns * static_cast<float>(cellsAround_);
  const float fv = (axialMm - fromMm_) / cellMm_;
  const int u0 = std::min(cellsAround_ - 1, std::max(0, static_cast<int>(fu)));
  const int v0 = std::min(cellsAlong_ - 2, std::max(0, static_cast<int>(fv)));
  const int u1 = u0 + 1 == cellsAround_ ? 0 : u0 + 1;
  const float su = std::clamp(fu - static_cast<float>(u0), 0.0f, 1.0f);
  const float sv = std::clamp(fv - static_cast<float>(v0), 0.0f, 1.0f);
  const std::size_t w = static_cast<std::size_t>(cellsAround_);
  const std::size_t r0 = static_cast<std::size_t>(v0) * w;
  const std::size_t r1 = r0 + w;
  const float top =
      map_[r0 + static_cast<std::size_t>(u0)] +
      su * (map_[r0 + static_cast<std::size_t>(u1)] - map_[r0 + static_cast<std::size_t>(u0)]);
  const float bottom =
      map_[r1 + static_cast<std::size_t>(u0)] +
      su * (map_[r1 + static_cast<std::size_t>(u1)] - map_[r1 + static_cast<std::size_t>(u0)]);
  return top + sv * (bottom - top);
}

float GlarePatches::lobe(float cosIncidence) const {
  const double c = std::clamp(static_cast<double>(cosIncidence), 1e-3, 1.0);
  const double tan2 = (1.0 - c * c) / (c * c);
  const double m2 = roughness_ * roughness_;
  // The facets that send the light back to a camera beside it face it: the light meets them
  // at normal incidence, so the film's Fresnel reflectance is F0 whatever the wall's angle.
  const double c5 = c * c * c * c * c;
  return static_cast<float>(film_ * std::exp(-tan2 / m2) / (4.0 * wallReflectance_ * m2 * c5));
}

}  // namespace pipescan::sim::detail
