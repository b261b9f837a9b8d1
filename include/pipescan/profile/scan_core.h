#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "pipescan/common/frame_set.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/geometry/stereo_rectification.h"
#include "pipescan/profile/axis_estimator.h"
#include "pipescan/profile/cross_section_fitter.h"
#include "pipescan/profile/odometry.h"
#include "pipescan/profile/ring_scan.h"
#include "pipescan/vision/image_ring_tracker.h"
#include "pipescan/vision/laser_plane_estimator.h"
#include "pipescan/vision/rectification_map.h"
#include "pipescan/vision/row_stereo_matcher.h"

namespace pipescan::profile {

/// Where the laser plane used for the ill-conditioned sectors comes from.
enum class LaserPlaneSource {
  Estimate,      ///< Always estimate online from stereo (no field calibration).
  RigIfPresent,  ///< rig.yaml's laser_plane when present, else estimate.
};

/// Where the pipe axis comes from.
enum class AxisSource {
  RingMotion,   ///< From the ring centre's motion with odometry (AxisEstimator).
  LaserNormal,  ///< Assume the laser plane is perpendicular to the pipe.
};

/// Options of the whole per-frame measurement, validated and fixed at start-up.
struct ScanCoreOptions {
  int rayCount = 3000;  ///< Rays (points) per revolution, 1000..12000.
  /// Rays cast in the right image, whose stripe only serves as the polyline the left rows are
  /// matched against: 0 means min(rayCount, 2000), spacing ~0.9 px on the ring, dense enough
  /// that interpolating between its points costs no accuracy.
  int rightRayCount = 0;
  int planePointsPerFrame = 1500;  ///< Stereo points per frame fed to the plane estimate.
  vision::RingTrackerOptions tracker;
  vision::StereoMatchOptions stereo;
  vision::PlaneEstimatorOptions plane;
  CrossSectionOptions section;
  AxisEstimatorOptions axis;
  LaserPlaneSource planeSource = LaserPlaneSource::Estimate;
  AxisSource axisSource = AxisSource::RingMotion;
  double rigPlaneOffsetSigmaMm = 0.05;  ///< Trust in a calibrated plane from rig.yaml.
  double maxStereoSigmaMm = 3.0;        ///< Stereo depths less precise than this are not used.
  int rectificationGridPx = 2;
};

/// Per-frame diagnostic counters of the scan core (for status and tests).
struct ScanCoreStats {
  int leftHits = 0;
  int rightHits = 0;
  int stereoPoints = 0;  ///< Points with a well-conditioned stereo depth.
  int planePoints = 0;   ///< Points measured by the laser plane alone.
  int fusedPoints = 0;
  int rejectedPoints = 0;  ///< Stereo and plane depths disagreed: no point.
  bool planeUpdated = false;
};

/// The scan core: one stereo frame set -> one measured cross-section (RingScan). Runs the same
/// code for `pipescan process` and the daemon. Stages: laser stripe along rays in both raw IR
/// images (tracked), per-point rectification, row stereo matching against the right ring's
/// polyline, triangulation, the laser plane (online estimate or rig.yaml) for the sectors where
/// rows run along the ring, fusion along each left ray, then the robust cross-section
/// perpendicular to the estimated pipe axis, the robot pose and odometry.
/// The per-frame work can be split: beginFrame (extraction), triangulateRays over disjoint ray
/// ranges (possibly on several threads), endFrame (plane, fusion, fit). process() does all three.
/// Everything is allocated at construction; no heap allocation per frame.
/// Bound to one thread, except triangulateRays on disjoint ranges between beginFrame and endFrame.
class ScanCore {
 public:
  ScanCore(const geometry::Rig& rig, const ScanCoreOptions& options);

  /// Measures one frame set into `ring` (whose points are sized to rayCount once).
  void process(const FrameSet& frame, RingScan& ring);

  /// Stage 1: odometry and stripe extraction in both images; returns false when the left image
  /// has no ring (then endFrame reports an invalid ring).
  bool beginFrame(const FrameSet& frame);
  /// Stage 2: stereo depth for rays [begin, end).
  void triangulateRays(int begin, int end);
  /// Stage 3: plane update, fusion and the cross-section, into `ring`.
  void endFrame(RingScan& ring);

  int rayCount() const { return options_.rayCount; }
  const geometry::Rig& rig() const { return rig_; }
  const geometry::StereoRectification& rectification() const { return rectification_; }
  const ScanCoreOptions& options() const { return options_; }
  /// The laser plane currently used (rig or estimate), if any.
  std::optional<geometry::Plane> laserPlane() const;
  const vision::LaserPlaneEstimator& planeEstimator() const { return planeEstimator_; }
  const ScanCoreStats& lastStats() const { return stats_; }
  const vision::ImageRingTracker& leftTracker() const { return leftTracker_; }
  const vision::ImageRingTracker& rightTracker() const { return rightTracker_; }

 private:
  struct RayDepth {
    Eigen::Vector3f direction = Eigen::Vector3f::Zero();  // unit left ray
    float stereoRange = 0.0f;                             // distance along the ray from stereo, mm
    float stereoRangeSigma = 0.0f;                        // its 1-sigma, mm
    float pixelSigma = 0.0f;                              // across-stripe pixel error
    bool hasRay = false;
    bool hasStereo = false;
  };

  geometry::Rig rig_;
  ScanCoreOptions options_;
  geometry::StereoRectification rectification_;
  vision::RectificationMap leftMap_;
  vision::RectificationMap rightMap_;
  vision::ImageRingTracker leftTracker_;
  vision::ImageRingTracker rightTracker_;
  vision::RowStereoMatcher matcher_;
  vision::LaserPlaneEstimator planeEstimator_;
  CrossSectionFitter fitter_;
  AxisEstimator axisEstimator_;
  Odometry odometry_;

  // Per-frame state between the stages.
  std::int64_t frameIndex_ = 0;
  std::int64_t timestampNs_ = 0;
  double distanceMm_ = 0.0;
  bool leftFound_ = false;
  bool rightFound_ = false;
  vision::RectifiedRing leftRect_;
  vision::RectifiedRing rightRect_;
  std::vector<RayDepth> rays_;
  std::optional<geometry::Plane> framePlane_;  // plane known at beginFrame (prediction)
  ScanCoreStats stats_;
};

/// The right image's ray count that `options` ask for (resolving 0).
int rightRayCount(const ScanCoreOptions& options);

/// Checks `options` and throws InputError naming the option and its valid range.
void validateScanCoreOptions(const ScanCoreOptions& options);

}  // namespace pipescan::profile
