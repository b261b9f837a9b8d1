#pragma once

#include <vector>

#include "pipescan/geometry/plane.h"
#include "pipescan/profile/stereo_frame.h"

namespace pipescan::profile {

/// A frame's stereo depths are trusted point by point only while, across the frame, they agree
/// with the laser plane's depths as well as their predicted sigmas say. A Gaussian's median |z|
/// is 0.67; above this the stereo of the whole frame errs several times its own sigma.
inline constexpr double kMaxStereoMedianAbsZ = 2.5;

/// How well one frame's stereo depths agree with the laser plane's along the same left rays.
struct StereoAgreement {
  int rays = 0;             ///< Rays with both a stereo depth and a plane depth.
  double medianAbsZ = 0.0;  ///< Median of |stereo - plane| / combined sigma over those rays.
  bool consistent = true;   ///< medianAbsZ <= the limit (or too few rays to tell).
};

/// Measures the agreement. A frame whose two cameras did not expose at the same instant while
/// the rig shook (or one whose right image shows another ring) disagrees coherently, by many
/// sigmas on every ray; then the laser plane, rigid with the left camera, measures each ray alone
/// and the stereo is not fused. `planeOffsetSigmaMm`: the plane's own 1-sigma along its normal.
/// `scratch` is reused (reserve rays.size() once: no allocation then).
StereoAgreement measureStereoAgreement(const StereoFrame& frame, const geometry::Plane& plane,
                                       double planeOffsetSigmaMm, std::vector<float>& scratch,
                                       double maxMedianAbsZ = kMaxStereoMedianAbsZ);

}  // namespace pipescan::profile
