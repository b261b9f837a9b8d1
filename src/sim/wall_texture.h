#pragma once

// Procedural wall textures of the simulator, baked once into unrolled maps (clock across, axial
// along, 1 mm texels, periodic along the pipe) and sampled bilinearly while rendering.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim::detail {

/// The baked maps. Immutable after construction; thread-safe.
class WallTexture {
 public:
  /// Maps for a wall of circumference 2 pi `radiusMm`.
  WallTexture(double radiusMm, const ImagingParams& imaging, const WallLookParams& look,
              std::uint64_t seed);

  /// IR albedo of the ambient wall (around 1) at clock `clockTurns` in [0, 1) and axial mm.
  float irAlbedo(float clockTurns, float axialMm) const {
    Texel texel;
    locate(clockTurns, axialMm, texel);
    const float v00 = ir_[texel.i00];
    const float v10 = ir_[texel.i10];
    const float v01 = ir_[texel.i01];
    const float v11 = ir_[texel.i11];
    const float top = v00 + texel.su * (v10 - v00);
    const float bottom = v01 + texel.su * (v11 - v01);
    return (top + texel.sv * (bottom - top)) * kIrScale;
  }
  /// Low-frequency IR reflectance seen by the laser (around 1).
  float laserAlbedo(float clockTurns, float axialMm) const {
    return sample(laser_, clockTurns, axialMm);
  }
  /// Colour reflectance, BGR in [0, 1].
  void bgr(float clockTurns, float axialMm, float out[3]) const {
    Texel texel;
    locate(clockTurns, axialMm, texel);
    const std::uint8_t* c00 = &colour_[4 * texel.i00];
    const std::uint8_t* c10 = &colour_[4 * texel.i10];
    const std::uint8_t* c01 = &colour_[4 * texel.i01];
    const std::uint8_t* c11 = &colour_[4 * texel.i11];
    for (int c = 0; c < 3; ++c) {
      const float top = c00[c] + texel.su * static_cast<float>(c10[c] - c00[c]);
      const float bottom = c01[c] + texel.su * static_cast<float>(c11[c] - c01[c]);
      out[c] = (top + texel.sv * (bottom - top)) * (1.0f / 255.0f);
    }
  }

 private:
  struct Texel {
    std::size_t i00, i10, i01, i11;
    float su, sv;
  };
  // floor() for |x| < 2^31 without a libm call (SSE2 has no rounding instruction).
  static int floorToInt(float x) {
    const int truncated = static_cast<int>(x);
    return truncated - (x < static_cast<float>(truncated) ? 1 : 0);
  }

  // Bilinear taps of (clock in [0, 1], axial mm); the axial coordinate wraps with the period.
  // Inline and free of integer division: this runs for every pixel.
  void locate(float clockTurns, float axialMm, Texel& texel) const {
    const float u = clockTurns * static_cast<float>(width_) - 0.5f;
    float v = axialMm - 0.5f;
    v -= static_cast<float>(period_) * static_cast<float>(floorToInt(v * inversePeriod_));
    int iu = floorToInt(u);
    int iv = floorToInt(v);
    texel.su = u - static_cast<float>(iu);
    texel.sv = v - static_cast<float>(iv);
    if (iu < 0) iu += width_;
    if (iu >= width_) iu -= width_;
    if (iv >= period_) iv -= period_;
    if (iv < 0) iv += period_;
    const int iu1 = iu + 1 == width_ ? 0 : iu + 1;
    const int iv1 = iv + 1 == period_ ? 0 : iv + 1;
    const std::size_t w = static_cast<std::size_t>(width_);
    texel.i00 = static_cast<std::size_t>(iv) * w + static_cast<std::size_t>(iu);
    texel.i10 = static_cast<std::size_t>(iv) * w + static_cast<std::size_t>(iu1);
    texel.i01 = static_cast<std::size_t>(iv1) * w + static_cast<std::size_t>(iu);
    texel.i11 = static_cast<std::size_t>(iv1) * w + static_cast<std::size_t>(iu1);
  }

  float sample(const std::vector<float>& map, float clockTurns, float axialMm) const {
    Texel texel;
    locate(clockTurns, axialMm, texel);
    const float top = map[texel.i00] + texel.su * (map[texel.i10] - map[texel.i00]);
    const float bottom = map[texel.i01] + texel.su * (map[texel.i11] - map[texel.i01]);
    return top + texel.sv * (bottom - top);
  }

  int width_ = 0;   // texels around
  int period_ = 0;  // texels (mm) along before the maps repeat
  float inversePeriod_ = 0.0f;
  // Compact maps (the renderer reads them for every pixel; size is cache misses): IR albedo as
  // 16-bit fixed point, colour as 8-bit BGR + pad, the laser albedo (stripe pixels only) float.
  static constexpr float kIrScale = 1.0f / 8192.0f;
  std::vector<std::uint16_t> ir_;
  std::vector<float> laser_;
  std::vector<std::uint8_t> colour_;  // B, G, R, pad per texel
};

}  // namespace pipescan::sim::detail
