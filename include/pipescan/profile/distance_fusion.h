#pragma once

#include <cstdint>

#include "pipescan/common/frame_set.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/profile/odometry.h"
#include "pipescan/profile/ring_scan.h"
#include "pipescan/profile/slip_detector.h"
#include "pipescan/profile/visual_odometry.h"

namespace pipescan::profile {

/// Options of the distance along the pipe: the visual odometry and the slip detection.
struct DistanceFusionOptions {
  bool enabled = true;  ///< false: the encoder alone (the visual odometry never runs).
  VisualOdometryOptions visual;
  SlipDetectorOptions slip;
};

/// The distance along the pipe, encoder fused with the colour camera's visual odometry, the
/// step after the scan core: both `pipescan process` and the daemon call update() on each ring
/// right after ScanCore::process / FusionStage::fuse, in capture order, so both give the same
/// distances. On a frame set with a fresh colour image it tracks the wall (VisualOdometry, the
/// wall's cylinder from the newest valid ring), interpolates the encoder to the colour exposure
/// and feeds the SlipDetector; every ring then gets the fused distance (RingScan::distanceMm),
/// the encoder's own (encoderDistanceMm) and whether the wheels slip there. Bound to one thread;
/// allocates at construction only (but for OpenCV's Lucas-Kanade scratch).
class DistanceFusion {
 public:
  DistanceFusion(const geometry::Rig& rig, const DistanceFusionOptions& options);

  /// Rewrites `ring`'s distance from `frame` (the frame set the scan core measured it from).
  void update(const FrameSet& frame, RingScan& ring);
  /// End of run: an open slip stretch is reported (open) in slipStretches().
  void finish() { slip_.finish(); }

  const std::vector<WheelSlip>& slipStretches() const { return slip_.stretches(); }
  const SlipDetector& slipDetector() const { return slip_; }
  const VisualMotion& lastMotion() const { return visual_.lastMotion(); }
  int visualSteps() const { return visualSteps_; }          ///< Colour pairs with a motion.
  int invalidVisualSteps() const { return invalidSteps_; }  ///< Colour pairs without one.

 private:
  DistanceFusionOptions options_;
  Odometry encoder_;
  VisualOdometry visual_;
  SlipDetector slip_;
  WallCylinder wall_;  // from the newest valid ring
  bool havePreviousFrame_ = false;
  std::int64_t previousNs_ = 0;
  double previousEncoderMm_ = 0.0;
  std::int64_t lastColourNs_ = 0;  // exposure of the newest colour image fed to the odometry
  bool haveColour_ = false;
  int visualSteps_ = 0;
  int invalidSteps_ = 0;
};

}  // namespace pipescan::profile
