#include "pipescan/vision/stripe_ray_caster.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pipescan::vision {

namespace {

// Bilinear sample of an 8-bit image; the caller guarantees 0 <= x < w-1, 0 <= y < h-1.
inline float sampleBilinear(const cv::Mat& image, float x, float y) {
  const int x0 = static_cast<int>(x);
  const int y0 = static_cast<int>(y);
  const float fx = x - static_cast<float>(x0);
  const float fy = y - static_cast<float>(y0);
  const std::uint8_t* row0 = image.ptr<std::uint8_t>(y0) + x0;
  const std::uint8_t* row1 = row0 + image.step[0];
  const float top = static_cast<float>(row0[0]) + fx * static_cast<float>(row0[1] - row0[0]);
  const float bottom = static_cast<float>(row1[0]) + fx * static_cast<float>(row1[1] - row1[0]);
  return top + fy * (bottom - top);
}

inline bool insideForBilinear(const cv::Mat& image, float x, float y) {
  return x >= 0.0f && y >= 0.0f && x < static_cast<float>(image.cols - 1) &&
         y < static_cast<float>(image.rows - 1);
}

}  // namespace

StripeRayCaster::StripeRayCaster(int rayCount, const StripeOptions& options)
    : options_(options), directions_(static_cast<std::size_t>(std::max(rayCount, 1))) {
  for (std::size_t i = 0; i < directions_.size(); ++i) {
    const double angle =
        2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(directions_.size());
    directions_[i] =
        Eigen::Vector2f(static_cast<float>(std::sin(angle)), static_cast<float>(-std::cos(angle)));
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
  if (bestRadius < 0) return {};
  return refine(image, centrePx, direction, bestRadius);
}

StripeHit StripeRayCaster::refine(const cv::Mat& image, const Eigen::Vector2d& centrePx,
                                  const Eigen::Vector2f& direction, double coarseRadiusPx) const {
  constexpr int kMaxWindow = 16;
  const int half = std::clamp(options_.fineHalfWindowPx, 2, kMaxWindow);
  const int count = 2 * half + 1;
  float samples[2 * kMaxWindow + 1];
  const float cx = static_cast<float>(centrePx.x());
  const float cy = static_cast<float>(centrePx.y());
  float centre = static_cast<float>(coarseRadiusPx);
  StripeHit hit;
  // Re-centre the window on the estimate until it stops moving, so the window (and the
  // background line through its ends) is symmetric about the stripe and the centroid unbiased.
  for (int pass = 0; pass < 4; ++pass) {
    for (int j = 0; j < count; ++j) {
      const float t = centre + static_cast<float>(j - half);
      const float x = cx + t * direction.x();
      const float y = cy + t * direction.y();
      if (!insideForBilinear(image, x, y)) return {};
      samples[j] = sampleBilinear(image, x, y);
    }
    // Linear background through the means of the two outermost samples at each end.
    const float left = 0.5f * (samples[0] + samples[1]);
    const float right = 0.5f * (samples[count - 1] + samples[count - 2]);
    const float slope = (right - left) / static_cast<float>(count - 3);
    // One pass: the centroid's moments and, over the samples that carry weight, the moments of
    // their noise variance (read + shot), from which the centroid's variance follows.
    const float readVariance = static_cast<float>(options_.readNoiseDn * options_.readNoiseDn);
    const float gain = static_cast<float>(options_.shotNoiseGainDn);
    float sumWeight = 0.0f, sumFirst = 0.0f, sumSecond = 0.0f, sumThird = 0.0f, peak = 0.0f;
    float noise0 = 0.0f, noise1 = 0.0f, noise2 = 0.0f;
    for (int j = 0; j < count; ++j) {
      const float offset = static_cast<float>(j - half);
      const float background = left + slope * (static_cast<float>(j) - 0.5f);
      const float excess = samples[j] - background;
      if (excess <= 0.0f) continue;  // clamped tail samples carry neither weight nor noise
      sumWeight += excess;
      sumFirst += excess * offset;
      sumSecond += excess * offset * offset;
      sumThird += excess * offset * offset * offset;
      peak = std::max(peak, excess);
      const float variance = readVariance + gain * samples[j];
      noise0 += variance;
      noise1 += variance * offset;
      noise2 += variance * offset * offset;
    }
    if (!(sumWeight > 0.0f)) return {};
    const float shift = sumFirst / sumWeight;
    // Centroid variance: sum over weighted samples of (offset - shift)^2 var(sample) / W^2.
    const float varianceSum =
        std::max(noise2 - 2.0f * shift * noise1 + shift * shift * noise0, 0.0f);
    hit.contrastDn = peak;
    const float variance = std::max(sumSecond / sumWeight - shift * shift, 0.0f);
    hit.widthPx = std::sqrt(variance);
    // Skewness of the profile: a stripe partly hidden behind a protrusion (or split by an edge)
    // is lopsided, and its centroid would sit off the true centre line.
    const float thirdCentral =
        sumThird / sumWeight - 3.0f * shift * sumSecond / sumWeight + 2.0f * shift * shift * shift;
    hit.skewness = variance > 0.0f ? thirdCentral / (variance * hit.widthPx) : 0.0f;
    hit.sigmaPx = std::sqrt(varianceSum) / sumWeight;
    centre += shift;
    // Centred to a quarter pixel the window's asymmetry biases the centroid by < 0.005 px
    // (tested): another pass would change nothing measurable.
    if (std::abs(shift) < 0.25f) break;
  }
  hit.radiusPx = centre;
  hit.valid = hit.contrastDn >= static_cast<float>(options_.minContrastDn) &&
              hit.widthPx <= static_cast<float>(options_.maxWidthPx) &&
              std::abs(hit.skewness) <= static_cast<float>(options_.maxSkewness) &&
              std::abs(centre - static_cast<float>(coarseRadiusPx)) <= static_cast<float>(half);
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
      hit = refine(image, centrePx, direction(ray), neighbourRadius);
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
