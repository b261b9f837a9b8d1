#include "pipescan/vision/laser_plane_estimator.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "pipescan/vision/circle_fit.h"

namespace pipescan::vision {

LaserPlaneEstimator::LaserPlaneEstimator(int maxPointsPerFrame,
                                         const PlaneEstimatorOptions& options)
    : options_(options),
      points_(static_cast<std::size_t>(maxPointsPerFrame)),
      sigmas_(static_cast<std::size_t>(maxPointsPerFrame)),
      scratch_(static_cast<std::size_t>(maxPointsPerFrame)) {}

void LaserPlaneEstimator::reset() {
  accumulated_ = {};
  plane_.reset();
  framesUsed_ = 0;
  offsetSigmaMm_ = 0.0;
  rmsResidualMm_ = 0.0;
}

void LaserPlaneEstimator::addPoint(const Eigen::Vector3f& pointMm, float sigmaMm) {
  if (frameCount_ >= static_cast<int>(points_.size())) return;
  if (!(sigmaMm > 0.0f) || sigmaMm > static_cast<float>(options_.maxPointSigmaMm)) return;
  if (!pointMm.allFinite()) return;
  points_[static_cast<std::size_t>(frameCount_)] = pointMm;
  sigmas_[static_cast<std::size_t>(frameCount_)] = sigmaMm;
  ++frameCount_;
}

std::optional<geometry::Plane> LaserPlaneEstimator::planeFromMoments(const Moments& moments) {
  if (!(moments.weight > 0.0)) return std::nullopt;
  const Eigen::Vector3d centroid = moments.first / moments.weight;
  const Eigen::Matrix3d scatter = moments.second / moments.weight - centroid * centroid.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  if (solver.info() != Eigen::Success) return std::nullopt;
  Eigen::Vector3d normal = solver.eigenvectors().col(0);  // smallest eigenvalue
  if (normal.z() < 0.0) normal = -normal;
  // A ring spans two dimensions; a degenerate (line-like) set has no plane.
  if (solver.eigenvalues()(1) < 1e-3 * solver.eigenvalues()(2)) return std::nullopt;
  return geometry::Plane{normal, -normal.dot(centroid)};
}

bool LaserPlaneEstimator::endFrame() {
  const int n = frameCount_;
  if (n < options_.minPointsPerFrame) return false;
  const auto count = static_cast<std::size_t>(n);
  // Seed: the running estimate, or this frame's plain weighted least squares.
  std::optional<geometry::Plane> estimate = plane_;
  Moments frame;
  auto accumulate = [&](auto&& weightOf) {
    frame = {};
    for (std::size_t i = 0; i < count; ++i) {
      const double weight = weightOf(i);
      if (weight <= 0.0) continue;
      const Eigen::Vector3d p = points_[i].cast<double>();
      frame.weight += weight;
      frame.first += weight * p;
      frame.second += weight * p * p.transpose();
    }
  };
  auto inverseVariance = [&](std::size_t i) {
    const double sigma = static_cast<double>(sigmas_[i]);
    return 1.0 / (sigma * sigma);
  };
  if (!estimate) {
    accumulate(inverseVariance);
    estimate = planeFromMoments(frame);
    if (!estimate) return false;
  }
  // Tukey reweighting on normalised residuals; three rounds are plenty from a good seed.
  double cutoff = 0.0;
  for (int round = 0; round < 3; ++round) {
    for (std::size_t i = 0; i < count; ++i) {
      scratch_[i] =
          static_cast<float>(std::abs(estimate->signedDistance(points_[i].cast<double>())) /
                             static_cast<double>(sigmas_[i]));
    }
    const double scale =
        std::max(1.4826 * static_cast<double>(medianInPlace(scratch_.data(), count)), 1.0);
    cutoff = 4.685 * scale;
    accumulate([&](std::size_t i) {
      const double z = std::abs(estimate->signedDistance(points_[i].cast<double>())) /
                       static_cast<double>(sigmas_[i]);
      if (z >= cutoff) return 0.0;
      const double ratio = z / cutoff;
      return inverseVariance(i) * (1.0 - ratio * ratio) * (1.0 - ratio * ratio);
    });
    const auto refined = planeFromMoments(frame);
    if (!refined) return false;
    estimate = refined;
  }
  // Residual statistics of this frame's inliers.
  double sumWeightedSquares = 0.0;
  double sumSquares = 0.0;
  int inliers = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const double residual = estimate->signedDistance(points_[i].cast<double>());
    if (std::abs(residual) / static_cast<double>(sigmas_[i]) >= cutoff) continue;
    sumWeightedSquares += inverseVariance(i) * residual * residual;
    sumSquares += residual * residual;
    ++inliers;
  }
  if (inliers < options_.minPointsPerFrame) return false;
  frame.weightedResidualSquared = sumWeightedSquares;
  frame.points = inliers;
  rmsResidualMm_ = std::sqrt(sumSquares / inliers);

  const double keep = options_.forgetting;
  accumulated_.weight = keep * accumulated_.weight + frame.weight;
  accumulated_.points = keep * accumulated_.points + frame.points;
  accumulated_.first = keep * accumulated_.first + frame.first;
  accumulated_.second = keep * accumulated_.second + frame.second;
  accumulated_.weightedResidualSquared =
      keep * accumulated_.weightedResidualSquared + frame.weightedResidualSquared;
  const auto combined = planeFromMoments(accumulated_);
  if (!combined) return false;
  plane_ = combined;
  // Offset uncertainty: the inverse-variance weighted mean's error, inflated by the observed
  // scatter (reduced chi-square) when the points' sigmas are optimistic.
  const double reducedChiSquare =
      accumulated_.weightedResidualSquared / std::max(accumulated_.points, 1.0);
  offsetSigmaMm_ = std::sqrt(std::max(reducedChiSquare, 1.0) / accumulated_.weight);
  ++framesUsed_;
  return true;
}

}  // namespace pipescan::vision
