#pragma once

// Laser speckle on the IR images: the coherent sheet scattered by the rough wall interferes in
// each camera's image, a multiplicative grain on the laser light only (the IR illuminator is
// incoherent).

#include <cstdint>
#include <vector>

#include "pipescan/sim/scenario_params.h"
#include "sensor_noise.h"

namespace pipescan::sim::detail {

/// Subjective speckle: the field at a pixel is a circular complex Gaussian (an image-plane
/// random walk of many scatterers), the intensity |E|^2 exponential with mean 1; the aperture
/// sets the grain: the intensity's autocovariance is |2 J1(x) / x|^2, x = pi r / (lambda N),
/// approximated here by exp(-x^2 / 4) (the same curvature at 0): the field is white complex
/// noise filtered by a Gaussian of sigma 0.45 lambda N (on the sensor; in pixels over the
/// pitch). Airy diameter of a grain 2.44 lambda N. The factor on the laser radiance is
/// 1 + contrast (I - 1): mean 1, standard deviation `contrast`. In time the pattern renews as
/// the ring moves over the wall: the field is cos(pi f / 2) A_k + sin(pi f / 2) A_{k+1} with A_k
/// independent fields at knots k = floor(z / decorrelation_mm), f the fraction (z the ring's
/// axial position on the wall), so it is frozen while the ring stands, and independent once the
/// ring has moved by twice decorrelation_mm. Each camera has its own pattern. Immutable after
/// construction; thread-safe.
class LaserSpeckle {
 public:
  LaserSpeckle(const SpeckleParams& speckle, std::uint64_t seed);

  bool active() const { return contrast_ > 0.0f; }
  /// Airy diameter of a grain on the sensor, px.
  double grainPx() const { return grainPx_; }
  /// Sigma of the field's Gaussian filter, px.
  double fieldSigmaPx() const { return sigmaPx_; }

  /// What one exposure's pattern depends on.
  struct Pattern {
    std::uint64_t keyA = 0;
    std::uint64_t keyB = 0;
    float weightA = 1.0f;
    float weightB = 0.0f;
  };
  /// The pattern of camera `stream` with the ring at axial position `ringAxialMm` on the wall.
  Pattern pattern(NoiseStream stream, double ringAxialMm) const;
  /// The factor on the laser radiance at pixel (u, v) of an image `width` wide.
  float factor(const Pattern& pattern, int u, int v, int width) const;

 private:
  float contrast_;
  double grainPx_;
  double sigmaPx_;
  double decorrelationMm_;
  std::uint64_t seed_;
  int radius_;
  std::vector<float> kernel_;  // (2 r + 1)^2 weights of the field filter
  float normalisation_;        // 1 / sum of the squared weights
  SensorNoise normal_;
};

}  // namespace pipescan::sim::detail
