#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "pipescan/profile/ring_scan.h"

namespace pipescan::profile {

/// The depth found along one left-image ray by the stereo stage.
struct RayDepth {
  Eigen::Vector3f direction = Eigen::Vector3f::Zero();  ///< Unit left-camera ray.
  float stereoRange = 0.0f;                             ///< Distance along the ray from stereo, mm.
  float stereoRangeSigma = 0.0f;                        ///< Its 1-sigma, mm.
  float pixelSigma = 0.0f;  ///< Across-stripe pixel error of the left stripe centre.
  float contrastDn = 0.0f;  ///< The left stripe's contrast (for the point's quality).
  bool hasRay = false;      ///< The left image has the stripe on this ray.
  bool hasStereo = false;   ///< ... and a well-conditioned stereo depth.
  WallReason missing = WallReason::Measured;  ///< Why not hasRay (vision's reason).
};

/// What the stereo stage hands the fusion stage for one frame set: everything fusion needs, so
/// that the two stages can work on different frames on different threads. Sized once (one slot
/// per ray) and reused; plain value type.
struct StereoFrame {
  std::int64_t frameIndex = 0;
  std::int64_t timestampNs = 0;
  std::int64_t rgbTimestampNs = 0;  ///< The set's colour image's exposure (FrameSet), 0: none.
  std::int64_t encoderCounts = 0;
  bool leftFound = false;   ///< The left image has a ring (otherwise the ring is invalid).
  bool rightFound = false;  ///< The right image has a ring (otherwise no stereo depth).
  int leftHits = 0;         ///< Left rays with a rectified stripe point.
  int rightHits = 0;
  std::vector<RayDepth> rays;  ///< One per left ray, ray i at image clock 360 i / rays.size().
};

}  // namespace pipescan::profile
