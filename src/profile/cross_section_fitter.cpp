#include "pipescan/profile/cross_section_fitter.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>

#include "pipescan/vision/circle_fit.h"

namespace pipescan::profile {

namespace {
constexpr float kPiF = std::numbers::pi_v<float>;
}  // namespace

double CrossSectionFitter::removeWaterLine(RingScan& ring, const CrossSection& section) {
  // Candidates: points of the lower half well inside the fitted oval.
  const Eigen::Vector3f centre = section.centreMm.cast<float>();
  const Eigen::Vector3f right = section.rightAxis.cast<float>();
  const Eigen::Vector3f down = section.downAxis.cast<float>();
  std::size_t candidates = 0;
  for (const RingPoint& point : ring.points) {
    if (point.valid && point.clockDeg > 100.0f && point.clockDeg < 260.0f &&
        point.localDeviationMm < -1.0f) {
      ++candidates;
    }
  }
  if (candidates < 20) return 0.0;
  const std::size_t stride = std::max<std::size_t>(1, (candidates + u_.size() - 1) / u_.size());
  std::size_t n = 0;
  std::size_t seen = 0;
  float minU = 1e30f;
  float maxU = -1e30f;
  for (const RingPoint& point : ring.points) {
    if (!(point.valid && point.clockDeg > 100.0f && point.clockDeg < 260.0f &&
          point.localDeviationMm < -1.0f)) {
      continue;
    }
    if (seen++ % stride != 0 || n >= u_.size()) continue;
    const Eigen::Vector3f relative = point.positionMm - centre;
    u_[n] = relative.dot(right);
    v_[n] = relative.dot(down);
    minU = std::min(minU, u_[n]);
    maxU = std::max(maxU, u_[n]);
    ++n;
  }
  // Least-squares line v = m u + b.
  double su = 0, sv = 0, suu = 0, suv = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = static_cast<double>(u_[i]);
    const double v = static_cast<double>(v_[i]);
    su += u;
    sv += v;
    suu += u * u;
    suv += u * v;
  }
  const double count = static_cast<double>(n);
  const double denominator = count * suu - su * su;
  if (!(denominator > 0.0)) return 0.0;
  const double slope = (count * suv - su * sv) / denominator;
  const double intercept = (sv - slope * su) / count;
  double squares = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double residual =
        static_cast<double>(v_[i]) - (slope * static_cast<double>(u_[i]) + intercept);
    squares += residual * residual;
  }
  const double rms = std::sqrt(squares / count);
  const double minChord =
      2.0 * section.radiusMm * std::sin(0.5 * options_.waterMinArcDeg * std::numbers::pi / 180.0);
  // A water surface is flat, nearly level in the section (the crawler stays upright), and long.
  if (rms > options_.waterMaxRmsMm || std::abs(slope) > 0.27 ||
      static_cast<double>(maxU - minU) < minChord || intercept <= 0.0) {
    return 0.0;
  }
  const double tolerance = std::max(3.0 * rms, 1.0);
  for (RingPoint& point : ring.points) {
    if (!point.valid || point.clockDeg < 90.0f || point.clockDeg > 270.0f ||
        point.localDeviationMm > -0.5f) {
      continue;
    }
    const Eigen::Vector3f relative = point.positionMm - centre;
    const double u = static_cast<double>(relative.dot(right));
    const double v = static_cast<double>(relative.dot(down));
    if (std::abs(v - (slope * u + intercept)) < tolerance) {
      point.valid = false;
      point.reason = WallReason::Water;
    }
  }
  return std::max(section.modelRadiusMm(std::numbers::pi) - intercept, 0.0);
}

float fastAtan2(float y, float x) {
  // Octant reduction and a degree-11 odd minimax polynomial on [0, 1].
  const float ax = std::abs(x);
  const float ay = std::abs(y);
  const float big = std::max(ax, ay);
  if (big == 0.0f) return 0.0f;
  const float a = std::min(ax, ay) / big;
  const float s = a * a;
  float r =
      ((((-0.0117212f * s + 0.05265332f) * s - 0.11643287f) * s + 0.19354346f) * s - 0.33262347f) *
          s +
      0.99997726f;
  r *= a;
  if (ay > ax) r = 0.5f * kPiF - r;
  if (x < 0.0f) r = kPiF - r;
  if (y < 0.0f) r = -r;
  return r;
}

