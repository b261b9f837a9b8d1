#include "pipescan/vision/circle_fit.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace pipescan::vision {

float medianInPlace(float* values, std::size_t count) {
  float* middle = values + count / 2;
  std::nth_element(values, middle, values + count);
  return *middle;
}

Circle2 fitCircleRobust(const float* x, const float* y, const unsigned char* use, std::size_t count,
                        double minScale, float* weights, float* scratch, int iterations) {
  Circle2 circle;
  // Kasa: x^2 + y^2 + D x + E y + F = 0 in least squares, about the centroid for conditioning.
  double meanX = 0.0;
  double meanY = 0.0;
  std::size_t used = 0;
  for (std::size_t i = 0; i < count; ++i) {
    weights[i] = use[i] ? 1.0f : 0.0f;
    if (!use[i]) continue;
    meanX += static_cast<double>(x[i]);
    meanY += static_cast<double>(y[i]);
    ++used;
  }
  if (used < 5) return circle;
  meanX /= static_cast<double>(used);
  meanY /= static_cast<double>(used);
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < count; ++i) {
    if (!use[i]) continue;
    const double u = static_cast<double>(x[i]) - meanX;
    const double v = static_cast<double>(y[i]) - meanY;
    const Eigen::Vector3d row(u, v, 1.0);
    normal += row * row.transpose();
    rhs -= row * (u * u + v * v);
  }
  const Eigen::Vector3d solution = normal.ldlt().solve(rhs);
  double cx = -0.5 * solution.x();
  double cy = -0.5 * solution.y();
  double radius = std::sqrt(std::max(cx * cx + cy * cy - solution.z(), 0.0));
  if (!std::isfinite(radius) || radius <= 0.0) return circle;

  double scale = 0.0;
  for (int iteration = 0; iteration < iterations; ++iteration) {
    // Robust scale from the residuals of the points in use.
    std::size_t n = 0;
    for (std::size_t i = 0; i < count; ++i) {
      if (!use[i]) continue;
      const double dx = static_cast<double>(x[i]) - meanX - cx;
      const double dy = static_cast<double>(y[i]) - meanY - cy;
      const double residual = std::sqrt(dx * dx + dy * dy) - radius;
      scratch[n++] = static_cast<float>(std::abs(residual));
    }
    scale = std::max(1.4826 * static_cast<double>(medianInPlace(scratch, n)), minScale);
    const double cutoff = 4.685 * scale;
    // Gauss-Newton step on (cx, cy, r) with Tukey weights.
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    int inliers = 0;
    for (std::size_t i = 0; i < count; ++i) {
      weights[i] = 0.0f;
      if (!use[i]) continue;
      const double dx = static_cast<double>(x[i]) - meanX - cx;
      const double dy = static_cast<double>(y[i]) - meanY - cy;
      const double distance = std::sqrt(dx * dx + dy * dy);
      if (distance <= 0.0) continue;
      const double residual = distance - radius;
      if (std::abs(residual) >= cutoff) continue;
      const double ratio = residual / cutoff;
      const double weight = (1.0 - ratio * ratio) * (1.0 - ratio * ratio);
      weights[i] = static_cast<float>(weight);
      ++inliers;
      const Eigen::Vector3d jacobian(-dx / distance, -dy / distance, -1.0);
      jtj += weight * jacobian * jacobian.transpose();
      jtr += weight * jacobian * residual;
    }
    if (inliers < 5) return circle;
    const Eigen::Vector3d step = jtj.ldlt().solve(-jtr);
    cx += step.x();
    cy += step.y();
    radius += step.z();
    circle.inliers = inliers;
    if (step.norm() < 1e-6 * std::max(radius, 1.0)) break;
  }
  circle.centre = {cx + meanX, cy + meanY};
  circle.radius = radius;
  circle.robustScale = scale;
  circle.valid = std::isfinite(radius) && radius > 0.0;
  return circle;
}

}  // namespace pipescan::vision
