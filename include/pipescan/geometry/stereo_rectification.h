#pragma once

#include <Eigen/Core>

#include "pipescan/geometry/rig.h"

namespace pipescan::geometry {

/// The rectified stereo geometry of a rig, as cv::stereoRectify (CALIB_ZERO_DISPARITY, alpha -1,
/// same image size) defines it, derived once at start-up. In rectified coordinates both cameras
/// share focal length f and row coordinate y, so a 3D point seen at rectified column xl in the
/// left and xr in the right image lies at depth Z = f * B / (xl - xr). Immutable value type;
/// thread-safe.
class StereoRectification {
 public:
  /// Derives the rectification of `rig`'s IR pair. The rig must hold a horizontal pair
  /// (|T.x| dominant, right camera to the +x side).
  explicit StereoRectification(const Rig& rig);

  double focalPx() const { return focalPx_; }        ///< Rectified focal length f, px.
  double baselineMm() const { return baselineMm_; }  ///< Rectified baseline B, mm.
  double cxLeft() const { return cxLeft_; }
  double cxRight() const { return cxRight_; }
  double cy() const { return cy_; }
  /// Rotation taking left-camera coordinates into the left rectified frame (R1).
  const Eigen::Matrix3d& leftRectFromLeft() const { return leftRectFromLeft_; }
  /// Rotation taking right-camera coordinates into the right rectified frame (R2).
  const Eigen::Matrix3d& rightRectFromRight() const { return rightRectFromRight_; }

  /// Undistorted normalised left coordinates -> rectified left pixel.
  Eigen::Vector2d rectifyLeft(const Eigen::Vector2d& leftNormalized) const {
    return rectify(leftRectFromLeft_, cxLeft_, leftNormalized);
  }
  /// Undistorted normalised right coordinates -> rectified right pixel.
  Eigen::Vector2d rectifyRight(const Eigen::Vector2d& rightNormalized) const {
    return rectify(rightRectFromRight_, cxRight_, rightNormalized);
  }
  /// Rectified right pixel -> undistorted normalised right coordinates.
  Eigen::Vector2d unrectifyRight(const Eigen::Vector2d& rightRectified) const;
  /// Rectified left pixel -> undistorted normalised left coordinates.
  Eigen::Vector2d unrectifyLeft(const Eigen::Vector2d& leftRectified) const;

  /// Disparity (px) of a point: xl - xr corrected for the principal points' offset.
  double disparity(double xLeftRect, double xRightRect) const {
    return (xLeftRect - cxLeft_) - (xRightRect - cxRight_);
  }
  /// Point (mm, left camera frame) seen at rectified left pixel `leftRect` with disparity
  /// `disparityPx` > 0.
  Eigen::Vector3d triangulate(const Eigen::Vector2d& leftRect, double disparityPx) const;

  /// Rectified left pixel and disparity of a point given in the left camera frame.
  Eigen::Vector3d projectToRectified(const Eigen::Vector3d& pointInLeft) const;

 private:
  Eigen::Vector2d rectify(const Eigen::Matrix3d& rectFromCamera, double cx,
                          const Eigen::Vector2d& normalized) const {
    const Eigen::Vector3d ray =
        rectFromCamera * Eigen::Vector3d(normalized.x(), normalized.y(), 1.0);
    return {focalPx_ * ray.x() / ray.z() + cx, focalPx_ * ray.y() / ray.z() + cy_};
  }

  Eigen::Matrix3d leftRectFromLeft_;
  Eigen::Matrix3d rightRectFromRight_;
  double focalPx_ = 0.0;
  double baselineMm_ = 0.0;
  double cxLeft_ = 0.0;
  double cxRight_ = 0.0;
  double cy_ = 0.0;
};

}  // namespace pipescan::geometry