double CrossSection::modelRadiusMm(double clockRad) const {
  return radiusMm + cos2Mm * std::cos(2.0 * clockRad) + sin2Mm * std::sin(2.0 * clockRad);
}

CrossSectionFitter::CrossSectionFitter(int maxPoints, const CrossSectionOptions& options)
    : options_(options),
      u_(static_cast<std::size_t>(maxPoints)),
      v_(static_cast<std::size_t>(maxPoints)),
      use_(static_cast<std::size_t>(maxPoints)),
      weights_(static_cast<std::size_t>(maxPoints)),
      scratch_(static_cast<std::size_t>(maxPoints)) {}

namespace {

// The oval model of the section plane: r(θ) = radius + c2 cos 2θ + s2 sin 2θ about (cu, cv).
struct OvalModel {
  double cu = 0.0;
  double cv = 0.0;
  double radius = 0.0;
  double c2 = 0.0;
  double s2 = 0.0;
};

// One Gauss-Newton round's Tukey-weighted normal equations and fit statistics.
struct OvalNormalEquations {
  Eigen::Matrix<double, 5, 5> jtj = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 1> jtr = Eigen::Matrix<double, 5, 1>::Zero();
  int inliers = 0;
  double sumSquares = 0.0;
  double sumWeights = 0.0;
};

// The robust residual scale of the oval: 1.4826 x the median |rho - r(θ)| (scratch receives
// the magnitudes), floored at `minScaleMm`.
double ovalResidualScale(const OvalModel& m, const float* u, const float* v, std::size_t n,
                         float* scratch, double minScaleMm) {
  for (std::size_t i = 0; i < n; ++i) {
    const double du = static_cast<double>(u[i]) - m.cu;
    const double dv = static_cast<double>(v[i]) - m.cv;
    const double rho2 = du * du + dv * dv;
    const double rho = std::sqrt(rho2);
    // cos 2θ and sin 2θ from θ = atan2(du, -dv) without trigonometry.
    const double cos2 = (dv * dv - du * du) / rho2;
    const double sin2 = -2.0 * du * dv / rho2;
    scratch[i] = static_cast<float>(std::abs(rho - (m.radius + m.c2 * cos2 + m.s2 * sin2)));
  }
  return std::max(1.4826 * static_cast<double>(vision::medianInPlace(scratch, n)), minScaleMm);
}

// Accumulates J^T W J and J^T W r over the points with |residual| < cutoff (Tukey biweight) for
// residual = rho - r(θ) in (cu, cv, R, c2, s2).
void accumulateOvalNormalEquations(const OvalModel& m, const float* u, const float* v,
                                   std::size_t n, double cutoff, OvalNormalEquations& equations) {
  for (std::size_t i = 0; i < n; ++i) {
    const double du = static_cast<double>(u[i]) - m.cu;
    const double dv = static_cast<double>(v[i]) - m.cv;
    const double rho2 = du * du + dv * dv;
    const double rho = std::sqrt(rho2);
    if (!(rho > 0.0)) continue;
    const double cos2 = (dv * dv - du * du) / rho2;
    const double sin2 = -2.0 * du * dv / rho2;
    const double residual = rho - (m.radius + m.c2 * cos2 + m.s2 * sin2);
    if (std::abs(residual) >= cutoff) continue;
    const double ratio = residual / cutoff;
    const double weight = (1.0 - ratio * ratio) * (1.0 - ratio * ratio);
    Eigen::Matrix<double, 5, 1> jacobian;
    jacobian << -du / rho, -dv / rho, -1.0, -cos2, -sin2;
    equations.jtj.noalias() += weight * jacobian * jacobian.transpose();
    equations.jtr.noalias() += weight * residual * jacobian;
    equations.sumSquares += weight * residual * residual;
    equations.sumWeights += weight;
    ++equations.inliers;
  }
}

}  // namespace

void CrossSectionFitter::setSectionBasis(CrossSection& section, const Eigen::Vector3d& axis) {
  // "right" is the rig's x made perpendicular to the axis, "down" completes it
  // (right x down = forward), so clock = atan2(right, -down).
  section.rightAxis = (Eigen::Vector3d::UnitX() - axis.x() * axis).normalized();
  section.downAxis = axis.cross(section.rightAxis);
}

