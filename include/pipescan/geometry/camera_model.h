#pragma once

#include <optional>

#include <Eigen/Core>

namespace pipescan::geometry {

/// Brown-Conrady lens distortion with OpenCV's coefficient order and definition (k1 k2 p1 p2 k3).
struct Distortion {
  double k1 = 0.0;
  double k2 = 0.0;
  double p1 = 0.0;
  double p2 = 0.0;
  double k3 = 0.0;
};

/// Pinhole camera with Brown-Conrady distortion, identical to OpenCV's model (no skew).
/// Frames follow OpenCV: x right, y down, z forward. "Normalised" coordinates are (X/Z, Y/Z);
/// "pixel" coordinates are raw (distorted) image coordinates with (0,0) at the centre of the
/// top-left pixel. Plain value type; all methods are const and thread-safe.
struct CameraModel {
  int widthPx = 0;
  int heightPx = 0;
  double fx = 0.0;  ///< Focal length in pixels, x.
  double fy = 0.0;  ///< Focal length in pixels, y.
  double cx = 0.0;  ///< Principal point, px.
  double cy = 0.0;
  Distortion distortion;

  /// Undistorted normalised coordinates -> distorted normalised coordinates (OpenCV's model).
  Eigen::Vector2d distort(const Eigen::Vector2d& undistorted) const;

  /// distort() and its 2x2 Jacobian d(distorted)/d(undistorted).
  Eigen::Vector2d distort(const Eigen::Vector2d& undistorted, Eigen::Matrix2d& jacobian) const;

  /// Inverse of distort() by Newton's method, converged to 1e-12 in normalised units (far below
  /// 1e-4 px). nullopt when the lens model is not invertible there (beyond the radius where the
  /// distortion polynomial folds back) or Newton does not converge.
  std::optional<Eigen::Vector2d> undistort(const Eigen::Vector2d& distorted) const;

  /// As undistort(), seeded with `guess` (e.g. from a lookup table) so that one or two Newton
  /// steps suffice; the result is as exact as undistort()'s.
  std::optional<Eigen::Vector2d> undistort(const Eigen::Vector2d& distorted,
                                           const Eigen::Vector2d& guess) const;

  /// 3D point in this camera's frame (mm, z > 0 required) -> raw pixel.
  Eigen::Vector2d project(const Eigen::Vector3d& pointInCamera) const {
    return normalizedToPixel(distort(Eigen::Vector2d(pointInCamera.x() / pointInCamera.z(),
                                                     pointInCamera.y() / pointInCamera.z())));
  }

  /// Raw pixel -> undistorted normalised coordinates (the ray (x, y, 1)); see undistort().
  std::optional<Eigen::Vector2d> unproject(const Eigen::Vector2d& pixel) const {
    return undistort(pixelToNormalized(pixel));
  }

  /// Distorted normalised -> pixel, by the intrinsic matrix only.
  Eigen::Vector2d normalizedToPixel(const Eigen::Vector2d& normalized) const {
    return {fx * normalized.x() + cx, fy * normalized.y() + cy};
  }
  /// Pixel -> distorted normalised, by the intrinsic matrix only.
  Eigen::Vector2d pixelToNormalized(const Eigen::Vector2d& pixel) const {
    return {(pixel.x() - cx) / fx, (pixel.y() - cy) / fy};
  }

  /// True when `pixel` lies inside the image, `marginPx` away from its border.
  bool contains(const Eigen::Vector2d& pixel, double marginPx = 0.0) const {
    return pixel.x() >= marginPx && pixel.y() >= marginPx && pixel.x() <= widthPx - 1 - marginPx &&
           pixel.y() <= heightPx - 1 - marginPx;
  }

  /// The 3x3 intrinsic matrix K.
  Eigen::Matrix3d intrinsicMatrix() const {
    Eigen::Matrix3d k;
    k << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
    return k;
  }
};

}  // namespace pipescan::geometry
