#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "pipescan/geometry/plane.h"
#include "pipescan/profile/ring_scan.h"

namespace pipescan::profile {

/// Tuning of the cross-section fit.
struct CrossSectionOptions {
  double minScaleMm = 0.08;  ///< Floor of the robust residual scale (sensor noise level).
  int maxFitPoints = 1024;   ///< The fit uses an even subsample of at most this many points.
  int iterations = 5;        ///< Gauss-Newton rounds of the oval model.
  double maxWallDeviationFraction = 0.2;  ///< |local deviation| beyond this share of the radius
                                          ///< is not the wall (water line, reflection): invalid.
  double minCoveragePct = 30.0;           ///< A ring with less valid circumference is not measured.
  double waterMaxRmsMm = 1.0;             ///< A water line is straight to within this RMS, mm.
  double waterMinArcDeg = 15.0;  ///< ... and spans at least this much of the circumference.
};

/// The fitted cross-section in the plane perpendicular to the pipe axis.
struct CrossSection {
  Eigen::Vector3d rightAxis = Eigen::Vector3d::UnitX();  ///< Section basis (rig frame): clock 90.
  Eigen::Vector3d downAxis = Eigen::Vector3d::UnitY();   ///< Clock 180.
  Eigen::Vector3d centreMm = Eigen::Vector3d::Zero();    ///< Axis meets the laser plane (rig).
  double radiusMm = 0.0;                                 ///< Mean radius (the fitted circle).
  double cos2Mm = 0.0;  ///< Ovality harmonics: r(clock) = R + c cos 2θ + s sin 2θ.
  double sin2Mm = 0.0;
  double rmsMm = 0.0;
  int inliers = 0;
  bool valid = false;

  /// Radius of the fitted oval at clock angle `clockRad`.
  double modelRadiusMm(double clockRad) const;
};

/// Robust cross-section of a ring: the measured points are projected along the pipe axis onto
/// the plane perpendicular to it (so a tilted robot's oblique section becomes the true one), and
/// a circle plus the second (ovality) harmonic is fitted by Gauss-Newton with Tukey weights whose
/// scale comes from the residuals' MAD: defects, pits and the water line are outliers and do not
/// bias the diameter. Fills the ring's fit fields and each point's clock angle, radius and
/// deviations (FORMAT.md conventions). Preallocated; fit() does not allocate. Bound to one thread.
class CrossSectionFitter {
 public:
  CrossSectionFitter(int maxPoints, const CrossSectionOptions& options);

  /// Fits `ring.points` (valid ones, rig frame) for pipe axis `axis` (unit, forward); the centre
  /// is placed where the axis pierces `laserPlane`. Returns the section; also writes centerMm,
  /// axis, diameters, ovality, coverage, fitRmsMm, valid and the per-point fields of `ring`.
  CrossSection fit(RingScan& ring, const Eigen::Vector3d& axis, const geometry::Plane& laserPlane);

 private:
  // Finds a straight, nearly horizontal run of inward points at the invert (standing water: the
  // laser draws on its flat surface), marks those points invalid and returns the water depth.
  double removeWaterLine(RingScan& ring, const CrossSection& section);
  // The steps of fit(), in order.
  static void setSectionBasis(CrossSection& section, const Eigen::Vector3d& axis);
  // Fills u_, v_, use_ with an even subsample of the valid points in the section plane about
  // `origin`; returns their number.
  std::size_t sampleSection(const RingScan& ring, const CrossSection& section,
                            std::size_t validCount, const Eigen::Vector3d& origin);
  // Robust circle, then Gauss-Newton of the oval; fills the section's radius, harmonics,
  // inliers and RMS and `centre` (section plane, about the sample origin). False: no fit.
  bool fitOval(std::size_t n, CrossSection& section, Eigen::Vector2d& centre);
  // Each valid point's clock, radius and deviations; invalidates gross outliers. Returns the
  // points left valid.
  std::size_t measurePoints(RingScan& ring, const CrossSection& section) const;

  CrossSectionOptions options_;
  std::vector<float> u_;
  std::vector<float> v_;
  std::vector<unsigned char> use_;
  std::vector<float> weights_;
  std::vector<float> scratch_;
};

/// Fast atan2 (max error 1e-5 rad), for clock angles of many points.
float fastAtan2(float y, float x);

}  // namespace pipescan::profile