std::size_t CrossSectionFitter::sampleSection(const RingScan& ring, const CrossSection& section,
                                              std::size_t validCount,
                                              const Eigen::Vector3d& origin) {
  // Even subsample of the valid points, projected onto the section plane about `origin`.
  const std::size_t capacity = u_.size();
  const std::size_t stride = std::max<std::size_t>(1, (validCount + capacity - 1) / capacity);
  std::size_t n = 0;
  std::size_t seen = 0;
  const Eigen::Vector3f right = section.rightAxis.cast<float>();
  const Eigen::Vector3f down = section.downAxis.cast<float>();
  const Eigen::Vector3f originF = origin.cast<float>();
  for (const RingPoint& point : ring.points) {
    if (!point.valid) continue;
    if (seen++ % stride != 0 || n >= capacity) continue;
    const Eigen::Vector3f relative = point.positionMm - originF;
    u_[n] = relative.dot(right);
    v_[n] = relative.dot(down);
    use_[n] = 1;
    ++n;
  }
  return n;
}

void CrossSectionFitter::resetPrior() {
  havePrior_ = false;
}

bool CrossSectionFitter::priorFor(double circleRadiusMm, double distanceMm, Eigen::Vector2d& mean,
                                  Eigen::Matrix2d& covariance) const {
  if (!havePrior_) {
    // No history: a round pipe, give or take a few percent.
    const double sigma = options_.ovalityStartSigmaFraction * circleRadiusMm;
    mean.setZero();
    covariance = sigma * sigma * Eigen::Matrix2d::Identity();
    return false;
  }
  // The previous ring's posterior, widened by what the shape may change since (a deformed
  // pipe, and the robot's roll turning the harmonics by twice its angle).
  const double drift = options_.ovalityDriftPerMm * std::abs(distanceMm - priorDistanceMm_);
  const double growth = options_.ovalitySigmaFloorMm * options_.ovalitySigmaFloorMm + drift * drift;
  mean = priorHarmonicsMm_;
  covariance = priorCovariance_ + growth * Eigen::Matrix2d::Identity();
  return true;
}

namespace {

// Gauss-Newton on (cu, cv, R, c2, s2) with Tukey weights (residual = rho - r(θ)) from `m`,
// with the Gaussian prior (`priorMean`, `priorInformation`) on (c2, s2) when the information
// is nonzero. `noiseMm` (> 0) puts the prior in the units of the data's normal equations;
// 0: the residual scale of each round. Returns false when too few points remain; `equations`
// and `scale` are the last round's.
bool gaussNewtonOval(const float* u, const float* v, std::size_t n, float* scratch,
                     double minScaleMm, int iterations, const Eigen::Vector2d& priorMean,
                     const Eigen::Matrix2d& priorInformation, double noiseMm, OvalModel& m,
                     OvalNormalEquations& equations, double& scale) {
  for (int iteration = 0; iteration < iterations; ++iteration) {
    scale = ovalResidualScale(m, u, v, n, scratch, minScaleMm);
    equations = OvalNormalEquations{};
    accumulateOvalNormalEquations(m, u, v, n, 4.685 * scale, equations);
    if (equations.inliers < 8) return false;
    // The prior in the same units as the data's normal equations (which carry no 1/sigma^2):
    // x the points' noise, not the residual scale of a model that the data still reject
    // (which would make the prior win exactly when it is wrong).
    const double noise = noiseMm > 0.0 ? noiseMm : scale;
    const Eigen::Matrix2d prior = noise * noise * priorInformation;
    equations.jtj.bottomRightCorner<2, 2>() += prior;
    equations.jtr.tail<2>() += prior * (Eigen::Vector2d(m.c2, m.s2) - priorMean);
    const Eigen::Matrix<double, 5, 1> step = equations.jtj.ldlt().solve(-equations.jtr);
    if (!step.allFinite()) return false;
    m.cu += step(0);
    m.cv += step(1);
    m.radius += step(2);
    m.c2 += step(3);
    m.s2 += step(4);
    if (step.head<3>().norm() < 1e-5 && step.tail<2>().norm() < 1e-5) break;
  }
  return true;
}

// The harmonics' posterior covariance from the last round's normal equations.
Eigen::Matrix2d harmonicsCovariance(const OvalNormalEquations& equations, double scale) {
  const Eigen::Matrix<double, 5, 5> inverse =
      equations.jtj.ldlt().solve(Eigen::Matrix<double, 5, 5>::Identity());
  return scale * scale * inverse.bottomRightCorner<2, 2>();
}

}  // namespace

