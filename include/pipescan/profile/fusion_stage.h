#pragma once

#include <optional>

#include "pipescan/geometry/plane.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/geometry/stereo_rectification.h"
#include "pipescan/profile/axis_estimator.h"
#include "pipescan/profile/cross_section_fitter.h"
#include "pipescan/profile/odometry.h"
#include "pipescan/profile/ring_scan.h"
#include "pipescan/profile/scan_core_options.h"
#include "pipescan/profile/stereo_frame.h"
#include "pipescan/vision/laser_plane_estimator.h"

namespace pipescan::profile {

/// Counters of the last fused frame (for status and tests).
struct FusionStats {
  int stereoPoints = 0;    ///< Points with a well-conditioned stereo depth only.
  int planePoints = 0;     ///< Points measured by the laser plane alone.
  int fusedPoints = 0;     ///< Stereo and plane combined.
  int rejectedPoints = 0;  ///< Stereo and plane depths disagreed: no point.
  bool planeUpdated = false;
};

/// The scan core's second half, on a StereoFrame: the laser plane (online estimate from the
/// well-conditioned stereo points, or rig.yaml's), the inverse-variance fusion of stereo and
/// plane ranges along each left ray, odometry, the robust cross-section perpendicular to the
/// estimated pipe axis and the robot pose. Frames must come in capture order (the plane and
/// the axis are filters). Everything is allocated at construction. Bound to one thread.
class FusionStage {
 public:
  FusionStage(const geometry::Rig& rig, const geometry::StereoRectification& rectification,
              const ScanCoreOptions& options);

  /// Measures `frame` into `ring` (whose points are sized to the ray count once).
  void fuse(const StereoFrame& frame, RingScan& ring);

  /// The laser plane in use now (rig or estimate), if any.
  std::optional<geometry::Plane> laserPlane() const;
  const vision::LaserPlaneEstimator& planeEstimator() const { return planeEstimator_; }
  const FusionStats& lastStats() const { return stats_; }

 private:
  const geometry::Rig rig_;
  const ScanCoreOptions options_;
  const double focalPx_;
  vision::LaserPlaneEstimator planeEstimator_;
  CrossSectionFitter fitter_;
  AxisEstimator axisEstimator_;
  Odometry odometry_;
  FusionStats stats_;
};

}  // namespace pipescan::profile
