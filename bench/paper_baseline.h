#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "pipescan/common/frame_set.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/geometry/stereo_rectification.h"

namespace pipescan::bench {

/// The reference paper's pipeline, rebuilt with OpenCV for comparison (bench only): full-image
/// undistort/rectify remap of both IR images, threshold, morphological filter (subtract and
/// bitwise-or), HoughCircles for the centre, ray casting for the brightest pixel per ray, then a
/// search along the same row of the rectified right image and triangulation by Z = f T / d.
/// Integer-pixel accuracy, as the paper's description gives no sub-pixel step. Bound to one
/// thread.
class PaperBaseline {
 public:
  PaperBaseline(const geometry::Rig& rig, int rayCount);
  /// Measures one frame set; returns the number of 3D points produced.
  int process(const FrameSet& frame);
  const std::vector<cv::Point3f>& points() const { return points_; }

 private:
  geometry::StereoRectification rectification_;
  int rayCount_;
  cv::Mat leftMapA_, leftMapB_, rightMapA_, rightMapB_;
  cv::Mat leftRect_, rightRect_, mask_, opened_, filtered_;
  std::vector<cv::Vec3f> circles_;
  std::vector<cv::Point3f> points_;
};

}  // namespace pipescan::bench
