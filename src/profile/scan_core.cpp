#include "pipescan/profile/scan_core.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "pipescan/common/input_error.h"

namespace pipescan::profile {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

void requireRange(const std::string& name, double value, double min, double max) {
  if (!(value >= min && value <= max)) {
    throw InputError("scan option '" + name + "' must be in [" + std::to_string(min) + ", " +
                     std::to_string(max) + "], got " + std::to_string(value));
  }
}

}  // namespace

int rightRayCount(const ScanCoreOptions& options) {
  return options.rightRayCount > 0 ? options.rightRayCount : std::min(options.rayCount, 2000);
}

void validateScanCoreOptions(const ScanCoreOptions& options) {
  requireRange("rays", options.rayCount, 1000, 12000);
  if (options.rightRayCount != 0) requireRange("right_rays", options.rightRayCount, 500, 12000);
  requireRange("plane.points_per_frame", options.planePointsPerFrame, 100, 12000);
  requireRange("stripe.min_contrast_dn", options.tracker.stripe.minContrastDn, 1.0, 250.0);
  requireRange("stripe.fine_half_window_px", options.tracker.stripe.fineHalfWindowPx, 2, 16);
  requireRange("stripe.track_half_window_px", options.tracker.stripe.trackHalfWindowPx, 2, 50);
  requireRange("stripe.predict_half_window_px", options.tracker.stripe.predictHalfWindowPx, 2, 200);
  requireRange("stripe.max_width_px", options.tracker.stripe.maxWidthPx, 0.5, 20.0);
  requireRange("stripe.min_radius_px", options.tracker.stripe.minRadiusPx, 1.0, 4000.0);
  requireRange("stripe.max_radius_px", options.tracker.stripe.maxRadiusPx,
               options.tracker.stripe.minRadiusPx + 1.0, 8000.0);
  requireRange("tracker.min_valid_fraction", options.tracker.minValidFraction, 0.01, 1.0);
  requireRange("stereo.min_row_slope", options.stereo.minRowSlope, 0.0, 1.0);
  requireRange("plane.forgetting", options.plane.forgetting, 0.0, 0.9999);
  requireRange("section.min_scale_mm", options.section.minScaleMm, 0.001, 10.0);
  requireRange("section.min_coverage_pct", options.section.minCoveragePct, 0.0, 100.0);
  requireRange("axis.init_travel_mm", options.axis.initTravelMm, 1.0, 10000.0);
  requireRange("rectification_grid_px", options.rectificationGridPx, 1, 16);
}

ScanCore::ScanCore(const geometry::Rig& rig, const ScanCoreOptions& options)
    : rig_(rig),
      options_((validateScanCoreOptions(options), options)),
      rectification_(rig),
      leftMap_(rig.left, rectification_, vision::StereoSide::Left, options.rectificationGridPx),
      rightMap_(rig.right, rectification_, vision::StereoSide::Right, options.rectificationGridPx),
      leftTracker_(options.rayCount, rig.left.widthPx, rig.left.heightPx, options.tracker),
      rightTracker_(rightRayCount(options), rig.right.widthPx, rig.right.heightPx, options.tracker),
      // Rectified rows can run a little outside the raw image.
      matcher_(rightRayCount(options), -rig.left.heightPx / 2, rig.left.heightPx * 3 / 2,
               options.stereo),
      planeEstimator_(options.rayCount, options.plane),
      fitter_(options.section.maxFitPoints, options.section),
      axisEstimator_(options.axis),
      odometry_(rig.mmPerCount()),
      rays_(static_cast<std::size_t>(options.rayCount)) {
  leftRect_.resize(rays_.size());
  rightRect_.resize(static_cast<std::size_t>(rightRayCount(options)));
}

std::optional<geometry::Plane> ScanCore::laserPlane() const {
  if (options_.planeSource == LaserPlaneSource::RigIfPresent && rig_.laserPlane) {
    return rig_.laserPlane;
  }
  return planeEstimator_.plane();
}

void ScanCore::process(const FrameSet& frame, RingScan& ring) {
  beginFrame(frame);
  triangulateRays(0, options_.rayCount);
  endFrame(ring);
}

