#include "pipescan/vision/rectification_map.h"

#include <cmath>

namespace pipescan::vision {

RectificationMap::RectificationMap(const geometry::CameraModel& camera,
                                   const geometry::StereoRectification& rectification,
                                   StereoSide side, int gridStepPx)
    : camera_(camera),
      rectification_(rectification),
      side_(side),
      step_(gridStepPx < 1 ? 1 : gridStepPx),
      inverseStep_(1.0f / static_cast<float>(step_)),
      lastColumnPx_(static_cast<float>(camera.widthPx - 1)),
      lastRowPx_(static_cast<float>(camera.heightPx - 1)),
      // One node beyond the last pixel on each axis so every pixel has four neighbours.
      columns_((camera.widthPx - 1) / step_ + 2),
      rows_((camera.heightPx - 1) / step_ + 2),
      table_(static_cast<std::size_t>(columns_) * static_cast<std::size_t>(rows_)) {
  for (int row = 0; row < rows_; ++row) {
    for (int column = 0; column < columns_; ++column) {
      const Eigen::Vector2d pixel(column * step_, row * step_);
      Eigen::Vector2d rectified;
      Eigen::Vector2f offset(0.0f, 0.0f);
      if (rectifyExact(pixel, rectified)) offset = (rectified - pixel).cast<float>();
      table_[static_cast<std::size_t>(row) * static_cast<std::size_t>(columns_) +
             static_cast<std::size_t>(column)] = offset;
    }
  }
}

bool RectificationMap::rectifyExact(const Eigen::Vector2d& pixel,
                                    Eigen::Vector2d& rectified) const {
  const auto normalized = camera_.unproject(pixel);
  if (!normalized) return false;
  rectified = side_ == StereoSide::Left ? rectification_.rectifyLeft(*normalized)
                                        : rectification_.rectifyRight(*normalized);
  return std::isfinite(rectified.x()) && std::isfinite(rectified.y());
}

}  // namespace pipescan::vision
