#include "pipescan/vision/stripe_ray_caster.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

namespace pipescan::vision {

namespace {

// The [1 2 1] / 4 sample smoothing: its variance (px^2), and the share of the raw samples' noise
// variance that the centroid's noise model keeps. A smoothed sample alone keeps (1+4+1)/16, but
// neighbours are correlated; 0.5 puts the predicted sigma within about -20/+20 % of the observed
// scatter for stripe sigmas 1.2-2.2 px (tests/vision/test_stripe_ray_caster.cpp checks 1.6 px).
constexpr float kSmoothingVariance = 0.5f;
constexpr float kSmoothedVarianceShare = 0.5f;

// Four floats for the centroid's inner loop: GCC/Clang vector extensions, which compile to SSE2
// on x86-64, NEON on ARM, and plain scalar code elsewhere.
using Float4 = float __attribute__((vector_size(16)));

using Int4 = std::int32_t __attribute__((vector_size(16)));

inline Float4 splat(float value) {
  return Float4{value, value, value, value};
}
inline Int4 loadInt4(const std::int32_t* values) {
  Int4 result;
  std::memcpy(&result, values, sizeof result);
  return result;
}
// (sum of a, sum of b, sum of c, sum of d) by a 4x4 transpose.
inline Float4 sum4x4(Float4 a, Float4 b, Float4 c, Float4 d) {
  const Float4 ab =
      __builtin_shufflevector(a, b, 0, 4, 1, 5) + __builtin_shufflevector(a, b, 2, 6, 3, 7);
  const Float4 cd =
      __builtin_shufflevector(c, d, 0, 4, 1, 5) + __builtin_shufflevector(c, d, 2, 6, 3, 7);
  return __builtin_shufflevector(ab, cd, 0, 1, 4, 5) + __builtin_shufflevector(ab, cd, 2, 3, 6, 7);
}

// Minor-axis positions in 16.16 fixed point.
constexpr int kFixedBits = 16;
constexpr std::int32_t kFixedOne = 1 << kFixedBits;
constexpr float kMinorMargin = 1e-3f;
constexpr float kGreyPerRaw = 1.0f / static_cast<float>(kFixedOne);
constexpr float kGreyPerSmoothed = 0.25f * kGreyPerRaw;

// Mean over [f, 1 + f] (0 <= f < 1) of the linear interpolant of unit-spaced samples a, b, c.
inline float unitBoxMean(float a, float b, float c, float f) {
  return 0.5f * ((1.0f - f) * (a + f * (b - a) + b) + f * (b + b + f * (c - b)));
}

}  // namespace

StripeRayCaster::StripeRayCaster(int rayCount, const StripeOptions& options)
    : options_(options),
      directions_(static_cast<std::size_t>(std::max(rayCount, 1))),
      axes_(directions_.size()) {
  for (std::size_t i = 0; i < directions_.size(); ++i) {
    const double angle =
        2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(directions_.size());
    const double dx = std::sin(angle);
    const double dy = -std::cos(angle);
    directions_[i] = Eigen::Vector2f(static_cast<float>(dx), static_cast<float>(dy));
    RayAxis& axis = axes_[i];
    axis.xMajor = std::abs(dx) >= std::abs(dy);
    const double major = axis.xMajor ? dx : dy;
    const double minor = axis.xMajor ? dy : dx;
    axis.majorForward = major > 0.0;
    axis.majorPerT = static_cast<float>(std::abs(major));
    axis.tPerMajor = static_cast<float>(1.0 / std::abs(major));
    axis.minorPerU = static_cast<float>(minor / std::abs(major));
    axis.minorStepFixed =
        static_cast<std::int32_t>(std::lround(minor / std::abs(major) * kFixedOne));
  }
}

StripeHit StripeRayCaster::castRay(const cv::Mat& image, const Eigen::Vector2d& centrePx, int ray,
                                   double loPx, double hiPx) const {
  const Eigen::Vector2f& direction = directions_[static_cast<std::size_t>(ray)];
  const float cx = static_cast<float>(centrePx.x());
  const float cy = static_cast<float>(centrePx.y());
  const int lo = static_cast<int>(std::ceil(std::max(loPx, options_.minRadiusPx)));
  const int hi = static_cast<int>(std::floor(std::min(hiPx, options_.maxRadiusPx)));
  // Coarse search: nearest-pixel samples at unit steps, smoothed by [1 2 1] so that a single hot
  // pixel does not win over the stripe.
  int previous2 = -1;
  int previous1 = -1;
  int best = -1;
  int bestRadius = -1;
  const int maxX = image.cols - 1;
  const int maxY = image.rows - 1;
  for (int t = lo; t <= hi; ++t) {
    const int x = static_cast<int>(cx + static_cast<float>(t) * direction.x() + 0.5f);
    const int y = static_cast<int>(cy + static_cast<float>(t) * direction.y() + 0.5f);
    if (x < 0 || y < 0 || x > maxX || y > maxY) break;
    const int value = image.ptr<std::uint8_t>(y)[x];
    if (previous2 >= 0) {
      const int smoothed = previous2 + 2 * previous1 + value;
      if (smoothed > best) {
        best = smoothed;
        bestRadius = t - 1;
      }
    }
    previous2 = previous1;
    previous1 = value;
  }
  if (bestRadius < 0) {
    StripeHit none;
    none.reject = static_cast<std::uint8_t>(StripeReject::OutOfView);
    return none;
  }
  return refine(image, centrePx, ray, bestRadius);
}

StripeHit StripeRayCaster::refine(const cv::Mat& image, const Eigen::Vector2d& centrePx, int ray,
                                  double coarseRadiusPx) const {
  // The ray is sampled at whole pixels of its major axis (the image axis it runs closer to), so a
  // sample is two direct pixel reads interpolated along the minor axis only (in 16.16 fixed
  // point). Positions are measured in u, px along the major axis from the cast centre
  // (u = t * majorPerT, t: px along the ray); samples sit at unit steps of u.
  const RayAxis& axis = axes_[static_cast<std::size_t>(ray)];
  const int half = std::clamp(options_.fineHalfWindowPx, 2, kMaxHalfWindowPx);
  const float windowHalf = static_cast<float>(half) * axis.majorPerT;  // H, in u
  const float centreMajor = static_cast<float>(axis.xMajor ? centrePx.x() : centrePx.y());
  const float centreMinor = static_cast<float>(axis.xMajor ? centrePx.y() : centrePx.x());
  const auto rowStep = static_cast<std::ptrdiff_t>(image.step[0]);
  const std::ptrdiff_t majorUnit = axis.xMajor ? 1 : rowStep;
  const std::ptrdiff_t minorUnit = axis.xMajor ? rowStep : 1;
  const std::ptrdiff_t sampleStride = axis.majorForward ? majorUnit : -majorUnit;
  const int majorSize = axis.xMajor ? image.cols : image.rows;
  const float minorLimit = static_cast<float>((axis.xMajor ? image.rows : image.cols) - 1);
  const Float4 readVariance =
      splat(static_cast<float>(options_.readNoiseDn * options_.readNoiseDn));
  const Float4 gain = splat(static_cast<float>(options_.shotNoiseGainDn));
  const Float4 windowEdge = splat(windowHalf + 0.5f);
  const std::int32_t minorStep = axis.minorStepFixed;
  alignas(16) std::int32_t raw[kMaxSamples + 4];  // fixed point, 1 grey level = kFixedOne
  float centre = static_cast<float>(coarseRadiusPx) * axis.majorPerT;  // u
  StripeHit hit;
  StripeHit outOfView;
  outOfView.reject = static_cast<std::uint8_t>(StripeReject::OutOfView);
  const float saturationRaw = static_cast<float>(options_.saturationDn) * kFixedOne;
  // Re-centre the window on the estimate until it stops moving, so the window (and the
  // background line through its ends) is symmetric about the stripe and the centroid unbiased.
  for (int pass = 0; pass < 4; ++pass) {
    // Raw samples covering u in [centre - H - 2, centre + H + 2], smoothed by [1 2 1] / 4 to
    // u in [centre - H - 1, centre + H + 1]: the window [centre - H - 0.5, centre + H + 0.5]
    // with fractional end weights, and one more sample each side for the background boxes.
    const float first = centre - windowHalf - 2.0f;
    const float firstMajor =
        axis.majorForward ? std::ceil(centreMajor + first) : std::floor(centreMajor - first);
    if (!(firstMajor >= 0.0f && firstMajor <= static_cast<float>(majorSize - 1))) return outOfView;
    const float rawU0 = axis.majorForward ? firstMajor - centreMajor : centreMajor - firstMajor;
    const int rawCount = static_cast<int>(centre + windowHalf + 2.0f - rawU0) + 1;
    const float lastMajor =
        firstMajor + static_cast<float>(axis.majorForward ? rawCount - 1 : 1 - rawCount);
    if (!(lastMajor >= 0.0f && lastMajor <= static_cast<float>(majorSize - 1))) return outOfView;
    const float minor0 = centreMinor + axis.minorPerU * rawU0;
    const float minorLast = minor0 + axis.minorPerU * static_cast<float>(rawCount - 1);
    // A margin for the fixed-point step's rounding (< 1e-3 px over the samples).
    if (!(minor0 >= kMinorMargin && minorLast >= kMinorMargin &&
          minor0 < minorLimit - kMinorMargin && minorLast < minorLimit - kMinorMargin)) {
      return outOfView;
    }
    const std::uint8_t* pixel = image.data + static_cast<std::ptrdiff_t>(firstMajor) * majorUnit;
    auto minor = static_cast<std::int32_t>(minor0 * kFixedOne);
    for (int k = 0; k < rawCount; ++k, minor += minorStep, pixel += sampleStride) {
      const std::uint8_t* near = pixel + (minor >> kFixedBits) * minorUnit;
      const std::int32_t fraction = minor & (kFixedOne - 1);
      const std::int32_t a = near[0];
      raw[k] = (a << kFixedBits) + fraction * (near[minorUnit] - a);
    }
    // The [1 2 1] / 4 smoothing is symmetric, so it moves no centre; it averages the noise of
    // the clamped tails (the centroid's main noise source). Smoothed
    // sample k (of count) lies at raw k + 1; padding beyond rawCount reads zeros.
    const int count = rawCount - 2;
    const int blocks = (count + 3) / 4;
    std::memset(raw + rawCount, 0, 4 * sizeof raw[0]);
    const auto smoothed = [&](int k) {
      return static_cast<float>(raw[k] + 2 * raw[k + 1] + raw[k + 2]) * kGreyPerSmoothed;
    };
    const float u0 = rawU0 + 1.0f;
    // Linear background through the profile's means over the outermost unit of the window at
    // each end, [centre - H, centre - H + 1] and [centre + H - 1, centre + H], taken from the
    // samples' linear interpolant: symmetric about the centre whatever the sample phase.
    const float phase = centre - windowHalf - u0;  // in [0, 1)
    const float rightStart = phase + 2.0f * windowHalf - 1.0f;
    const int rightBox = static_cast<int>(rightStart);
    const float left = unitBoxMean(smoothed(0), smoothed(1), smoothed(2), phase);
    const float right =
        unitBoxMean(smoothed(rightBox), smoothed(rightBox + 1), smoothed(rightBox + 2),
                    rightStart - static_cast<float>(rightBox));
    const Float4 slope = splat((right - left) / (2.0f * windowHalf - 1.0f));
    const Float4 middle = splat(0.5f * (left + right));  // background at the centre
    // The centroid's moments and, over the samples that carry weight, the moments of their
    // noise variance (read + shot), from which the centroid's variance follows; four samples at
    // a time (padding samples lie outside the window and weigh nothing).
    const Float4 zero = splat(0.0f);
    const Float4 one = splat(1.0f);
    Float4 sumWeight = zero, sumFirst = zero, sumSecond = zero, sumThird = zero, peak = zero;
    Float4 rawPeak = zero;
    Float4 noise0 = zero, noise1 = zero, noise2 = zero;
    Float4 offset = splat(u0 - centre) + Float4{0.0f, 1.0f, 2.0f, 3.0f};
    for (int block = 0; block < blocks; ++block, offset += splat(4.0f)) {
      const Int4 raw0 = loadInt4(raw + 4 * block);
      const Int4 raw1 = loadInt4(raw + 4 * block + 1);
      const Int4 raw2 = loadInt4(raw + 4 * block + 2);
      const Float4 sample =
          __builtin_convertvector(raw0 + raw1 + raw1 + raw2, Float4) * splat(kGreyPerSmoothed);
      const Float4 distance = offset < zero ? -offset : offset;
      Float4 inside = windowEdge - distance;
      inside = inside < zero ? zero : inside;
      inside = inside > one ? one : inside;
      const Float4 background = middle + slope * offset;
      const Float4 excess = sample - background;
      // Clamped tail samples carry neither weight nor noise.
      const Float4 weight = excess > zero ? inside : zero;
      const Float4 weighted = weight * excess;
      // The contrast from the unsmoothed profile: smoothing lowers a narrow stripe's peak.
      const Float4 rawExcess =
          inside * (__builtin_convertvector(raw1, Float4) * splat(kGreyPerRaw) - background);
      peak = rawExcess > peak ? rawExcess : peak;
      const Float4 rawInside = inside > zero ? __builtin_convertvector(raw1, Float4) : zero;
      rawPeak = rawInside > rawPeak ? rawInside : rawPeak;
      const Float4 first1 = weighted * offset;
      const Float4 second = first1 * offset;
      sumWeight += weighted;
      sumFirst += first1;
      sumSecond += second;
      sumThird += second * offset;
      const Float4 variance = weight * weight * (readVariance + gain * sample);
      const Float4 variance1 = variance * offset;
      noise0 += variance;
      noise1 += variance1;
      noise2 += variance1 * offset;
    }
    const Float4 moments = sum4x4(sumWeight, sumFirst, sumSecond, sumThird);
    const Float4 noise = sum4x4(noise0, noise1, noise2, zero);
    const float totalWeight = moments[0];
    if (!(totalWeight > 0.0f)) {
      StripeHit none;
      none.reject = static_cast<std::uint8_t>(StripeReject::NotFound);
      return none;
    }
    const float shift = moments[1] / totalWeight;
    const float meanSecond = moments[2] / totalWeight;
    const float meanThird = moments[3] / totalWeight;
    // Centroid variance: sum over weighted samples of (offset - shift)^2 var(sample) / W^2.
    const float varianceSum =
        kSmoothedVarianceShare *
        std::max(noise[2] - 2.0f * shift * noise[1] + shift * shift * noise[0], 0.0f);
    hit.contrastDn = std::max(std::max(peak[0], peak[1]), std::max(peak[2], peak[3]));
    hit.saturated = std::max(std::max(rawPeak[0], rawPeak[1]), std::max(rawPeak[2], rawPeak[3])) >=
                    saturationRaw;
    // The smoothing adds its own variance (0.5 px^2) to the profile's; the third central
    // moment it leaves alone.
    const float variance = std::max(meanSecond - shift * shift - kSmoothingVariance, 0.0f);
    const float width = std::sqrt(variance);
    hit.widthPx = width * axis.tPerMajor;
    // Skewness of the profile: a stripe partly hidden behind a protrusion (or split by an edge)
    // is lopsided, and its centroid would sit off the true centre line.
    const float thirdCentral = meanThird - 3.0f * shift * meanSecond + 2.0f * shift * shift * shift;
    hit.skewness = variance > 0.0f ? thirdCentral / (variance * width) : 0.0f;
    hit.sigmaPx = std::sqrt(varianceSum) / totalWeight * axis.tPerMajor;
    hit.signalToNoise =
        totalWeight / std::sqrt(std::max(kSmoothedVarianceShare * noise[0], 1e-12f));
    centre += shift;
    // Centred to a quarter pixel the window's asymmetry biases the centroid by < 0.005 px
    // (tested): another pass would change nothing measurable.
    if (std::abs(shift) < 0.25f * axis.majorPerT) break;
  }
  hit.radiusPx = centre * axis.tPerMajor;
  // A clipped stripe: the centre of its flat top is what the centroid finds, symmetric as long
  // as the clipping is, but blooming and speckle on the plateau move it more than the noise
  // model says; its sigma gets a floor so that fusion weighs it fairly against the plane.
  hit.sigmaPx = std::max(hit.sigmaPx, static_cast<float>(hit.saturated ? options_.saturatedSigmaPx
                                                                       : options_.minSigmaPx));
  const bool bright = hit.contrastDn >= static_cast<float>(options_.minContrastDn) &&
                      hit.signalToNoise >= static_cast<float>(options_.minSignalToNoise);
  const bool shaped = hit.widthPx <= static_cast<float>(options_.maxWidthPx) &&
                      std::abs(hit.skewness) <= static_cast<float>(options_.maxSkewness);
  const bool inWindow =
      std::abs(hit.radiusPx - static_cast<float>(coarseRadiusPx)) <= static_cast<float>(half);
  hit.valid = bright && shaped && inWindow;
  hit.reject = static_cast<std::uint8_t>(
      hit.valid ? StripeReject::None
                : (!bright ? StripeReject::NotFound : StripeReject::Misshapen));
  return hit;
}

int StripeRayCaster::cast(const cv::Mat& image, const Eigen::Vector2d& centrePx,
                          const std::vector<float>& predictedRadiusPx,
                          std::vector<StripeHit>& hits) const {
  const int rays = rayCount();
  if (hits.size() != static_cast<std::size_t>(rays)) hits.resize(static_cast<std::size_t>(rays));
  const bool havePrediction = predictedRadiusPx.size() == static_cast<std::size_t>(rays);
  int validCount = 0;
  float neighbourRadius = -1.0f;
  for (int ray = 0; ray < rays; ++ray) {
    StripeHit hit;
    const float predicted =
        havePrediction ? predictedRadiusPx[static_cast<std::size_t>(ray)] : -1.0f;
    // Cheapest first: the stripe is continuous, so the neighbouring ray's radius is the best
    // guess; then the previous frame's radius for this ray; then the whole ray.
    if (neighbourRadius > 0.0f) {
      // Cheapest: the stripe barely moves between neighbouring rays, so refine straight from
      // the neighbour's radius; accept only a stripe that stayed well inside the window.
      hit = refine(image, centrePx, ray, neighbourRadius);
      if (hit.valid && std::abs(hit.radiusPx - neighbourRadius) > 2.0f) hit.valid = false;
    }
    if (!hit.valid && neighbourRadius > 0.0f) {
      hit = castRay(image, centrePx, ray,
                    neighbourRadius - static_cast<float>(options_.trackHalfWindowPx),
                    neighbourRadius + static_cast<float>(options_.trackHalfWindowPx));
      // A peak on the window's edge means the stripe lies outside it: search wider.
      if (hit.valid && std::abs(hit.radiusPx - neighbourRadius) >
                           static_cast<float>(options_.trackHalfWindowPx) - 1.5f) {
        hit.valid = false;
      }
    }
    if (!hit.valid && predicted > 0.0f) {
      hit = castRay(image, centrePx, ray,
                    predicted - static_cast<float>(options_.predictHalfWindowPx),
                    predicted + static_cast<float>(options_.predictHalfWindowPx));
    }
    if (!hit.valid && !havePrediction) {
      hit = castRay(image, centrePx, ray, options_.minRadiusPx, options_.maxRadiusPx);
    }
    hits[static_cast<std::size_t>(ray)] = hit;
    if (hit.valid) {
      ++validCount;
      neighbourRadius = hit.radiusPx;
    } else {
      neighbourRadius = -1.0f;
    }
  }
  return validCount;
}

}  // namespace pipescan::vision
