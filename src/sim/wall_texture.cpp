#include "wall_texture.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "counter_rng.h"

namespace pipescan::sim::detail {

namespace {

constexpr int kPeriodMm = 2048;

// Periodic value noise on a lattice of `cellsU` x `cellsV` cells over the map, quintic-smoothed,
// in [-1, 1].
class ValueNoise {
 public:
  ValueNoise(int cellsU, int cellsV, std::uint64_t seed)
      : cellsU_(std::max(cellsU, 1)), cellsV_(std::max(cellsV, 1)) {
    values_.resize(static_cast<std::size_t>(cellsU_) * static_cast<std::size_t>(cellsV_));
    for (std::size_t i = 0; i < values_.size(); ++i) {
      values_[i] = static_cast<float>(2.0 * unitFromHash(streamKey(seed, 0x7E47ull, i)) - 1.0);
    }
  }

  // u, v in lattice units.
  double at(double u, double v) const {
    const double fu = std::floor(u);
    const double fv = std::floor(v);
    const int iu = static_cast<int>(fu);
    const int iv = static_cast<int>(fv);
    const double su = fade(u - fu);
    const double sv = fade(v - fv);
    const double v00 = value(iu, iv);
    const double v10 = value(iu + 1, iv);
    const double v01 = value(iu, iv + 1);
    const double v11 = value(iu + 1, iv + 1);
    const double top = v00 + su * (v10 - v00);
    const double bottom = v01 + su * (v11 - v01);
    return top + sv * (bottom - top);
  }

  int cellsU() const { return cellsU_; }
  int cellsV() const { return cellsV_; }

 private:
  static double fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }
  double value(int u, int v) const {
    const int wu = ((u % cellsU_) + cellsU_) % cellsU_;
    const int wv = ((v % cellsV_) + cellsV_) % cellsV_;
    return static_cast<double>(
        values_[static_cast<std::size_t>(wv) * static_cast<std::size_t>(cellsU_) +
                static_cast<std::size_t>(wu)]);
  }

  int cellsU_;
  int cellsV_;
  std::vector<float> values_;
};

// Fractal sum of value noise with feature sizes from `largestMm` down by halves, in about [-1, 1].
class Fractal {
 public:
  Fractal(int width, int period, double largestMm, int octaves, std::uint64_t seed) {
    double size = largestMm;
    for (int o = 0; o < octaves; ++o) {
      const int cellsU = std::max(1, static_cast<int>(std::lround(width / size)));
      const int cellsV = std::max(1, static_cast<int>(std::lround(period / size)));
      layers_.emplace_back(cellsU, cellsV, seed + static_cast<std::uint64_t>(o) * 7919ull);
      size *= 0.5;
    }
    width_ = width;
    period_ = period;
  }

  float at(int x, int y) const {
    double sum = 0.0;
    double amplitude = 1.0;
    double norm = 0.0;
    for (const ValueNoise& layer : layers_) {
      sum += amplitude *
             layer.at((x + 0.5) * layer.cellsU() / width_, (y + 0.5) * layer.cellsV() / period_);
      norm += amplitude;
      amplitude *= 0.55;
    }
    return static_cast<float>(sum / norm * 1.6);
  }

 private:
  std::vector<ValueNoise> layers_;
  int width_ = 1;
  int period_ = 1;
};

// A low-frequency Fractal baked on a grid of kCoarse texels and interpolated bilinearly: its
// finest octave spans many texels, so this loses nothing visible and saves most of the baking.
class CoarseFractal {
 public:
  static constexpr int kCoarse = 4;
  CoarseFractal(int width, int period, double largestMm, int octaves, std::uint64_t seed)
      : cellsU_(width / kCoarse + 2), cellsV_(period / kCoarse + 2) {
    const Fractal fractal(width, period, largestMm, octaves, seed);
    values_.resize(static_cast<std::size_t>(cellsU_) * static_cast<std::size_t>(cellsV_));
    for (int y = 0; y < cellsV_; ++y) {
      for (int x = 0; x < cellsU_; ++x) {
        values_[static_cast<std::size_t>(y) * static_cast<std::size_t>(cellsU_) +
                static_cast<std::size_t>(x)] =
            fractal.at(std::min(x * kCoarse, width - 1), std::min(y * kCoarse, period - 1));
      }
    }
  }
  float at(int x, int y) const {
    const int cx = x / kCoarse;
    const int cy = y / kCoarse;
    const float fx = static_cast<float>(x % kCoarse) / kCoarse;
    const float fy = static_cast<float>(y % kCoarse) / kCoarse;
    const std::size_t w = static_cast<std::size_t>(cellsU_);
    const float* row0 = &values_[static_cast<std::size_t>(cy) * w + static_cast<std::size_t>(cx)];
    const float* row1 = row0 + w;
    const float top = row0[0] + fx * (row0[1] - row0[0]);
    const float bottom = row1[0] + fx * (row1[1] - row1[0]);
    return top + fy * (bottom - top);
  }

