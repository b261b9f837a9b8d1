#include "laser_speckle.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "counter_rng.h"

namespace pipescan::sim::detail {

namespace {

// Stream of the speckle fields (see counter_rng.h); one per camera.
constexpr std::uint64_t kSpeckleStream = 0x5BEC00ull;
// Filter radius: the Gaussian to 2.5 sigma, at most 4 px (N > 15 at 850 nm and 3 um pixels).
constexpr int kMaxRadiusPx = 4;

}  // namespace

LaserSpeckle::LaserSpeckle(const SpeckleParams& speckle, std::uint64_t seed)
    : contrast_(static_cast<float>(speckle.contrast)),
      grainPx_(2.44 * speckle.wavelengthNm * 1e-3 * speckle.fNumber / speckle.pixelPitchUm),
      sigmaPx_(0.45 * speckle.wavelengthNm * 1e-3 * speckle.fNumber / speckle.pixelPitchUm),
      decorrelationMm_(speckle.decorrelationMm),
      seed_(seed),
      radius_(std::min(kMaxRadiusPx, static_cast<int>(std::ceil(2.5 * sigmaPx_)))) {
  const int size = 2 * radius_ + 1;
  kernel_.resize(static_cast<std::size_t>(size * size));
  double squares = 0.0;
  for (int dy = -radius_; dy <= radius_; ++dy) {
    for (int dx = -radius_; dx <= radius_; ++dx) {
      const double weight = std::exp(-0.5 * (dx * dx + dy * dy) / (sigmaPx_ * sigmaPx_));
      kernel_[static_cast<std::size_t>((dy + radius_) * size + dx + radius_)] =
          static_cast<float>(weight);
      squares += weight * weight;
    }
  }
  normalisation_ = static_cast<float>(1.0 / squares);
}

LaserSpeckle::Pattern LaserSpeckle::pattern(NoiseStream stream, double ringAxialMm) const {
  const double position = ringAxialMm / decorrelationMm_;
  const double knot = std::floor(position);
  const double fraction = position - knot;
  const auto k = static_cast<std::int64_t>(knot);
  Pattern p;
  p.keyA = streamKey(seed_, kSpeckleStream + stream, static_cast<std::uint64_t>(k) << 24);
  p.keyB = streamKey(seed_, kSpeckleStream + stream, static_cast<std::uint64_t>(k + 1) << 24);
  p.weightA = static_cast<float>(std::cos(0.5 * std::numbers::pi * fraction));
  p.weightB = static_cast<float>(std::sin(0.5 * std::numbers::pi * fraction));
  return p;
}

float LaserSpeckle::factor(const Pattern& p, int u, int v, int width) const {
  // Per pixel of the white field two normals (real, imaginary) of each knot.
  float re = 0.0f;
  float im = 0.0f;
  const int size = 2 * radius_ + 1;
  for (int dy = -radius_; dy <= radius_; ++dy) {
    for (int dx = -radius_; dx <= radius_; ++dx) {
      const float weight = kernel_[static_cast<std::size_t>((dy + radius_) * size + dx + radius_)];
      // Pixels off the image still have a field (the scatterers do not stop at its edge).
      const auto pixel = static_cast<std::uint64_t>(
          static_cast<std::int64_t>(v + dy) * (width + 2 * kMaxRadiusPx) + (u + dx) +
          kMaxRadiusPx * (width + 2 * kMaxRadiusPx + 1));
      re += weight * (p.weightA * normal_.sample(p.keyA, 2 * pixel) +
                      p.weightB * normal_.sample(p.keyB, 2 * pixel));
      im += weight * (p.weightA * normal_.sample(p.keyA, 2 * pixel + 1) +
                      p.weightB * normal_.sample(p.keyB, 2 * pixel + 1));
    }
  }
  // E[re^2 + im^2] = 2 sum(w^2): the intensity has mean 1.
  const float intensity = 0.5f * (re * re + im * im) * normalisation_;
  return 1.0f + contrast_ * (intensity - 1.0f);
}

}  // namespace pipescan::sim::detail
