#include "pipescan/vision/image_ring_tracker.h"

#include <algorithm>
#include <cmath>

namespace pipescan::vision {

namespace {
constexpr int kCircleFitPoints = 600;
}  // namespace

ImageRingTracker::ImageRingTracker(int rayCount, int imageWidth, int imageHeight,
                                   const RingTrackerOptions& options)
    : options_(options),
      caster_(rayCount, options.stripe),
      imageCentre_(0.5 * (imageWidth - 1), 0.5 * (imageHeight - 1)),
      castCentre_(imageCentre_),
      nextCentre_(imageCentre_),
      predicted_(static_cast<std::size_t>(caster_.rayCount()), -1.0f),
      hits_(static_cast<std::size_t>(caster_.rayCount())),
      fitX_(hits_.size()),
      fitY_(hits_.size()),
      packedX_(hits_.size()),
      packedY_(hits_.size()),
      fitUse_(hits_.size(), 1),
      fitWeights_(hits_.size()),
      fitScratch_(hits_.size()),
      blockMedian_(static_cast<std::size_t>(std::clamp(caster_.rayCount() / 8, 1, 360))),
      blockReference_(blockMedian_.size()) {}

void ImageRingTracker::rejectDimHits() {
  // A real laser ring's brightness varies 4-20x around the ring (a cone mirror's harmonics, dirt
  // on the window, wet and dry wall), but smoothly over a few degrees. A stripe much dimmer than
  // its neighbours along the ring is partly hidden (behind a protrusion, at a hole's edge) and
  // its centroid is pulled off the centre line; an evenly faint sector is not. So each stripe is
  // judged against the local typical contrast: the median, over +-localWindowDeg of clock angle,
  // of per-block medians (blocks of about a degree; a median of medians, cheap and robust to
  // the dip itself).
  const std::size_t rays = hits_.size();
  const std::size_t blocks = blockReference_.size();
  const std::size_t perBlock = (rays + blocks - 1) / blocks;
  for (std::size_t b = 0; b < blocks; ++b) {
    std::size_t n = 0;
    for (std::size_t i = b * perBlock; i < std::min(rays, (b + 1) * perBlock); ++i) {
      if (hits_[i].valid) fitScratch_[n++] = hits_[i].contrastDn;
    }
    blockMedian_[b] = n > 0 ? medianInPlace(fitScratch_.data(), n) : -1.0f;
  }
  const int reach = std::max(1, static_cast<int>(std::lround(options_.localWindowDeg / 360.0 *
                                                             static_cast<double>(blocks))));
  for (std::size_t b = 0; b < blocks; ++b) {
    std::size_t n = 0;
    for (int k = -reach; k <= reach; ++k) {
      const auto j = static_cast<std::size_t>(
          (static_cast<long>(b) + k + static_cast<long>(blocks)) % static_cast<long>(blocks));
      if (blockMedian_[j] >= 0.0f) fitScratch_[n++] = blockMedian_[j];
    }
    blockReference_[b] = n > 0 ? medianInPlace(fitScratch_.data(), n) : 0.0f;
  }
  const auto relative = static_cast<float>(options_.minRelativeContrast);
  for (std::size_t i = 0; i < rays; ++i) {
    StripeHit& hit = hits_[i];
    if (hit.valid && hit.contrastDn < relative * blockReference_[i / perBlock]) {
      hit.valid = false;
      hit.reject = static_cast<std::uint8_t>(StripeReject::LocalDip);
    }
  }
}

bool ImageRingTracker::fitAndPredict() {
  const int rays = caster_.rayCount();
  // The circle only places the next frame's rays: an even subsample of at most 600 points (every
  // ray's up to 600, every second up to 1200, ...) fixes its centre to a few hundredths of a
  // pixel at a fraction of the cost.
  // The subsample is packed so that the fit's loops run over it alone.
  const int stride = (rays + kCircleFitPoints - 1) / kCircleFitPoints;
  std::size_t packed = 0;
  for (int ray = 0; ray < rays; ++ray) {
    const auto i = static_cast<std::size_t>(ray);
    const Eigen::Vector2f point = hitPointPx(ray);
    fitX_[i] = point.x();
    fitY_[i] = point.y();
    if (hits_[i].valid && ray % stride == 0) {
      packedX_[packed] = point.x();
      packedY_[packed] = point.y();
      ++packed;
    }
  }
  const Circle2 circle =
      fitCircleRobust(packedX_.data(), packedY_.data(), fitUse_.data(), packed,
                      options_.minCircleScalePx, fitWeights_.data(), fitScratch_.data());
  if (!circle.valid) return false;
  circle_ = circle;
  // Predict each ray's radius from the new centre: valid hits move with the centre to first
  // order; rays without a hit take the fitted circle.
  nextCentre_ = circle.centre;
  for (int ray = 0; ray < rays; ++ray) {
    const auto i = static_cast<std::size_t>(ray);
    const Eigen::Vector2f direction = caster_.direction(ray);
    float radius = static_cast<float>(circle.radius);
    if (hits_[i].valid) {
      const Eigen::Vector2f relative(fitX_[i] - static_cast<float>(nextCentre_.x()),
                                     fitY_[i] - static_cast<float>(nextCentre_.y()));
      radius = relative.dot(direction);
    }
    predicted_[i] = radius > 0.0f ? radius : static_cast<float>(circle.radius);
  }
  return true;
}

bool ImageRingTracker::acquire(const cv::Mat& image) {
  ++acquisitions_;
  castCentre_ = imageCentre_;
  caster_.cast(image, castCentre_, noPrediction_, hits_);
  if (!fitAndPredict()) return false;
  // Second pass from the fitted centre, searching near the fitted circle.
  castCentre_ = nextCentre_;
  const int valid = caster_.cast(image, castCentre_, predicted_, hits_);
  rejectDimHits();
  if (valid < options_.minValidFraction * caster_.rayCount()) return false;
  return fitAndPredict();
}

bool ImageRingTracker::track(const cv::Mat& image) {
  if (!acquired_) {
    acquired_ = acquire(image);
    lostFrames_ = acquired_ ? 0 : lostFrames_ + 1;
    return acquired_;
  }
  castCentre_ = nextCentre_;
  const int valid = caster_.cast(image, castCentre_, predicted_, hits_);
  rejectDimHits();
  if (valid < options_.minValidFraction * caster_.rayCount()) {
    if (++lostFrames_ >= options_.lostFramesBeforeReacquire) acquired_ = false;
    return false;
  }
  lostFrames_ = 0;
  return fitAndPredict();
}

}  // namespace pipescan::vision
