#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <utility>

#include "pipescan/common/frame_set.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/geometry/stereo_rectification.h"
#include "pipescan/profile/fusion_stage.h"
#include "pipescan/profile/ring_scan.h"
#include "pipescan/profile/scan_core_options.h"
#include "pipescan/profile/stereo_frame.h"
#include "pipescan/profile/stereo_stage.h"

namespace pipescan::profile {

/// Per-frame diagnostic counters of the scan core (for status and tests).
struct ScanCoreStats {
  int leftHits = 0;
  int rightHits = 0;
  int stereoPoints = 0;  ///< Points with a well-conditioned stereo depth.
  int planePoints = 0;   ///< Points measured by the laser plane alone.
  int fusedPoints = 0;
  int rejectedPoints = 0;  ///< Stereo and plane depths disagreed: no point.
  int colouredPoints = 0;  ///< Points given a colour from the colour image.
  bool planeUpdated = false;
};

/// How many frames back the laser plane that predicts the stereo disparity comes from: frame k's
/// stereo stage uses the plane as fused after frame k - kPredictionPlaneLag (counting the frames
/// the core has seen). 2 lets the stereo stage of frame k run while fusion works on frame k - 1
/// (the daemon's threads) and still gives the same rings as the sequential ScanCore.
inline constexpr int kPredictionPlaneLag = 2;

/// Keeps the planes fused after the last kPredictionPlaneLag frames and hands out the one the
/// next frame's stereo stage must use. Plain value type; the daemon's fusion thread writes it
/// through its own synchronisation, ScanCore uses it directly.
class PredictionPlaneHistory {
 public:
  /// `fixedPlane`: a calibrated plane that fusion uses throughout (rig.yaml's), if any.
  explicit PredictionPlaneHistory(std::optional<geometry::Plane> fixedPlane = std::nullopt)
      : fixedPlane_(std::move(fixedPlane)) {}

  /// The plane fusion had after frame `framesSeen - kPredictionPlaneLag` (the fixed plane if
  /// there is one), for the stereo stage of the frame numbered `framesSeen` (from 0).
  std::optional<geometry::Plane> forFrame(std::int64_t framesSeen) const;
  /// Records the plane fusion has after the frame numbered `framesSeen`.
  void record(std::int64_t framesSeen, const std::optional<geometry::Plane>& plane);

 private:
  std::optional<geometry::Plane> fixedPlane_;
  std::array<std::optional<geometry::Plane>, kPredictionPlaneLag> planes_{};
};

/// rig.yaml's laser plane when `options` use it (fusion never changes it), else nullopt.
std::optional<geometry::Plane> fixedLaserPlane(const geometry::Rig& rig,
                                               const ScanCoreOptions& options);

/// The scan core: one stereo frame set -> one measured cross-section (RingScan). Runs the same
/// code for `pipescan process` and the daemon: the StereoStage (stripe extraction, rectification,
/// row stereo, triangulation) then the FusionStage (laser plane, fusion along each ray,
/// cross-section perpendicular to the pipe axis, robot pose, odometry, colour); the daemon runs
/// the two on different threads with the same plane lag and gets the same rings.
/// Everything is allocated at construction; no heap allocation per frame. Bound to one thread.
class ScanCore {
 public:
  ScanCore(const geometry::Rig& rig, const ScanCoreOptions& options);

  /// Measures one frame set into `ring` (whose points are sized to rayCount once), coloured
  /// from frame.rgb when it holds the rig's colour image (else every point has no colour).
  void process(const FrameSet& frame, RingScan& ring);

  /// The rig's measured direction of travel for the axis estimate (FusionStage).
  void setTravelDirection(const Eigen::Vector3d& directionInRig) {
    fusion_.setTravelDirection(directionInRig);
  }
  void clearTravelDirection() { fusion_.clearTravelDirection(); }

  int rayCount() const { return options_.rayCount; }
  const geometry::Rig& rig() const { return rig_; }
  const geometry::StereoRectification& rectification() const { return stereo_.rectification(); }
  const ScanCoreOptions& options() const { return options_; }
  /// The laser plane currently used by fusion (rig or estimate), if any.
  std::optional<geometry::Plane> laserPlane() const { return fusion_.laserPlane(); }
  const vision::LaserPlaneEstimator& planeEstimator() const { return fusion_.planeEstimator(); }
  const ScanCoreStats& lastStats() const { return stats_; }
  const StereoStage& stereoStage() const { return stereo_; }

 private:
  geometry::Rig rig_;
  ScanCoreOptions options_;
  StereoStage stereo_;
  FusionStage fusion_;
  StereoFrame frame_;
  PredictionPlaneHistory planes_;
  std::int64_t framesSeen_ = 0;
  ScanCoreStats stats_;
};

}  // namespace pipescan::profile
