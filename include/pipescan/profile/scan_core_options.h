#pragma once

#include "pipescan/profile/axis_estimator.h"
#include "pipescan/profile/cross_section_fitter.h"
#include "pipescan/vision/image_ring_tracker.h"
#include "pipescan/vision/laser_plane_estimator.h"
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
  /// matched against: 0 means min(rayCount, 1200), spacing ~1.5 px on a 290 px ring, where a
  /// chord departs from the arc by 0.001 px: interpolating between its points costs no
  /// accuracy (the accuracy tests gave the same figures with 2000), and 800 fewer rays cut
  /// 10 % of the instructions at 3000 points.
  int rightRayCount = 0;
  int planePointsPerFrame = 800;  ///< Stereo points per frame fed to the plane estimate.
  vision::RingTrackerOptions tracker;
  vision::StereoMatchOptions stereo;
  vision::PlaneEstimatorOptions plane;
  CrossSectionOptions section;
  AxisEstimatorOptions axis;
  LaserPlaneSource planeSource = LaserPlaneSource::Estimate;
  AxisSource axisSource = AxisSource::RingMotion;
  double rigPlaneOffsetSigmaMm = 0.05;  ///< Trust in a calibrated plane from rig.yaml.
  /// Colour from a colour image exposed at another time than the ring (a slower, unsynchronised
  /// colour camera): move the points by the rig's motion in between (odometry speed along the
  /// travel direction). false: project them where they were measured.
  bool compensateColourMotion = true;
  double maxColourAgeMs = 150.0;  ///< An older colour image (kept from an earlier set) is not
                                  ///< used: the ring gets no colour.
  double maxStereoSigmaMm = 3.0;  ///< Stereo depths less precise than this are not used.
  int rectificationGridPx = 2;
};

/// The right image's ray count that `options` ask for (resolving 0).
int rightRayCount(const ScanCoreOptions& options);

/// Checks `options` and throws InputError naming the option and its valid range.
void validateScanCoreOptions(const ScanCoreOptions& options);

}  // namespace pipescan::profile
