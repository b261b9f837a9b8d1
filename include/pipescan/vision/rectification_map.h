#pragma once

#include <vector>

#include <Eigen/Core>

#include "pipescan/geometry/camera_model.h"
#include "pipescan/geometry/stereo_rectification.h"

namespace pipescan::vision {

/// Which camera of the stereo pair a map belongs to.
enum class StereoSide { Left, Right };

/// Raw (distorted) pixel -> rectified pixel for one camera of the stereo pair, by bilinear
/// interpolation in a table computed once with the exact model (undistortion by Newton, then the
/// rectifying rotation). The map is smooth, so a 2-px grid reproduces the exact mapping to about
/// 1e-3 px near the image centre and within 0.01 px everywhere (worst on the 300 mm rig: ~0.009 px
/// at the image corners, where the distortion bends fastest; tested against a bound derived from
/// the interpolation error) at a fraction of the cost. Points are mapped one by one, never whole
/// images.
/// Immutable after construction; thread-safe.
class RectificationMap {
 public:
  RectificationMap(const geometry::CameraModel& camera,
                   const geometry::StereoRectification& rectification, StereoSide side,
                   int gridStepPx = 2);

  /// Rectified pixel of raw pixel (xPx, yPx); false when it is outside the image, i.e. outside
  /// 0..width-1 x 0..height-1 (pixel centres at integers, as CameraModel::contains), or NaN.
  bool rectify(float xPx, float yPx, Eigen::Vector2d& rectified) const {
    // The image's bounds, not the table's: its last node lies up to one grid step beyond them.
    if (!(xPx >= 0.0f && yPx >= 0.0f && xPx <= lastColumnPx_ && yPx <= lastRowPx_)) return false;
    const float gx = xPx * inverseStep_;
    const float gy = yPx * inverseStep_;
    const int ix = static_cast<int>(gx);
    const int iy = static_cast<int>(gy);
    const float fx = gx - static_cast<float>(ix);
    const float fy = gy - static_cast<float>(iy);
    const std::size_t i00 = static_cast<std::size_t>(iy) * static_cast<std::size_t>(columns_) +
                            static_cast<std::size_t>(ix);
    const std::size_t i10 = i00 + static_cast<std::size_t>(columns_);
    const Eigen::Vector2f top = table_[i00] + fx * (table_[i00 + 1] - table_[i00]);
    const Eigen::Vector2f bottom = table_[i10] + fx * (table_[i10 + 1] - table_[i10]);
    const Eigen::Vector2f offset = top + fy * (bottom - top);
    rectified = {static_cast<double>(xPx) + static_cast<double>(offset.x()),
                 static_cast<double>(yPx) + static_cast<double>(offset.y())};
    return true;
  }

  /// The exact mapping (Newton undistortion), for tests and for points off the table.
  bool rectifyExact(const Eigen::Vector2d& pixel, Eigen::Vector2d& rectified) const;

 private:
  geometry::CameraModel camera_;
  geometry::StereoRectification rectification_;
  StereoSide side_;
  int step_;
  float inverseStep_;
  float lastColumnPx_;  // width - 1
  float lastRowPx_;     // height - 1
  int columns_;
  int rows_;
  std::vector<Eigen::Vector2f> table_;  // rectified - raw, per grid node
};

}  // namespace pipescan::vision
