#include "pipescan/geometry/stereo_rectification.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace pipescan::geometry {

namespace {

cv::Mat intrinsicMat(const CameraModel& camera) {
  cv::Mat k;
  cv::eigen2cv(camera.intrinsicMatrix(), k);
  return k;
}

cv::Mat distortionMat(const CameraModel& camera) {
  const Distortion& d = camera.distortion;
  return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
}

}  // namespace

StereoRectification::StereoRectification(const Rig& rig) {
  cv::Mat rotation;
  cv::Mat translation;
  cv::eigen2cv(rig.rightFromLeft.rotation, rotation);
  cv::eigen2cv(Eigen::Vector3d(rig.rightFromLeft.translation), translation);
  cv::Mat r1, r2, p1, p2, q;
  cv::stereoRectify(intrinsicMat(rig.left), distortionMat(rig.left), intrinsicMat(rig.right),
                    distortionMat(rig.right), cv::Size(rig.left.widthPx, rig.left.heightPx),
                    rotation, translation, r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY, -1.0);
  cv::cv2eigen(r1, leftRectFromLeft_);
  cv::cv2eigen(r2, rightRectFromRight_);
  focalPx_ = p1.at<double>(0, 0);
  cxLeft_ = p1.at<double>(0, 2);
  cxRight_ = p2.at<double>(0, 2);
  cy_ = p1.at<double>(1, 2);
  // P2 = [f 0 cx' -f*Tx'; ...] with Tx' the rectified right camera's x offset (negative for a
  // right camera on the +x side: X_right = X_left + T means T.x = -B).
  baselineMm_ = -p2.at<double>(0, 3) / p2.at<double>(0, 0);
}

Eigen::Vector2d StereoRectification::unrectifyRight(const Eigen::Vector2d& rightRectified) const {
  const Eigen::Vector3d rayRect((rightRectified.x() - cxRight_) / focalPx_,
                                (rightRectified.y() - cy_) / focalPx_, 1.0);
  const Eigen::Vector3d ray = rightRectFromRight_.transpose() * rayRect;
  return {ray.x() / ray.z(), ray.y() / ray.z()};
}

Eigen::Vector2d StereoRectification::unrectifyLeft(const Eigen::Vector2d& leftRectified) const {
  const Eigen::Vector3d rayRect((leftRectified.x() - cxLeft_) / focalPx_,
                                (leftRectified.y() - cy_) / focalPx_, 1.0);
  const Eigen::Vector3d ray = leftRectFromLeft_.transpose() * rayRect;
  return {ray.x() / ray.z(), ray.y() / ray.z()};
}

Eigen::Vector3d StereoRectification::triangulate(const Eigen::Vector2d& leftRect,
                                                 double disparityPx) const {
  const double depth = focalPx_ * baselineMm_ / disparityPx;
  const Eigen::Vector3d pointRect((leftRect.x() - cxLeft_) * depth / focalPx_,
                                  (leftRect.y() - cy_) * depth / focalPx_, depth);
  return leftRectFromLeft_.transpose() * pointRect;
}

Eigen::Vector3d StereoRectification::projectToRectified(const Eigen::Vector3d& pointInLeft) const {
  const Eigen::Vector3d pointRect = leftRectFromLeft_ * pointInLeft;
  const double xl = focalPx_ * pointRect.x() / pointRect.z() + cxLeft_;
  const double y = focalPx_ * pointRect.y() / pointRect.z() + cy_;
  return {xl, y, focalPx_ * baselineMm_ / pointRect.z()};
}

}  // namespace pipescan::geometry