bool ScanCore::beginFrame(const FrameSet& frame) {
  frameIndex_ = frame.index;
  timestampNs_ = frame.timestampNs;
  distanceMm_ = odometry_.distanceMm(frame.encoderCounts);
  stats_ = {};
  leftFound_ = leftTracker_.track(frame.left);
  rightFound_ = rightTracker_.track(frame.right);
  framePlane_ = laserPlane();

  auto rectifyRing = [](const vision::ImageRingTracker& tracker,
                        const vision::RectificationMap& map, vision::RectifiedRing& out) {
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
  };
  if (leftFound_) stats_.leftHits = rectifyRing(leftTracker_, leftMap_, leftRect_);
  if (rightFound_) {
    stats_.rightHits = rectifyRing(rightTracker_, rightMap_, rightRect_);
    matcher_.indexRight(rightRect_);
  }
  return leftFound_;
}

void ScanCore::triangulateRays(int begin, int end) {
  const double focal = rectification_.focalPx();
  const double baseline = rectification_.baselineMm();
  const float principalOffset =
      static_cast<float>(rectification_.cxLeft() - rectification_.cxRight());
  const float centreDisparity = leftRect_.centrePx.x() - rightRect_.centrePx.x();
  for (int ray = std::max(begin, 0); ray < std::min(end, options_.rayCount); ++ray) {
    const auto i = static_cast<std::size_t>(ray);
    RayDepth& depth = rays_[i];
    depth.hasRay = false;
    depth.hasStereo = false;
    if (!leftFound_ || !leftRect_.valid[i]) continue;
    const Eigen::Vector2f& leftPx = leftRect_.pointPx[i];
    const Eigen::Vector2d normalized = rectification_.unrectifyLeft(leftPx.cast<double>());
    const Eigen::Vector3d direction =
        Eigen::Vector3d(normalized.x(), normalized.y(), 1.0).normalized();
    depth.direction = direction.cast<float>();
    depth.pixelSigma = leftRect_.sigmaPx[i];
    depth.hasRay = true;
    if (!rightFound_) continue;
    // Predicted column difference xl - xr: from the plane when known, else the ring centres'.
    float predicted = centreDisparity;
    if (framePlane_) {
      if (const auto range = framePlane_->intersectRay(Eigen::Vector3d::Zero(), direction)) {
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
    if (!(sigmaRange <= options_.maxStereoSigmaMm)) continue;
    depth.stereoRange = static_cast<float>(range);
    depth.stereoRangeSigma = static_cast<float>(sigmaRange);
    depth.hasStereo = true;
  }
}

void ScanCore::endFrame(RingScan& ring) {
  const auto rays = static_cast<std::size_t>(options_.rayCount);
  if (ring.points.size() != rays) ring.points.assign(rays, RingPoint{});
  ring.frameIndex = frameIndex_;
  ring.timestampNs = timestampNs_;
  ring.distanceMm = distanceMm_;
  ring.valid = false;
  ring.coveragePct = 0.0;
  ring.diameterMm = ring.minDiameterMm = ring.maxDiameterMm = ring.ovalityPct = 0.0;
  ring.fitRmsMm = 0.0;
  ring.waterDepthMm = 0.0;
  ring.pose = {};
  for (RingPoint& point : ring.points) point.valid = false;
  if (!leftFound_) return;

  // The plane from this frame's well-conditioned stereo points (and the past frames').
  planeEstimator_.beginFrame();
  // An even subsample: a few thousand points per frame pin the plane far below the points' own
  // noise, and the robust fit's cost grows with the count.
  const std::size_t planeStride =
      std::max<std::size_t>(1, rays / static_cast<std::size_t>(options_.planePointsPerFrame));
  for (std::size_t i = 0; i < rays; i += planeStride) {
    const RayDepth& depth = rays_[i];
    if (!depth.hasStereo) continue;
    planeEstimator_.addPoint(depth.direction * depth.stereoRange, depth.stereoRangeSigma);
  }
  stats_.planeUpdated = planeEstimator_.endFrame();
  const std::optional<geometry::Plane> plane = laserPlane();
  double planeSigma = options_.rigPlaneOffsetSigmaMm;
  if (!(options_.planeSource == LaserPlaneSource::RigIfPresent && rig_.laserPlane)) {
    planeSigma = std::max(planeEstimator_.offsetSigmaMm(), 1e-3);
  }

  const Eigen::Vector3d fallbackAxis = plane ? plane->normal : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d axis = options_.axisSource == AxisSource::RingMotion
                                   ? axisEstimator_.axis(fallbackAxis)
                                   : fallbackAxis;
  const double focal = rectification_.focalPx();
  const auto& hits = leftTracker_.hits();
  for (std::size_t i = 0; i < rays; ++i) {
    const RayDepth& depth = rays_[i];
    RingPoint& point = ring.points[i];
    if (!depth.hasRay) continue;
    const Eigen::Vector3d direction = depth.direction.cast<double>();
    double range = 0.0;
    double rangeSigma = 0.0;
    PointMethod method = PointMethod::Stereo;
    std::optional<double> planeRange;
    double planeRangeSigma = 0.0;
    if (plane) {
      planeRange = plane->intersectRay(Eigen::Vector3d::Zero(), direction);
      planeRangeSigma = planeSigma / std::max(std::abs(plane->normal.dot(direction)), 1e-3);
    }
    if (depth.hasStereo && planeRange) {
      const double stereoRange = depth.stereoRange;
      const double stereoSigma = depth.stereoRangeSigma;
      // Disagreement beyond 5 sigma: either the stereo match or the left stripe itself is
      // wrong (a stripe partly hidden behind a protrusion moves the left ray, and then both
      // depths err differently). No measurement beats a wrong one.
      if (std::abs(stereoRange - *planeRange) >
          5.0 * std::sqrt(stereoSigma * stereoSigma + planeRangeSigma * planeRangeSigma)) {
        ++stats_.rejectedPoints;
        continue;
      } else {
        const double ws = 1.0 / (stereoSigma * stereoSigma);
        const double wp = 1.0 / (planeRangeSigma * planeRangeSigma);
        range = (ws * stereoRange + wp * *planeRange) / (ws + wp);
        rangeSigma = 1.0 / std::sqrt(ws + wp);
        method = PointMethod::Fused;
      }
    } else if (depth.hasStereo) {
      range = depth.stereoRange;
      rangeSigma = depth.stereoRangeSigma;
      method = PointMethod::Stereo;
    } else if (planeRange) {
      range = *planeRange;
      rangeSigma = planeRangeSigma;
      method = PointMethod::LaserPlane;
    } else {
      continue;
    }
    const Eigen::Vector3d position = range * direction;
    // Radial error: the range error seen across the axis, and the pixel error on the wall.
    const double acrossAxis = direction.cross(axis).norm();
    const double pixelMm = range * static_cast<double>(depth.pixelSigma) / focal;
    point.positionMm = position.cast<float>();
    const double radialRangeSigma = rangeSigma * acrossAxis;
    point.sigmaMm =
        static_cast<float>(std::sqrt(radialRangeSigma * radialRangeSigma + pixelMm * pixelMm));
    point.quality = std::min(1.0f, hits[i].contrastDn / 100.0f);
    point.method = method;
    point.valid = true;
    point.hasColour = false;
    switch (method) {
      case PointMethod::Stereo:
        ++stats_.stereoPoints;
        break;
      case PointMethod::LaserPlane:
        ++stats_.planePoints;
        break;
      case PointMethod::Fused:
        ++stats_.fusedPoints;
        break;
    }
  }

  const geometry::Plane sectionPlane = plane ? *plane : geometry::Plane{axis, 0.0};
  const CrossSection section = fitter_.fit(ring, axis, sectionPlane);
  if (!section.valid) return;
  axisEstimator_.addRing(distanceMm_, ring.centerMm);
  // The rig origin relative to the axis line, in the section's right/down basis.
  const Eigen::Vector3d fromAxis = -ring.centerMm - (-ring.centerMm).dot(axis) * axis;
  ring.pose.offsetRightMm = fromAxis.dot(section.rightAxis);
  ring.pose.offsetDownMm = fromAxis.dot(section.downAxis);
  ring.pose.yawDeg = -std::atan2(axis.x(), axis.z()) * kDegPerRad;
  ring.pose.pitchDeg = std::atan2(axis.y(), axis.z()) * kDegPerRad;
}

}  // namespace pipescan::profile
