#pragma once

#include <cstddef>

#include <Eigen/Core>

namespace pipescan::vision {

/// A circle in 2D with the robust fit's statistics.
struct Circle2 {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
  double robustScale = 0.0;  ///< Robust (MAD-based) spread of the radial residuals.
  int inliers = 0;           ///< Points with non-zero final weight.
  bool valid = false;
};

/// Robust circle fit: algebraic (Kasa) start, then Gauss-Newton on the geometric residuals with
/// Tukey biweight weights (c = 4.685 robust sigma, sigma from the MAD, never below `minScale`).
/// Outliers (a ghost reflection, a water line) get zero weight and do not move the circle.
/// `x`, `y`: coordinates of `count` points; `use[i] == 0` excludes point i; `weights` (scratch,
/// `count` entries) receives the final weights; `scratch` has `count` entries too.
/// Allocation-free. Pure function.
Circle2 fitCircleRobust(const float* x, const float* y, const unsigned char* use, std::size_t count,
                        double minScale, float* weights, float* scratch, int iterations = 6);

/// Median of `values[0..count)`, reordering them. count > 0.
float medianInPlace(float* values, std::size_t count);

}  // namespace pipescan::vision