bool CrossSectionFitter::fitOval(std::size_t n, double distanceMm, CrossSection& section,
                                 Eigen::Vector2d& centre) {
  const vision::Circle2 circle = vision::fitCircleRobust(
      u_.data(), v_.data(), use_.data(), n, options_.minScaleMm, weights_.data(), scratch_.data());
  if (!circle.valid) return false;

  OvalModel start;
  start.cu = circle.centre.x();
  start.cv = circle.centre.y();
  start.radius = circle.radius;
  Eigen::Vector2d priorMean;
  Eigen::Matrix2d priorCovariance;
  const bool fromHistory = priorFor(circle.radius, distanceMm, priorMean, priorCovariance);
  start.c2 = priorMean.x();
  start.s2 = priorMean.y();
  Eigen::Matrix2d information = priorCovariance.inverse();
  OvalModel m = start;
  OvalNormalEquations equations;
  double scale = options_.minScaleMm;
  if (!gaussNewtonOval(u_.data(), v_.data(), n, scratch_.data(), options_.minScaleMm,
                       options_.iterations, priorMean, information,
                       fromHistory ? priorScaleMm_ : 0.0, m, equations, scale)) {
    return false;
  }
  const Eigen::Vector2d offset = Eigen::Vector2d(m.c2, m.s2) - priorMean;
  if (fromHistory && (offset.dot(information * offset) > options_.ovalityGateChi2 ||
                      std::abs(m.radius - priorRadiusMm_) > options_.radiusJumpMm)) {
    // The data contradict the history (a new pipe, a deformation): this ring's own shape,
    // against the start prior only.
    const double sigma = options_.ovalityStartSigmaFraction * circle.radius;
    priorMean.setZero();
    information = Eigen::Matrix2d::Identity() / (sigma * sigma);
    m = start;
    m.c2 = m.s2 = 0.0;
    if (!gaussNewtonOval(u_.data(), v_.data(), n, scratch_.data(), options_.minScaleMm,
                         options_.iterations, priorMean, information, 0.0, m, equations, scale)) {
      return false;
    }
  }
  fittedHarmonicsMm_ = Eigen::Vector2d(m.c2, m.s2);
  fittedCovariance_ = harmonicsCovariance(equations, scale);
  fittedScaleMm_ = scale;
  section.radiusMm = m.radius;
  section.cos2Mm = m.c2;
  section.sin2Mm = m.s2;
  section.inliers = equations.inliers;
  section.rmsMm =
      equations.sumWeights > 0.0 ? std::sqrt(equations.sumSquares / equations.sumWeights) : 0.0;
  centre = Eigen::Vector2d(m.cu, m.cv);
  return true;
}

bool CrossSectionFitter::fitValidPoints(const RingScan& ring, std::size_t validCount,
                                        const Eigen::Vector3d& axis,
                                        const geometry::Plane& laserPlane, double distanceMm,
                                        CrossSection& section) {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (const RingPoint& point : ring.points) {
    if (point.valid) origin += point.positionMm.cast<double>();
  }
  origin /= static_cast<double>(validCount);
  const std::size_t n = sampleSection(ring, section, validCount, origin);
  Eigen::Vector2d centre;
  if (!fitOval(n, distanceMm, section, centre)) return false;
  // The axis through the fitted centre, pierced with the laser plane.
  const Eigen::Vector3d centreProjected =
      origin + centre.x() * section.rightAxis + centre.y() * section.downAxis;
  const double along = laserPlane.normal.dot(axis);
  section.centreMm =
      std::abs(along) > 1e-6
          ? Eigen::Vector3d(centreProjected -
                            (laserPlane.signedDistance(centreProjected) / along) * axis)
          : centreProjected;
  return true;
}

