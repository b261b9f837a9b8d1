#include "pipescan/geometry/camera_model.h"

#include <cmath>

#include <Eigen/LU>

namespace pipescan::geometry {

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& undistorted) const {
  const double x = undistorted.x();
  const double y = undistorted.y();
  const double r2 = x * x + y * y;
  const Distortion& d = distortion;
  const double radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  return {x * radial + 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x),
          y * radial + d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y};
}

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& undistorted,
                                     Eigen::Matrix2d& jacobian) const {
  const double x = undistorted.x();
  const double y = undistorted.y();
  const double r2 = x * x + y * y;
  const Distortion& d = distortion;
  const double radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  // d(radial)/d(r2)
  const double slope = d.k1 + r2 * (2.0 * d.k2 + 3.0 * d.k3 * r2);
  jacobian(0, 0) = radial + 2.0 * x * x * slope + 2.0 * d.p1 * y + 6.0 * d.p2 * x;
  jacobian(0, 1) = 2.0 * x * y * slope + 2.0 * d.p1 * x + 2.0 * d.p2 * y;
  jacobian(1, 0) = jacobian(0, 1);
  jacobian(1, 1) = radial + 2.0 * y * y * slope + 6.0 * d.p1 * y + 2.0 * d.p2 * x;
  return {x * radial + 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x),
          y * radial + d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y};
}

std::optional<Eigen::Vector2d> CameraModel::undistort(const Eigen::Vector2d& distorted) const {
  return undistort(distorted, distorted);
}

std::optional<Eigen::Vector2d> CameraModel::undistort(const Eigen::Vector2d& distorted,
                                                      const Eigen::Vector2d& guess) const {
  // Newton's method on distort(u) = distorted. OpenCV's undistortPoints uses a fixed-point
  // iteration that stalls near the image corners of wide lenses; Newton converges
  // quadratically wherever the model is invertible (positive Jacobian determinant).
  constexpr int kMaxIterations = 30;
  constexpr double kTolerance = 1e-12;
  Eigen::Vector2d estimate = guess;
  Eigen::Matrix2d jacobian;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    const Eigen::Vector2d residual = distort(estimate, jacobian) - distorted;
    if (residual.squaredNorm() < kTolerance * kTolerance) return estimate;
    const double determinant = jacobian.determinant();
    if (!(determinant > 1e-6)) return std::nullopt;  // folded or degenerate lens model here
    Eigen::Vector2d step = jacobian.inverse() * residual;
    // Damp steps that would leave the region where the polynomial is meaningful.
    const double stepNorm = step.norm();
    if (stepNorm > 0.5) step *= 0.5 / stepNorm;
    estimate -= step;
    if (!std::isfinite(estimate.x()) || !std::isfinite(estimate.y())) return std::nullopt;
  }
  const Eigen::Vector2d residual = distort(estimate) - distorted;
  if (residual.norm() < 1e-10) return estimate;
  return std::nullopt;
}

}  // namespace pipescan::geometry
