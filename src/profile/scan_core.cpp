#include "pipescan/profile/scan_core.h"

#include <algorithm>
#include <string>

#include "pipescan/common/input_error.h"

namespace pipescan::profile {

namespace {

void requireRange(const std::string& name, double value, double min, double max) {
  if (!(value >= min && value <= max)) {
    throw InputError("scan option '" + name + "' must be in [" + std::to_string(min) + ", " +
                     std::to_string(max) + "], got " + std::to_string(value));
  }
}

}  // namespace

int rightRayCount(const ScanCoreOptions& options) {
  return options.rightRayCount > 0 ? options.rightRayCount : std::min(options.rayCount, 1200);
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

std::optional<geometry::Plane> PredictionPlaneHistory::forFrame(std::int64_t framesSeen) const {
  if (fixedPlane_) return fixedPlane_;
  if (framesSeen < kPredictionPlaneLag) return std::nullopt;
  return planes_[static_cast<std::size_t>(framesSeen % kPredictionPlaneLag)];
}

void PredictionPlaneHistory::record(std::int64_t framesSeen,
                                    const std::optional<geometry::Plane>& plane) {
  if (framesSeen < 0) return;
  planes_[static_cast<std::size_t>(framesSeen % kPredictionPlaneLag)] = plane;
}

std::optional<geometry::Plane> fixedLaserPlane(const geometry::Rig& rig,
                                               const ScanCoreOptions& options) {
  if (options.planeSource == LaserPlaneSource::RigIfPresent && rig.laserPlane) {
    return rig.laserPlane;
  }
  return std::nullopt;
}

ScanCore::ScanCore(const geometry::Rig& rig, const ScanCoreOptions& options)
    : rig_(rig),
      options_((validateScanCoreOptions(options), options)),
      stereo_(rig, options),
      fusion_(rig, stereo_.rectification(), options),
      planes_(fixedLaserPlane(rig, options)) {
  frame_.rays.assign(static_cast<std::size_t>(options.rayCount), RayDepth{});
}

void ScanCore::process(const FrameSet& frame, RingScan& ring) {
  stereo_.begin(frame, planes_.forFrame(framesSeen_), frame_);
  stereo_.triangulate(0, options_.rayCount, frame_);
  fusion_.fuse(frame_, frame.rgb, ring);
  planes_.record(framesSeen_, fusion_.laserPlane());
  ++framesSeen_;
  const FusionStats& fused = fusion_.lastStats();
  stats_.leftHits = frame_.leftHits;
  stats_.rightHits = frame_.rightHits;
  stats_.stereoPoints = fused.stereoPoints;
  stats_.planePoints = fused.planePoints;
  stats_.fusedPoints = fused.fusedPoints;
  stats_.rejectedPoints = fused.rejectedPoints;
  stats_.colouredPoints = fused.colouredPoints;
  stats_.planeUpdated = fused.planeUpdated;
}

}  // namespace pipescan::profile
