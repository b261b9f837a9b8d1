#pragma once

#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "pipescan/geometry/plane.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/geometry/stereo_rectification.h"
#include "pipescan/profile/axis_estimator.h"
#include "pipescan/profile/cross_section_fitter.h"
#include "pipescan/profile/odometry.h"
#include "pipescan/profile/ring_colourizer.h"
#include "pipescan/profile/ring_scan.h"
#include "pipescan/profile/scan_core_options.h"
#include "pipescan/profile/stereo_agreement.h"
#include "pipescan/profile/stereo_frame.h"
#include "pipescan/vision/laser_plane_estimator.h"

namespace pipescan::profile {

/// Counters of the last fused frame (for status and tests).
struct FusionStats {
  int stereoPoints = 0;    ///< Points with a well-conditioned stereo depth only.
  int planePoints = 0;     ///< Points measured by the laser plane alone.
  int fusedPoints = 0;     ///< Stereo and plane combined.
  int rejectedPoints = 0;  ///< Stereo and plane depths disagreed: no point.
  int colouredPoints = 0;  ///< Points given a colour from the colour image.
  bool planeUpdated = false;
  StereoAgreement stereoAgreement;  ///< Not consistent: no stereo depth was fused this frame.
};

/// The scan core's second half, on a StereoFrame: the laser plane (online estimate from the
/// well-conditioned stereo points, or rig.yaml's), the inverse-variance fusion of stereo and
/// plane ranges along each left ray, odometry, the robust cross-section perpendicular to the
/// estimated pipe axis, the robot pose, and each point's colour from the colour image. Frames
/// must come in capture order (the plane and the axis are filters). Everything is allocated at
/// construction. Bound to one thread.
class FusionStage {
 public:
  FusionStage(const geometry::Rig& rig, const geometry::StereoRectification& rectification,
              const ScanCoreOptions& options);

  /// Measures `frame` into `ring` (whose points are sized to the ray count once) and colours its
  /// points from `colourBgr`, the colour image of the same frame set (RingColourizer::colour:
  /// an empty image, or one not of the rig's colour size and CV_8UC3, colours nothing).
  void fuse(const StereoFrame& frame, const cv::Mat& colourBgr, RingScan& ring);

  /// The rig's measured direction of travel in its own frame since the previous ring (the
  /// visual odometry's translation between colour frames, VisualMotion::translationMm): the
  /// axis estimate corrects for side-slip with it (AxisEstimator::setTravelDirection). Holds
  /// for the following rings until set again or cleared. The daemon and `pipescan process`
  /// must set it at the same frames to give the same rings.
  void setTravelDirection(const Eigen::Vector3d& directionInRig) {
    axisEstimator_.setTravelDirection(directionInRig);
  }
  void clearTravelDirection() { axisEstimator_.clearTravelDirection(); }

  /// The laser plane in use now (rig or estimate), if any.
  std::optional<geometry::Plane> laserPlane() const;
  const vision::LaserPlaneEstimator& planeEstimator() const { return planeEstimator_; }
  const FusionStats& lastStats() const { return stats_; }

 private:
  // Everything but the colour: the plane, the points, the section, the axis and the pose.
  void measure(const StereoFrame& frame, RingScan& ring);
  // Colours the ring from the nearest colour image in time (this set's, or the one kept from
  // an earlier set when this set has none), its points moved by the rig's motion in between.
  void colourFromNearest(const StereoFrame& frame, const cv::Mat& colourBgr, RingScan& ring);

  const geometry::Rig rig_;
  const ScanCoreOptions options_;
  const double focalPx_;
  vision::LaserPlaneEstimator planeEstimator_;
  CrossSectionFitter fitter_;
  AxisEstimator axisEstimator_;
  Odometry odometry_;
  RingColourizer colourizer_;
  std::vector<float> agreementScratch_;  // one slot per ray, reserved once
  // The last colour image, copied (into a buffer allocated once) while the colour camera is
  // slower than the IR pair: the sets between its images are coloured from it.
  cv::Mat keptColour_;
  std::int64_t keptColourNs_ = 0;
  bool haveKeptColour_ = false;
  int setsSinceColourGap_ = 0;  // consecutive sets with a colour image (saturating)
  // The rig's speed along its travel from the odometry of the last two rings, mm/s.
  double speedMmPerS_ = 0.0;
  double lastDistanceMm_ = 0.0;
  std::int64_t lastTimestampNs_ = 0;
  bool haveLastRing_ = false;
  FusionStats stats_;
};

}  // namespace pipescan::profile
