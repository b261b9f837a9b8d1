#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pipescan/geometry/plane.h"
#include "pipescan/geometry/rig.h"

namespace pipescan::calibration {

/// One laser point seen by both IR cameras, in raw (distorted) pixels. The pair must be matched
/// WITHOUT the rig's epipolar geometry (e.g. the same clock angle about each image's ring
/// centre, where the stripe crosses the rows at less than ~45 degrees), or the row error is zero
/// by construction and the check cannot see a rotated camera. Plain value type.
struct LaserCorrespondence {
  Eigen::Vector2d leftPx = Eigen::Vector2d::Zero();
  Eigen::Vector2d rightPx = Eigen::Vector2d::Zero();
};

/// Tolerances of the field check; see checkRig() for how each threshold follows from them.
/// Plain value type.
struct RigCheckOptions {
  /// 1-sigma localisation error of one laser point in one image, px (the stripe extraction's
  /// own estimate; 0.2 px is a sharp stripe). The check measures the noise from the row
  /// residuals and uses the larger of the two.
  double pointSigmaPx = 0.2;
  /// The diameter accuracy the scan must keep, mm (issue 7: 0.3 mm).
  double diameterToleranceMm = 0.3;
  /// Fewer usable correspondences than this make the check inconclusive.
  int minPoints = 50;
};

/// The outcome of a field check.
enum class RigVerdict {
  Holds,         ///< Every check is within its tolerance: keep using the rig.
  Fails,         ///< At least one check is out of tolerance: recalibrate.
  Inconclusive,  ///< Too few usable points to tell.
};

/// "holds", "fails", "inconclusive".
const char* toString(RigVerdict verdict);

/// Field check of a rig on laser points of a recording. Plain value type.
struct RigCheckReport {
  RigVerdict verdict = RigVerdict::Inconclusive;
  std::vector<std::string> findings;  ///< One sentence per check that failed (or why none ran).

  int pointsGiven = 0;
  int pointsUsed = 0;     ///< Unprojectable in both cameras, positive disparity, not outliers.
  int rowOutliers = 0;    ///< Pairs whose row error is beyond 4 robust sigma of the rest.
  int planeOutliers = 0;  ///< Of the others, points beyond 4 robust sigma of the plane.

  // Epipolar consistency: row error = left row - right row after rectification, px.
  double rowErrorMedianPx = 0.0;  ///< Of |row error|.
  double rowErrorP95Px = 0.0;
  double rowErrorMaxPx = 0.0;
  /// The row error explained by a small relative rotation of the cameras (or a focal/principal
  /// point change): the model a + b x + c y + d xy + e y^2 in rectified normalised coordinates,
  /// largest |value| over the points, px.
  double systematicRowErrorPx = 0.0;
  double rowNoisePx = 0.0;      ///< RMS of the row errors about that model, px.
  double rowTolerancePx = 0.0;  ///< The systematic row error allowed, px.
  /// The model's constant, x and xy terms divided by the focal length: the right camera's
  /// apparent rotation about the rectified x axis (pitch), z axis (roll) and y axis (yaw), deg.
  double apparentPitchDeg = 0.0;
  double apparentRollDeg = 0.0;
  double apparentYawDeg = 0.0;

  // Laser plane fitted to the triangulated points (rig frame).
  geometry::Plane laserPlane;
  double planeRmsMm = 0.0;          ///< RMS distance of the inliers from it.
  double planeExpectedRmsMm = 0.0;  ///< What the point noise alone gives.
  double depthMm = 0.0;             ///< Median depth of the points.
  double ringDiameterMm = 0.0;      ///< 2 x RMS distance from their centroid in the plane.
  double depthToleranceMm = 0.0;    ///< Depth bias allowed: diameterTolerance * depth / diameter.
  /// Compared with the rig's stored laser_plane, when it has one: distance of the points'
  /// centroid from the stored plane (mm) and the angle between the normals (deg).
  std::optional<double> storedPlaneOffsetMm;
  std::optional<double> storedPlaneAngleDeg;
  double angleToleranceDeg = 0.0;
};

/// Checks whether `rig` still describes the IR pair, from laser points seen by both cameras.
///
/// Rows: after rectification with the rig, a point must lie on the same row in both images.
/// A small rotation of the right camera relative to the left shifts the rows by the model in
/// RigCheckReport (pitch: a constant ~f * angle; roll: growing with x; yaw: with x * y). The
/// row matcher then takes the stripe e px off along the row; where the stripe crosses the rows
/// at 45 degrees that is a disparity error of e px, a depth error of Z^2 e / (f B). The
/// tolerance is the row error that makes that depth error the allowed depth bias (below), plus
/// 3 sigma of the model's fit uncertainty.
///
/// Plane: the triangulated points are fitted with a plane (robustly); its RMS residual must be
/// within 2x (+0.05 mm) of what the point noise gives (Z^2 / (f B) times the disparity noise,
/// along the normal; the disparity noise is the row residuals' RMS, at least sqrt(2) *
/// pointSigmaPx): more means mismatched points or a wrong lens model. A depth bias dZ scales
/// the ring by dZ / Z, so the allowed bias is diameterTolerance * Z / D. When the rig holds a
/// laser plane, the points' centroid must lie within that bias of it (plus 3 sigma), and the
/// normals agree within bias / ring radius: this is what catches a change of the baseline, which
/// keeps rows aligned and planes planar, and the main effect of a change of the cameras'
/// relative yaw (a disparity offset; its row effect, the xy term, is second order).
///
/// Pure function; thread-safe. Throws nothing for bad points (they are dropped and counted).
RigCheckReport checkRig(const geometry::Rig& rig,
                        const std::vector<LaserCorrespondence>& correspondences,
                        const RigCheckOptions& options = {});

/// The report for the user as plain text: the verdict first, then the numbers and tolerances.
std::string formatRigCheckReport(const RigCheckReport& report);

}  // namespace pipescan::calibration
