#pragma once

// Wet patches of the wall with a broad specular lobe: the glare of the cameras' own lights.

#include <cstdint>
#include <vector>

#include "pipescan/sim/frame_truth.h"
#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim::detail {

/// reflection.glare_patch_count patches drawn from the seed (centres uniform over the axial range
/// and the circumference, radii uniform), baked into a wetness map of 2 mm texels: 1 within half
/// a patch's radius, a raised-cosine fall to 0 at its radius, the largest where patches overlap.
/// The glare of a light at the camera (an IR illuminator, the colour camera's head-lamp) seen
/// from the camera at incidence theta is, in units of the same light's diffuse radiance on a
/// wall of albedo 1 facing it (Beckmann facets of rms slope m, the film's Fresnel reflectance F0
/// at the normal incidence of the facets that face the camera, the wall's diffuse reflectance
/// rho): F0 exp(-tan^2 theta / m^2) / (4 rho m^2 cos^5 theta), x wetness. Immutable after
/// construction; thread-safe.
class GlarePatches {
 public:
  GlarePatches(const ReflectionParams& reflection, double nominalRadiusMm, std::uint64_t seed);

  bool active() const { return !patches_.empty(); }
  const std::vector<GlarePatch>& patches() const { return patches_; }
  /// The wet film's coverage at (clock in turns, axial mm), [0, 1].
  float wetness(float clockTurns, float axialMm) const;
  /// The specular factor (see the class comment) for incidence cosine `cosIncidence`.
  float lobe(float cosIncidence) const;

 private:
  std::vector<GlarePatch> patches_;
  double film_;
  double roughness_;
  double wallReflectance_;
  float fromMm_ = 0.0f;
  float toMm_ = 0.0f;
  int cellsAround_ = 0;
  int cellsAlong_ = 0;
  float cellMm_ = 2.0f;
  float circumferenceMm_ = 0.0f;
  std::vector<float> map_;
};

}  // namespace pipescan::sim::detail
