#pragma once

#include <optional>

#include "pipescan/common/frame_set.h"
#include "pipescan/geometry/plane.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/geometry/stereo_rectification.h"
#include "pipescan/profile/scan_core_options.h"
#include "pipescan/profile/stereo_frame.h"
#include "pipescan/vision/image_ring_tracker.h"
#include "pipescan/vision/rectification_map.h"
#include "pipescan/vision/row_stereo_matcher.h"

namespace pipescan::profile {

/// The scan core's first half: the laser stripe along rays in both raw IR images (tracked from
/// frame to frame), per-point rectification, and the row stereo match and triangulation of
/// every left ray against the right ring's polyline. Per frame: begin() once, then
/// triangulate() over ray ranges that together cover [0, rayCount) — disjoint ranges may run
/// on different threads at once — and the StereoFrame is complete.
///
/// The laser plane only predicts the disparity that picks the right one of a row's two
/// crossings; the caller passes it in (the fusion stage estimates it, possibly on another
/// thread, so the caller decides which frame's estimate is used: ScanCore uses the one from two
/// frames back, so that this stage and fusion can overlap and still give the same result).
/// Everything is allocated at construction. Bound to one thread except triangulate().
class StereoStage {
 public:
  StereoStage(const geometry::Rig& rig, const ScanCoreOptions& options);

  /// Extraction and rectification of `frame`; fills out's header and sizes out.rays. Returns
  /// false when the left image has no ring (then triangulate() leaves every ray empty).
  /// The same as startFrame(), trackLeft() and trackRight() in a row.
  bool begin(const FrameSet& frame, const std::optional<geometry::Plane>& predictionPlane,
             StereoFrame& out);
  /// begin() in parts, so the two images can be tracked on two threads at once: startFrame()
  /// first, then trackLeft() and trackRight() (which touch disjoint state, and disjoint
  /// fields of `out`), both finished before triangulate().
  void startFrame(const FrameSet& frame, const std::optional<geometry::Plane>& predictionPlane,
                  StereoFrame& out);
  bool trackLeft(const FrameSet& frame, StereoFrame& out);
  bool trackRight(const FrameSet& frame, StereoFrame& out);
  /// Stereo depth for rays [begin, end) of the frame last begun.
  void triangulate(int begin, int end, StereoFrame& out) const;

  int rayCount() const { return rayCount_; }
  const geometry::StereoRectification& rectification() const { return rectification_; }
  const vision::ImageRingTracker& leftTracker() const { return leftTracker_; }
  const vision::ImageRingTracker& rightTracker() const { return rightTracker_; }

 private:
  int rayCount_;
  double maxStereoSigmaMm_;
  geometry::StereoRectification rectification_;
  vision::RectificationMap leftMap_;
  vision::RectificationMap rightMap_;
  vision::ImageRingTracker leftTracker_;
  vision::ImageRingTracker rightTracker_;
  vision::RowStereoMatcher matcher_;
  vision::RectifiedRing leftRect_;
  vision::RectifiedRing rightRect_;
  std::optional<geometry::Plane> predictionPlane_;
};

}  // namespace pipescan::profile
