#pragma once

#include <cstddef>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "pipescan/geometry/camera_model.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/profile/ring_scan.h"

namespace pipescan::profile {

/// Colours the points of a ring from the colour image of the same frame set (RGB-D mapping);
/// the scan core's last step (FusionStage::fuse), so every caller gets the same colours.
/// Each valid point is moved into the colour camera's frame (rig.rgbFromLeft), projected with
/// the colour camera's full model (intrinsics and Brown-Conrady distortion,
/// geometry::CameraModel::project) and sampled bilinearly. Points behind the camera, outside the
/// image, or outside the region where the lens model is invertible (where the distortion
/// polynomial folds back, a far off-axis point could otherwise land inside the image) get
/// hasColour = false and colour (0, 0, 0).
/// Real-time: colour() neither allocates nor throws. Immutable after construction;
/// colour() is const and thread-safe for distinct rings.
class RingColourizer {
 public:
  /// Precomputes the pose and the lens model's valid field of view from `rig`.
  explicit RingColourizer(const geometry::Rig& rig);

  /// Colours every valid point of `ring` from `bgr`, the CV_8UC3 BGR image of the same frame
  /// set, of the rig's colour image size. Returns the number of points coloured. An empty image,
  /// or one of another size or type, colours nothing (all points get hasColour = false).
  std::size_t colour(RingScan& ring, const cv::Mat& bgr) const;
  /// The same from a colour image exposed while the rig stood `rigShiftMm` (rig frame at the
  /// ring's time) from where it measured the ring: each point is moved by -rigShiftMm into
  /// the rig frame of the colour exposure before it is projected (the rig's rotation in
  /// between is neglected).
  std::size_t colour(RingScan& ring, const cv::Mat& bgr, const Eigen::Vector3d& rigShiftMm) const;
  /// True when `bgr` can colour rings: CV_8UC3 of the rig's colour image size.
  bool accepts(const cv::Mat& bgr) const;

  /// Raw pixel of a rig-frame point in the colour image, or false when the point is behind the
  /// camera or outside the lens model's valid field. Does not check the image bounds.
  bool projectToColourImage(const Eigen::Vector3d& pointInRig, Eigen::Vector2d& pixel) const;

 private:
  geometry::CameraModel camera_;
  geometry::RigidTransform rgbFromLeft_;
  double maxNormalizedRadiusSq_ = 0.0;  // squared undistorted radius where the model is valid
};

/// Convenience for one-off use: builds a RingColourizer from `rig` and colours `ring` (this
/// precomputation runs on every call; keep a RingColourizer in real-time code).
std::size_t colourRing(RingScan& ring, const cv::Mat& bgr, const geometry::Rig& rig);

}  // namespace pipescan::profile