 private:
  int cellsU_;
  int cellsV_;
  std::vector<float> values_;
};

float smoothstep(float edge0, float edge1, float x) {
  const float t = std::clamp((x - edge0) / (edge1 - edge0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

}  // namespace

WallTexture::WallTexture(double radiusMm, const ImagingParams& imaging, const WallLookParams& look,
                         std::uint64_t seed) {
  width_ = std::max(64, static_cast<int>(std::lround(2.0 * std::numbers::pi * radiusMm)));
  period_ = kPeriodMm;
  inversePeriod_ = 1.0f / static_cast<float>(period_);
  const std::size_t texels = static_cast<std::size_t>(width_) * static_cast<std::size_t>(period_);
  ir_.resize(texels);
  laser_.resize(texels);
  colour_.resize(4 * texels);
  const Fractal grain(width_, period_, 24.0, 4, seed + 11);  // 24 .. 3 mm
  const Fractal fine(width_, period_, 4.0, 2, seed + 13);    // 4 .. 2 mm
  const Fractal broad(width_, period_, 96.0, 2, seed + 17);  // 96 .. 48 mm: laser albedo
  const Fractal stains(width_, period_, 160.0, 4, seed + 19);
  const Fractal rust(width_, period_, 120.0, 5, seed + 23);
  const float contrast = static_cast<float>(imaging.textureContrast);
  const float laserContrast = static_cast<float>(imaging.laserAlbedoContrast);
  // Thresholds that make the requested share of the wall stained / rusty (noise ~ [-1, 1]).
  const float stainThreshold = 1.0f - 2.0f * static_cast<float>(look.stainAmount);
  const float rustThreshold = 1.0f - 2.0f * static_cast<float>(look.rustAmount);
  const float base[3] = {static_cast<float>(look.baseBgr.x() / 255.0),
                         static_cast<float>(look.baseBgr.y() / 255.0),
                         static_cast<float>(look.baseBgr.z() / 255.0)};
  constexpr float kStain[3] = {0.30f, 0.42f, 0.50f};  // brownish, BGR
  constexpr float kRust[3] = {0.10f, 0.25f, 0.55f};   // orange-brown, BGR
  for (int y = 0; y < period_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                            static_cast<std::size_t>(x);
      const float g = grain.at(x, y);
      const float f = fine.at(x, y);
      const float irAlbedo = std::clamp(1.0f + contrast * (0.75f * g + 0.25f * f), 0.05f, 7.99f);
      ir_[i] = static_cast<std::uint16_t>(std::lround(irAlbedo / kIrScale));
      laser_[i] = std::max(0.05f, 1.0f + laserContrast * broad.at(x, y));
      const float stain =
          look.stainAmount > 0.0
              ? 0.8f * smoothstep(stainThreshold - 0.15f, stainThreshold + 0.15f, stains.at(x, y))
              : 0.0f;
      const float rusty = look.rustAmount > 0.0 ? smoothstep(rustThreshold - 0.2f,
                                                             rustThreshold + 0.2f, rust.at(x, y))
                                                : 0.0f;
      const float shade = 1.0f + 0.12f * g + 0.05f * f;
      float colour[3];
      for (int c = 0; c < 3; ++c) {
        float value = base[c] * (1.0f - stain) + kStain[c] * base[c] * 1.6f * stain;
        value = value * (1.0f - rusty) + kRust[c] * (0.8f + 0.4f * f) * rusty;
        colour[c] = std::clamp(value * shade, 0.0f, 1.0f);
      }
      for (int c = 0; c < 3; ++c) {
        colour_[4 * i + static_cast<std::size_t>(c)] =
            static_cast<std::uint8_t>(std::lround(255.0f * colour[c]));
      }
      colour_[4 * i + 3] = 0;
    }
  }
}

}  // namespace pipescan::sim::detail
