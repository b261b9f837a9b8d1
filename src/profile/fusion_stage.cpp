#include "pipescan/profile/fusion_stage.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pipescan::profile {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

}  // namespace

FusionStage::FusionStage(const geometry::Rig& rig,
                         const geometry::StereoRectification& rectification,
                         const ScanCoreOptions& options)
    : rig_(rig),
      options_((validateScanCoreOptions(options), options)),
      focalPx_(rectification.focalPx()),
      planeEstimator_(options.rayCount, options.plane),
      fitter_(options.section.maxFitPoints, options.section),
      axisEstimator_(options.axis),
      odometry_(rig.mmPerCount()),
      colourizer_(rig),
      keptColour_(rig.rgb.heightPx, rig.rgb.widthPx, CV_8UC3) {
  agreementScratch_.reserve(static_cast<std::size_t>(options.rayCount));
}

std::optional<geometry::Plane> FusionStage::laserPlane() const {
  if (options_.planeSource == LaserPlaneSource::RigIfPresent && rig_.laserPlane) {
    return rig_.laserPlane;
  }
  return planeEstimator_.plane();
}

void FusionStage::fuse(const StereoFrame& frame, const cv::Mat& colourBgr, RingScan& ring) {
  measure(frame, ring);
  // Also when measure() found no ring: colour() clears every point's colour then.
  colourFromNearest(frame, colourBgr, ring);
  tallyWallShares(ring);
}

void FusionStage::colourFromNearest(const StereoFrame& frame, const cv::Mat& colourBgr,
                                    RingScan& ring) {
  // The odometry's speed between the last two sets (the encoder: what is known at this ring).
  if (haveLastRing_ && frame.timestampNs > lastTimestampNs_) {
    speedMmPerS_ = (ring.distanceMm - lastDistanceMm_) /
                   (1e-9 * static_cast<double>(frame.timestampNs - lastTimestampNs_));
  }
  lastDistanceMm_ = ring.distanceMm;
  lastTimestampNs_ = frame.timestampNs;
  haveLastRing_ = true;

  constexpr int kKeepAfterGapSets = 16;
  const cv::Mat* source = nullptr;
  std::int64_t sourceNs = 0;
  if (colourizer_.accepts(colourBgr)) {
    source = &colourBgr;
    sourceNs = frame.rgbTimestampNs != 0 ? frame.rgbTimestampNs : frame.timestampNs;
    setsSinceColourGap_ = std::min(setsSinceColourGap_ + 1, kKeepAfterGapSets);
    // Kept only while sets without colour come (a camera at the IR rate costs no copy): the
    // caller's image may be reused once this set is done.
    haveKeptColour_ = setsSinceColourGap_ < kKeepAfterGapSets;
    if (haveKeptColour_) {
      colourBgr.copyTo(keptColour_);
      keptColourNs_ = sourceNs;
    }
  } else {
    setsSinceColourGap_ = 0;
    const double ageMs = 1e-6 * static_cast<double>(std::abs(frame.timestampNs - keptColourNs_));
    if (haveKeptColour_ && ageMs <= options_.maxColourAgeMs) {
      source = &keptColour_;
      sourceNs = keptColourNs_;
    }
  }
  // Where the rig was at the colour exposure, in its frame at the ring: along its travel
  // direction (measured, else its heading) at the odometry's speed.
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  if (source && options_.compensateColourMotion) {
    const Eigen::Vector2d& slip = axisEstimator_.slip();
    const Eigen::Vector3d travel = Eigen::Vector3d(slip.x(), slip.y(), 1.0).normalized();
    shift = travel * (speedMmPerS_ * 1e-9 * static_cast<double>(sourceNs - frame.timestampNs));
  }
  static const cv::Mat kNoColour;
  stats_.colouredPoints =
      static_cast<int>(colourizer_.colour(ring, source ? *source : kNoColour, shift));
}

