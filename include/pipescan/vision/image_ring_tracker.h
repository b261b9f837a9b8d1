#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "pipescan/vision/circle_fit.h"
#include "pipescan/vision/stripe_ray_caster.h"

namespace pipescan::vision {

/// Tuning of the image-space ring tracking.
struct RingTrackerOptions {
  StripeOptions stripe;
  double minValidFraction = 0.2;      ///< Fewer valid rays: the frame has no usable ring.
  int lostFramesBeforeReacquire = 3;  ///< Consecutive ring-less frames before a fresh search.
  double minCircleScalePx = 0.75;     ///< Floor of the robust residual scale of the circle fit.
  double minRelativeContrast = 0.35;  ///< Stripes dimmer than this share of the median contrast
                                      ///< of their neighbours along the ring are partly
                                      ///< hidden: rejected.
  double localWindowDeg = 4.0;        ///< The neighbours: +- this clock angle.
};

/// Follows the laser ring in one camera's raw image from frame to frame. Acquisition (first
/// frame, or after the ring was lost) searches every ray over its whole length from the image
/// centre and keeps the brightest stripe; a robust circle fit of those points gives the centre
/// the rays are cast from, and a second pass from there refines it. Tracking searches each ray
/// near the previous frame's stripe, so a fainter ghost ring or a reflection farther away cannot
/// capture it; the robust circle fit (Tukey) ignores a water line or other off-ring points when
/// moving the centre. Frames without a ring leave the tracking state untouched.
/// Preallocated at construction; track() does not allocate. Bound to one thread.
class ImageRingTracker {
 public:
  ImageRingTracker(int rayCount, int imageWidth, int imageHeight,
                   const RingTrackerOptions& options);

  /// Finds the stripe on every ray of `image` (CV_8UC1). Returns true when the frame has a ring
  /// (at least minValidFraction of the rays found the stripe).
  bool track(const cv::Mat& image);

  const std::vector<StripeHit>& hits() const { return hits_; }
  /// The centre the last frame's rays were cast from, px.
  const Eigen::Vector2d& castCentrePx() const { return castCentre_; }
  /// Image position of ray `ray`'s hit in the last frame, px.
  Eigen::Vector2f hitPointPx(int ray) const {
    return castCentre_.cast<float>() +
           hits_[static_cast<std::size_t>(ray)].radiusPx * caster_.direction(ray);
  }
  const StripeRayCaster& caster() const { return caster_; }
  int rayCount() const { return caster_.rayCount(); }
  bool acquired() const { return acquired_; }
  /// The robust circle fitted to the last ring found, px.
  const Circle2& lastCircle() const { return circle_; }
  std::int64_t acquisitions() const { return acquisitions_; }
  /// Forgets the ring: the next frame starts with a full search.
  void reset() { acquired_ = false; }

 private:
  bool acquire(const cv::Mat& image);
  bool fitAndPredict();
  void rejectDimHits();

  RingTrackerOptions options_;
  StripeRayCaster caster_;
  Eigen::Vector2d imageCentre_;
  Eigen::Vector2d castCentre_;  // where this frame's rays start (hits_ are relative to it)
  Eigen::Vector2d nextCentre_;  // where the next frame's rays will start
  bool acquired_ = false;
  int lostFrames_ = 0;
  std::int64_t acquisitions_ = 0;
  Circle2 circle_;
  std::vector<float> predicted_;
  std::vector<float> noPrediction_;
  std::vector<StripeHit> hits_;
  std::vector<float> fitX_;
  std::vector<float> fitY_;
  std::vector<float> packedX_;  // the circle fit's subsample, packed
  std::vector<float> packedY_;
  std::vector<unsigned char> fitUse_;  // all ones: every packed point is used
  std::vector<float> fitWeights_;
  std::vector<float> fitScratch_;
  std::vector<float> blockMedian_;     // per block of rays (about a degree), -1: no valid hit
  std::vector<float> blockReference_;  // the local typical contrast of each block
};

}  // namespace pipescan::vision
