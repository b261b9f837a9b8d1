#include "pipescan/profile/stereo_stage.h"

#include <algorithm>

namespace pipescan::profile {

namespace {

// Rectifies the stripe point of every ray `tracker` found, and its cast centre; returns how
// many points are usable.
int rectifyRing(const vision::ImageRingTracker& tracker, const vision::RectificationMap& map,
                vision::RectifiedRing& out) {
  int count = 0;
  const auto& hits = tracker.hits();
  for (int ray = 0; ray < tracker.rayCount(); ++ray) {
    const auto i = static_cast<std::size_t>(ray);
    out.valid[i] = 0;
    if (!hits[i].valid) continue;
    const Eigen::Vector2f pixel = tracker.hitPointPx(ray);
    Eigen::Vector2d rectified;
    if (!map.rectify(pixel.x(), pixel.y(), rectified)) continue;
    out.pointPx[i] = rectified.cast<float>();
    out.sigmaPx[i] = std::max(hits[i].sigmaPx, 1e-3f);
    out.valid[i] = 1;
    ++count;
  }
  Eigen::Vector2d centre;
  const Eigen::Vector2d cast = tracker.castCentrePx();
  if (map.rectify(static_cast<float>(cast.x()), static_cast<float>(cast.y()), centre)) {
    out.centrePx = centre.cast<float>();
  }
  return count;
}

// The ring's reason for a ray whose stripe search found nothing usable.
WallReason reasonFor(const vision::StripeHit& hit) {
  if (hit.valid) return WallReason::OutOfView;  // a stripe the rectification refused
  switch (static_cast<vision::StripeReject>(hit.reject)) {
    case vision::StripeReject::OutOfView:
      return WallReason::OutOfView;
    case vision::StripeReject::Misshapen:
    case vision::StripeReject::LocalDip:
      return WallReason::Occluded;
    case vision::StripeReject::Ambiguous:
      return WallReason::Reflection;
    case vision::StripeReject::None:
    case vision::StripeReject::NotFound:
      break;
  }
  return WallReason::TooFaint;
}

}  // namespace

StereoStage::StereoStage(const geometry::Rig& rig, const ScanCoreOptions& options)
    : rayCount_((validateScanCoreOptions(options), options.rayCount)),
      maxStereoSigmaMm_(options.maxStereoSigmaMm),
      rectification_(rig),
      leftMap_(rig.left, rectification_, vision::StereoSide::Left, options.rectificationGridPx),
      rightMap_(rig.right, rectification_, vision::StereoSide::Right, options.rectificationGridPx),
      leftTracker_(options.rayCount, rig.left.widthPx, rig.left.heightPx, options.tracker),
      rightTracker_(rightRayCount(options), rig.right.widthPx, rig.right.heightPx, options.tracker),
      // Rectified rows can run a little outside the raw image.
      matcher_(rightRayCount(options), -rig.left.heightPx / 2, rig.left.heightPx * 3 / 2,
               options.stereo) {
  leftRect_.resize(static_cast<std::size_t>(rayCount_));
  rightRect_.resize(static_cast<std::size_t>(rightRayCount(options)));
}

bool StereoStage::begin(const FrameSet& frame,
                        const std::optional<geometry::Plane>& predictionPlane, StereoFrame& out) {
  startFrame(frame, predictionPlane, out);
  trackLeft(frame, out);
  trackRight(frame, out);
  return out.leftFound;
}

void StereoStage::startFrame(const FrameSet& frame,
                             const std::optional<geometry::Plane>& predictionPlane,
                             StereoFrame& out) {
  if (out.rays.size() != static_cast<std::size_t>(rayCount_)) {
    out.rays.assign(static_cast<std::size_t>(rayCount_), RayDepth{});
  }
  out.frameIndex = frame.index;
  out.timestampNs = frame.timestampNs;
  out.rgbTimestampNs = frame.rgbTimestampNs;
  out.encoderCounts = frame.encoderCounts;
  out.leftHits = 0;
  out.rightHits = 0;
  out.leftFound = false;
  out.rightFound = false;
  predictionPlane_ = predictionPlane;
}

bool StereoStage::trackLeft(const FrameSet& frame, StereoFrame& out) {
  out.leftFound = leftTracker_.track(frame.left);
  if (out.leftFound) out.leftHits = rectifyRing(leftTracker_, leftMap_, leftRect_);
  return out.leftFound;
}

bool StereoStage::trackRight(const FrameSet& frame, StereoFrame& out) {
  out.rightFound = rightTracker_.track(frame.right);
  if (out.rightFound) {
    out.rightHits = rectifyRing(rightTracker_, rightMap_, rightRect_);
    matcher_.indexRight(rightRect_);
  }
  return out.rightFound;
}

void StereoStage::triangulate(int begin, int end, StereoFrame& out) const {
  const double focal = rectification_.focalPx();
  const double baseline = rectification_.baselineMm();
  const float principalOffset =
      static_cast<float>(rectification_.cxLeft() - rectification_.cxRight());
  const float centreDisparity = leftRect_.centrePx.x() - rightRect_.centrePx.x();
  const auto& hits = leftTracker_.hits();
  for (int ray = std::max(begin, 0); ray < std::min(end, rayCount_); ++ray) {
    const auto i = static_cast<std::size_t>(ray);
    RayDepth& depth = out.rays[i];
    depth.hasRay = false;
    depth.hasStereo = false;
    if (!out.leftFound) {
      depth.missing = WallReason::LaserOff;
      continue;
    }
    if (!leftRect_.valid[i]) {
      depth.missing = reasonFor(hits[i]);
      continue;
    }
    depth.missing = WallReason::Measured;
    const Eigen::Vector2f& leftPx = leftRect_.pointPx[i];
    const Eigen::Vector2d normalized = rectification_.unrectifyLeft(leftPx.cast<double>());
    const Eigen::Vector3d direction =
        Eigen::Vector3d(normalized.x(), normalized.y(), 1.0).normalized();
    depth.direction = direction.cast<float>();
    depth.pixelSigma = leftRect_.sigmaPx[i];
    depth.contrastDn = hits[i].contrastDn;
    depth.hasRay = true;
    if (!out.rightFound) continue;
    // Predicted column difference xl - xr: from the plane when known, else the ring centres'.
    float predicted = centreDisparity;
    if (predictionPlane_) {
      if (const auto range = predictionPlane_->intersectRay(Eigen::Vector3d::Zero(), direction)) {
        predicted = static_cast<float>(rectification_.projectToRectified(*range * direction).z()) +
                    principalOffset;
      }
    }
    const vision::StereoMatch match =
        matcher_.match(leftPx, depth.pixelSigma, leftRect_.centrePx.x(), predicted);
    if (!match.wellConditioned) continue;
    const double disparity = rectification_.disparity(leftPx.x(), match.xRightPx);
    if (!(disparity > 0.5)) continue;
    const Eigen::Vector3d point = rectification_.triangulate(leftPx.cast<double>(), disparity);
    const double z = point.z();
    const double sigmaZ = z * z / (focal * baseline) * static_cast<double>(match.sigmaDisparityPx);
    const double range = point.norm();
    const double sigmaRange = sigmaZ * range / z;
    if (!(sigmaRange <= maxStereoSigmaMm_)) continue;
    depth.stereoRange = static_cast<float>(range);
    depth.stereoRangeSigma = static_cast<float>(sigmaRange);
    depth.hasStereo = true;
  }
}

}  // namespace pipescan::profile