std::size_t CrossSectionFitter::measurePoints(RingScan& ring, const CrossSection& section) const {
  // Per-point outputs for every valid point; gross outliers are not the wall.
  const double radius = section.radiusMm;
  const double c2 = section.cos2Mm;
  const double s2 = section.sin2Mm;
  const double maxDeviation = options_.maxWallDeviationFraction * radius;
  const Eigen::Vector3f right = section.rightAxis.cast<float>();
  const Eigen::Vector3f down = section.downAxis.cast<float>();
  const Eigen::Vector3f centreF = section.centreMm.cast<float>();
  std::size_t wallPoints = 0;
  for (RingPoint& point : ring.points) {
    if (!point.valid) continue;
    const Eigen::Vector3f relative = point.positionMm - centreF;
    const float du = relative.dot(right);
    const float dv = relative.dot(down);
    const float rho = std::sqrt(du * du + dv * dv);
    float clock = fastAtan2(du, -dv);
    if (clock < 0.0f) clock += 2.0f * kPiF;
    const double rho2 = static_cast<double>(rho) * static_cast<double>(rho);
    const double cos2 = rho2 > 0.0 ? (static_cast<double>(dv * dv - du * du)) / rho2 : 1.0;
    const double sin2 = rho2 > 0.0 ? -2.0 * static_cast<double>(du * dv) / rho2 : 0.0;
    const double model = radius + c2 * cos2 + s2 * sin2;
    point.clockDeg = clock * (180.0f / kPiF);
    if (point.clockDeg >= 360.0f) point.clockDeg -= 360.0f;
    point.radiusMm = rho;
    point.deviationMm = static_cast<float>(static_cast<double>(rho) - radius);
    point.localDeviationMm = static_cast<float>(static_cast<double>(rho) - model);
    if (std::abs(static_cast<double>(point.localDeviationMm)) > maxDeviation) {
      point.valid = false;
      point.reason = WallReason::Outlier;
      continue;
    }
    ++wallPoints;
  }
  return wallPoints;
}

CrossSection CrossSectionFitter::fit(RingScan& ring, const Eigen::Vector3d& axisIn,
                                     const geometry::Plane& laserPlane) {
  CrossSection section;
  ring.valid = false;
  const Eigen::Vector3d axis = axisIn.normalized();
  ring.axis = axis;
  setSectionBasis(section, axis);

  const std::size_t rays = ring.points.size();
  std::size_t validCount = 0;
  for (const RingPoint& point : ring.points) validCount += point.valid ? 1 : 0;
  const auto coverage = [&](std::size_t count) {
    return rays == 0 ? 0.0 : 100.0 * static_cast<double>(count) / static_cast<double>(rays);
  };
  ring.coveragePct = coverage(validCount);
  if (validCount < 8 || ring.coveragePct < options_.minCoveragePct) return section;
  if (!fitValidPoints(ring, validCount, axis, laserPlane, ring.distanceMm, section)) {
    return section;
  }

  std::size_t wallPoints = measurePoints(ring, section);
  section.valid = true;  // provisional: the water line search needs the section
  ring.waterDepthMm = removeWaterLine(ring, section);
  if (ring.waterDepthMm > 0.0) {
    // The water line's ends run into the wall, where the robust fit cannot tell them from it:
    // fit the wall again without them.
    wallPoints = 0;
    for (const RingPoint& point : ring.points) wallPoints += point.valid ? 1 : 0;
    if (wallPoints < 8 ||
        !fitValidPoints(ring, wallPoints, axis, laserPlane, ring.distanceMm, section)) {
      section.valid = false;
      return section;
    }
    wallPoints = measurePoints(ring, section);
  }
  ring.coveragePct = coverage(wallPoints);
  const double radius = section.radiusMm;
  const double ovalityAmplitude = std::hypot(section.cos2Mm, section.sin2Mm);
  ring.centerMm = section.centreMm;
  ring.diameterMm = 2.0 * radius;
  ring.maxDiameterMm = 2.0 * (radius + ovalityAmplitude);
  ring.minDiameterMm = 2.0 * (radius - ovalityAmplitude);
  ring.ovalityPct = 100.0 * ovalityAmplitude / radius;
  ring.fitRmsMm = section.rmsMm;
  section.valid = ring.coveragePct >= options_.minCoveragePct;
  ring.valid = section.valid;
  if (section.valid) {
    // This ring's shape is the next one's prior.
    havePrior_ = true;
    priorHarmonicsMm_ = fittedHarmonicsMm_;
    priorCovariance_ = fittedCovariance_;
    priorRadiusMm_ = radius;
    priorScaleMm_ = fittedScaleMm_;
    priorDistanceMm_ = ring.distanceMm;
  }
  return section;
}

}  // namespace pipescan::profile
