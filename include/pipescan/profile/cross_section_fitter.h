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
  // The ovality prior (see CrossSectionFitter): on a partial arc the ovality harmonic and the
  // centre are nearly interchangeable, so the harmonic is tied to the previous rings' within
  // what the pipe can plausibly change between them.
  double ovalityStartSigmaFraction = 0.02;  ///< Before any ring: harmonic ~ 0 +- this x R.
  double ovalitySigmaFloorMm = 0.005;       ///< Allowed change of each harmonic per ring, mm,
  double ovalityDriftPerMm = 0.001;         ///< ... plus this per mm of travel (roll turns it).
  double ovalityGateChi2 = 16.0;  ///< A fit this far from the prior (chi-square, 2 dof) is a
                                  ///< new shape: refitted without the prior, which restarts.
  double radiusJumpMm = 2.0;      ///< A radius change beyond this between rings: new pipe.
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
/// deviations (FORMAT.md conventions).
/// Partial arcs (water over the invert, faint or hidden sectors): on an arc of 180-270 deg the
/// ovality harmonic can trade against the centre and the radius (cos 2θ and the centre's shift
/// look alike over half a turn), so a free fit drifts by millimetres. The harmonic therefore
/// has a Gaussian prior from the previous rings' fit (its covariance grown by what the pipe may
/// change per ring and per mm of travel): on a full ring the data outweigh it ~50:1, on a half
/// ring it holds the shape. A fit that contradicts the prior (chi-square gate) or a radius
/// jump is a new pipe: the prior restarts from that ring. The radius has no prior, so a change
/// of pipe shows at once. After a water line is removed the section is refitted without it.
/// Preallocated; fit() does not allocate. Bound to one thread; rings in travel order.
class CrossSectionFitter {
 public:
  CrossSectionFitter(int maxPoints, const CrossSectionOptions& options);

  /// Fits `ring.points` (valid ones, rig frame) for pipe axis `axis` (unit, forward); the centre
  /// is placed where the axis pierces `laserPlane`. Returns the section; also writes centerMm,
  /// axis, diameters, ovality, coverage, fitRmsMm, valid and the per-point fields of `ring`.
  CrossSection fit(RingScan& ring, const Eigen::Vector3d& axis, const geometry::Plane& laserPlane);
  /// Forgets the ovality prior (a new run, or a jump in the recording).
  void resetPrior();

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
  // inliers and RMS and `centre` (section plane, about the sample origin), with the harmonics'
  // prior of the ring at `distanceMm`. False: no fit.
  bool fitOval(std::size_t n, double distanceMm, CrossSection& section, Eigen::Vector2d& centre);
  // The harmonics' prior for this ring (`circleRadiusMm`: its robust circle, at `distanceMm`);
  // false: there is no history, `mean` and `covariance` are then the start prior.
  bool priorFor(double circleRadiusMm, double distanceMm, Eigen::Vector2d& mean,
                Eigen::Matrix2d& covariance) const;
  // Samples the valid points about their mean, fits the oval and places the section centre
  // where the axis pierces the laser plane; false: no fit.
  bool fitValidPoints(const RingScan& ring, std::size_t validCount, const Eigen::Vector3d& axis,
                      const geometry::Plane& laserPlane, double distanceMm, CrossSection& section);
  // Each valid point's clock, radius and deviations; invalidates gross outliers. Returns the
  // points left valid.
  std::size_t measurePoints(RingScan& ring, const CrossSection& section) const;

  CrossSectionOptions options_;
  // The ovality prior: the previous ring's harmonics, their covariance, and where it was.
  bool havePrior_ = false;
  Eigen::Vector2d priorHarmonicsMm_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d priorCovariance_ = Eigen::Matrix2d::Zero();
  double priorRadiusMm_ = 0.0;
  double priorScaleMm_ = 0.0;  // that ring's residual scale: the points' noise
  double priorDistanceMm_ = 0.0;
  // The last fitOval's harmonics and their posterior covariance (the next ring's prior).
  Eigen::Vector2d fittedHarmonicsMm_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d fittedCovariance_ = Eigen::Matrix2d::Zero();
  double fittedScaleMm_ = 0.0;
  std::vector<float> u_;
  std::vector<float> v_;
  std::vector<unsigned char> use_;
  std::vector<float> weights_;
  std::vector<float> scratch_;
};

/// Fast atan2 (max error 1e-5 rad), for clock angles of many points.
float fastAtan2(float y, float x);

}  // namespace pipescan::profile
