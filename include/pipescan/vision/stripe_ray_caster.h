#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace pipescan::vision {

/// Tuning of the laser-stripe search along rays. Immutable once a caster is built.
struct StripeOptions {
  double minRadiusPx = 40.0;  ///< Search range along each ray from the ring centre, px.
  double maxRadiusPx = 700.0;
  int trackHalfWindowPx = 6;     ///< Coarse search ± around the neighbouring ray's radius.
  int predictHalfWindowPx = 30;  ///< Coarse search ± around the previous frame's radius.
  int fineHalfWindowPx = 5;      ///< Sub-pixel centroid window ±, px (about 3 stripe sigma).
  /// Absolute floor of the peak above the local background, 8-bit grey levels. Faintness
  /// relative to the ring is judged against the neighbouring stripes
  /// (RingTrackerOptions::minRelativeContrast), not here. Lower floors (12-15 DN) keep more of
  /// a ring's faintest sector but, measured on real_300, also let a wet pipe's reflections
  /// near the water line through.
  double minContrastDn = 18.0;
  /// The background-subtracted profile's integral over its noise (read + shot) must reach
  /// this: a stripe of 14 DN and sigma 1.6 px on a 40 DN wall gives ~8, pure noise ~1-3.
  double minSignalToNoise = 5.0;
  /// Floor of the per-point sigma: speckle and the stripe model's own limits, px.
  double minSigmaPx = 0.02;
  /// Floor of the sigma of a clipped (saturated) stripe: its flat top carries no centre
  /// information and its blooming differs between the cameras, px.
  double saturatedSigmaPx = 0.12;
  double saturationDn = 250.0;    ///< A raw sample at or above this is clipped.
  double maxWidthPx = 4.5;        ///< Wider (rms) profiles are blobs/reflections, rejected.
  double maxSkewness = 0.6;       ///< More lopsided profiles are partly occluded, rejected.
  double readNoiseDn = 2.0;       ///< Sensor read noise, for the per-point uncertainty.
  double shotNoiseGainDn = 0.25;  ///< Variance per grey level (photon transfer gain).
};

/// Why a ray has no valid stripe (StripeHit::reject), for the ring's missing-wall reasons.
enum class StripeReject : std::uint8_t {
  None = 0,
  NotFound = 1,   ///< Nothing above the noise floor on the ray (too faint or no laser there).
  OutOfView = 2,  ///< The search window left the image.
  Misshapen = 3,  ///< Too wide or lopsided: partly hidden, split by an edge, or a blob.
  LocalDip = 4,   ///< Much dimmer than its neighbours along the ring: partly hidden.
  Ambiguous = 5,  ///< Two stripes on the ray that continuity cannot tell apart (reflection).
};

/// What one ray found: the stripe centre at `radiusPx` from the cast centre, or nothing.
struct StripeHit {
  float radiusPx = 0.0f;       ///< Sub-pixel stripe centre along the ray, px from the centre.
  float contrastDn = 0.0f;     ///< Peak above the local background.
  float widthPx = 0.0f;        ///< RMS width of the background-subtracted profile.
  float skewness = 0.0f;       ///< Third standardised moment of the profile (0: symmetric).
  float sigmaPx = 0.0f;        ///< Expected 1-sigma error of radiusPx from image noise.
  float signalToNoise = 0.0f;  ///< The profile's integral over its noise.
  bool saturated = false;      ///< The profile's peak is clipped.
  /// Why the hit is not valid (StripeReject::None when valid, or before acceptance rules).
  std::uint8_t reject = 0;
  bool valid = false;
};

/// Casts a fixed number of rays from a centre in an 8-bit grey image and finds, on each, the
/// laser stripe's centre to sub-pixel accuracy: a coarse integer-step search for the brightest
/// smoothed sample (around the previous ray's or the previous frame's radius when known), then an
/// iterated, re-centred centroid over a linear-background-subtracted profile (sampled at whole
/// pixels of the ray's major image axis, interpolated along the other, smoothed [1 2 1]), which is
/// unbiased for symmetric stripe profiles (also saturated ones). Ray i points at image clock angle
/// 360 i / rayCount: ray 0 straight up (-y), increasing clockwise.
/// Preallocates everything at construction; cast() does not allocate. Bound to one thread.
class StripeRayCaster {
 public:
  StripeRayCaster(int rayCount, const StripeOptions& options);

  int rayCount() const { return static_cast<int>(directions_.size()); }
  /// Unit direction of ray i in image coordinates.
  const Eigen::Vector2f& direction(int ray) const {
    return directions_[static_cast<std::size_t>(ray)];
  }
  const StripeOptions& options() const { return options_; }

  /// Searches every ray from `centrePx`. `predictedRadiusPx` (rayCount entries or empty) holds
  /// the previous frame's radius per ray (<= 0: unknown). Results go to `hits` (resized once to
  /// rayCount by the caller or here on first use). Returns the number of valid hits.
  int cast(const cv::Mat& image, const Eigen::Vector2d& centrePx,
           const std::vector<float>& predictedRadiusPx, std::vector<StripeHit>& hits) const;

  /// Searches one ray over [loPx, hiPx]; exposed for tests and for tuning tools.
  StripeHit castRay(const cv::Mat& image, const Eigen::Vector2d& centrePx, int ray, double loPx,
                    double hiPx) const;

 private:
  /// How ray samples walk the pixel grid: whole pixels along the major axis (the image axis the
  /// ray runs closer to), interpolated along the minor one.
  struct RayAxis {
    bool xMajor = true;        ///< The major axis is x (else y).
    bool majorForward = true;  ///< The ray runs towards increasing major coordinate.
    float majorPerT = 1.0f;    ///< |major component| of the unit direction, in [1/sqrt 2, 1].
    float tPerMajor = 1.0f;    ///< 1 / majorPerT.
    float minorPerU = 0.0f;    ///< Minor px per major px along the ray (signed).
    std::int32_t minorStepFixed = 0;  ///< minorPerU in 16.16 fixed point.
  };
  static constexpr int kMaxHalfWindowPx = 16;
  static constexpr int kMaxSamples = 2 * kMaxHalfWindowPx + 6;

  StripeHit refine(const cv::Mat& image, const Eigen::Vector2d& centrePx, int ray,
                   double coarseRadiusPx) const;

  StripeOptions options_;
  std::vector<Eigen::Vector2f> directions_;
  std::vector<RayAxis> axes_;
};

}  // namespace pipescan::vision
