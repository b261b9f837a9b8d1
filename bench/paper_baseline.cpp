#include "paper_baseline.h"

#include <cmath>
#include <numbers>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

namespace pipescan::bench {

namespace {
cv::Mat intrinsics(const geometry::CameraModel& camera) {
  return (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
}
cv::Mat distortion(const geometry::CameraModel& camera) {
  const auto& d = camera.distortion;
  return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
}
}  // namespace

PaperBaseline::PaperBaseline(const geometry::Rig& rig, int rayCount)
    : rectification_(rig), rayCount_(rayCount) {
  const cv::Size size(rig.left.widthPx, rig.left.heightPx);
  cv::Mat r1, r2;
  cv::eigen2cv(Eigen::Matrix3d(rectification_.leftRectFromLeft()), r1);
  cv::eigen2cv(Eigen::Matrix3d(rectification_.rightRectFromRight()), r2);
  const double f = rectification_.focalPx();
  const cv::Mat p1 =
      (cv::Mat_<double>(3, 3) << f, 0, rectification_.cxLeft(), 0, f, rectification_.cy(), 0, 0, 1);
  const cv::Mat p2 = (cv::Mat_<double>(3, 3) << f, 0, rectification_.cxRight(), 0, f,
                      rectification_.cy(), 0, 0, 1);
  // Fixed-point maps: OpenCV's fastest remap path, so the baseline is not handicapped.
  cv::initUndistortRectifyMap(intrinsics(rig.left), distortion(rig.left), r1, p1, size, CV_16SC2,
                              leftMapA_, leftMapB_);
  cv::initUndistortRectifyMap(intrinsics(rig.right), distortion(rig.right), r2, p2, size, CV_16SC2,
                              rightMapA_, rightMapB_);
  points_.reserve(static_cast<std::size_t>(rayCount));
}

int PaperBaseline::process(const FrameSet& frame) {
  points_.clear();
  cv::remap(frame.left, leftRect_, leftMapA_, leftMapB_, cv::INTER_LINEAR);
  cv::remap(frame.right, rightRect_, rightMapA_, rightMapB_, cv::INTER_LINEAR);
  // Binary mask of the laser, then the paper's refinement: subtract an opened copy and OR it back
  // so that stripes of uneven thickness become one clean line.
  cv::threshold(leftRect_, mask_, 60, 255, cv::THRESH_BINARY);
  cv::morphologyEx(mask_, opened_, cv::MORPH_OPEN, cv::Mat());
  cv::subtract(mask_, opened_, filtered_);
  cv::bitwise_or(filtered_, opened_, filtered_);
  cv::HoughCircles(filtered_, circles_, cv::HOUGH_GRADIENT, 2.0, 400.0, 100.0, 30.0, 150, 400);
  if (circles_.empty()) return 0;
  const float cx = circles_[0][0];
  const float cy = circles_[0][1];
  const double focal = rectification_.focalPx();
  const double baseline = rectification_.baselineMm();
  for (int ray = 0; ray < rayCount_; ++ray) {
    const double angle = 2.0 * std::numbers::pi * ray / rayCount_;
    const float dx = static_cast<float>(std::sin(angle));
    const float dy = static_cast<float>(-std::cos(angle));
    int best = -1;
    int bestX = 0, bestY = 0;
    for (int t = 100; t < 420; ++t) {
      const int x = static_cast<int>(cx + static_cast<float>(t) * dx);
      const int y = static_cast<int>(cy + static_cast<float>(t) * dy);
      if (x < 0 || y < 0 || x >= leftRect_.cols || y >= leftRect_.rows) break;
      const int value = leftRect_.at<std::uint8_t>(y, x);
      if (value > best) {
        best = value;
        bestX = x;
        bestY = y;
      }
    }
    if (best < 60) continue;
    // Row search in the right image on the same side of the centre.
    const std::uint8_t* row = rightRect_.ptr<std::uint8_t>(bestY);
    int bestRight = -1;
    int bestRightX = 0;
    const int from = std::max(0, bestX - 200);
    const int to = std::min(rightRect_.cols - 1, bestX - 20);
    for (int x = from; x <= to; ++x) {
      if (row[x] > bestRight) {
        bestRight = row[x];
        bestRightX = x;
      }
    }
    const int disparity = bestX - bestRightX;
    if (bestRight < 60 || disparity <= 0) continue;
    const double z = focal * baseline / disparity;
    points_.emplace_back(static_cast<float>((bestX - rectification_.cxLeft()) * z / focal),
                         static_cast<float>((bestY - rectification_.cy()) * z / focal),
                         static_cast<float>(z));
  }
  return static_cast<int>(points_.size());
}

}  // namespace pipescan::bench