void FusionStage::measure(const StereoFrame& frame, RingScan& ring) {
  const auto rays = static_cast<std::size_t>(options_.rayCount);
  if (ring.points.size() != rays) ring.points.assign(rays, RingPoint{});
  stats_ = {};
  ring.frameIndex = frame.frameIndex;
  ring.timestampNs = frame.timestampNs;
  ring.distanceMm = odometry_.distanceMm(frame.encoderCounts);
  ring.valid = false;
  ring.coveragePct = 0.0;
  ring.diameterMm = ring.minDiameterMm = ring.maxDiameterMm = ring.ovalityPct = 0.0;
  ring.fitRmsMm = 0.0;
  ring.waterDepthMm = 0.0;
  ring.pose = {};
  for (RingPoint& point : ring.points) {
    point.valid = false;
    point.reason = WallReason::LaserOff;
  }
  if (!frame.leftFound || frame.rays.size() != rays) return;

  // The plane from this frame's well-conditioned stereo points (and the past frames').
  planeEstimator_.beginFrame();
  // An even subsample: a few thousand points per frame pin the plane far below the points' own
  // noise, and the robust fit's cost grows with the count.
  const std::size_t planeStride =
      std::max<std::size_t>(1, rays / static_cast<std::size_t>(options_.planePointsPerFrame));
  for (std::size_t i = 0; i < rays; i += planeStride) {
    const RayDepth& depth = frame.rays[i];
    if (!depth.hasStereo) continue;
    planeEstimator_.addPoint(depth.direction * depth.stereoRange, depth.stereoRangeSigma);
  }
  stats_.planeUpdated = planeEstimator_.endFrame();
  const std::optional<geometry::Plane> plane = laserPlane();
  double planeSigma = options_.rigPlaneOffsetSigmaMm;
  if (!(options_.planeSource == LaserPlaneSource::RigIfPresent && rig_.laserPlane)) {
    planeSigma = std::max(planeEstimator_.offsetSigmaMm(), 1e-3);
  }

  // Stereo that disagrees with the plane across the whole frame (cameras exposing apart while
  // the rig shakes) is not fused: the plane alone measures every ray then.
  if (plane) {
    stats_.stereoAgreement = measureStereoAgreement(frame, *plane, planeSigma, agreementScratch_);
  }
  const bool fuseStereo = stats_.stereoAgreement.consistent;

  const Eigen::Vector3d fallbackAxis = plane ? plane->normal : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d axis = options_.axisSource == AxisSource::RingMotion
                                   ? axisEstimator_.axis(fallbackAxis)
                                   : fallbackAxis;
  for (std::size_t i = 0; i < rays; ++i) {
    const RayDepth& depth = frame.rays[i];
    RingPoint& point = ring.points[i];
    point.reason = depth.missing;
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
    if (depth.hasStereo && planeRange && fuseStereo) {
      const double stereoRange = depth.stereoRange;
      const double stereoSigma = depth.stereoRangeSigma;
      // Disagreement beyond 5 sigma: either the stereo match or the left stripe itself is
      // wrong (a stripe partly hidden behind a protrusion moves the left ray, and then both
      // depths err differently). No measurement beats a wrong one.
      if (std::abs(stereoRange - *planeRange) >
          5.0 * std::sqrt(stereoSigma * stereoSigma + planeRangeSigma * planeRangeSigma)) {
        ++stats_.rejectedPoints;
        point.reason = WallReason::Disagreement;
        continue;
      }
      const double ws = 1.0 / (stereoSigma * stereoSigma);
      const double wp = 1.0 / (planeRangeSigma * planeRangeSigma);
      range = (ws * stereoRange + wp * *planeRange) / (ws + wp);
      rangeSigma = 1.0 / std::sqrt(ws + wp);
      method = PointMethod::Fused;
    } else if (depth.hasStereo && !planeRange && fuseStereo) {
      range = depth.stereoRange;
      rangeSigma = depth.stereoRangeSigma;
      method = PointMethod::Stereo;
    } else if (planeRange) {
      range = *planeRange;
      rangeSigma = planeRangeSigma;
      method = PointMethod::LaserPlane;
    } else {
      point.reason = WallReason::NoDepth;
      continue;
    }
    const Eigen::Vector3d position = range * direction;
    // Radial error: the range error seen across the axis, and the pixel error on the wall.
    const double acrossAxis = direction.cross(axis).norm();
    const double pixelMm = range * static_cast<double>(depth.pixelSigma) / focalPx_;
    point.positionMm = position.cast<float>();
    const double radialRangeSigma = rangeSigma * acrossAxis;
    point.sigmaMm =
        static_cast<float>(std::sqrt(radialRangeSigma * radialRangeSigma + pixelMm * pixelMm));
    point.quality = std::min(1.0f, depth.contrastDn / 100.0f);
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
  axisEstimator_.addRing(ring.distanceMm, ring.centerMm);
  // The rig origin relative to the axis line, in the section's right/down basis.
  const Eigen::Vector3d fromAxis = -ring.centerMm - (-ring.centerMm).dot(axis) * axis;
  ring.pose.offsetRightMm = fromAxis.dot(section.rightAxis);
  ring.pose.offsetDownMm = fromAxis.dot(section.downAxis);
  ring.pose.yawDeg = -std::atan2(axis.x(), axis.z()) * kDegPerRad;
  ring.pose.pitchDeg = std::atan2(axis.y(), axis.z()) * kDegPerRad;
}

}  // namespace pipescan::profile
