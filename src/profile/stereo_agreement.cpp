#include "pipescan/profile/stereo_agreement.h"

#include <algorithm>
#include <cmath>

namespace pipescan::profile {

namespace {

// Fewer rays than this cannot tell a coherent error from a few bad matches.
constexpr int kMinRays = 50;

}  // namespace

StereoAgreement measureStereoAgreement(const StereoFrame& frame, const geometry::Plane& plane,
                                       double planeOffsetSigmaMm, std::vector<float>& scratch,
                                       double maxMedianAbsZ) {
  scratch.clear();
  for (const RayDepth& depth : frame.rays) {
    if (!depth.hasRay || !depth.hasStereo) continue;
    const Eigen::Vector3d direction = depth.direction.cast<double>();
    const std::optional<double> planeRange = plane.intersectRay(Eigen::Vector3d::Zero(), direction);
    if (!planeRange) continue;
    const double planeSigma =
        planeOffsetSigmaMm / std::max(std::abs(plane.normal.dot(direction)), 1e-3);
    const double stereoSigma = static_cast<double>(depth.stereoRangeSigma);
    const double sigma = std::sqrt(stereoSigma * stereoSigma + planeSigma * planeSigma);
    if (!(sigma > 0.0)) continue;
    scratch.push_back(
        static_cast<float>(std::abs(static_cast<double>(depth.stereoRange) - *planeRange) / sigma));
  }
  StereoAgreement agreement;
  agreement.rays = static_cast<int>(scratch.size());
  if (agreement.rays < kMinRays) return agreement;
  const auto middle = scratch.begin() + static_cast<long>(scratch.size() / 2);
  std::nth_element(scratch.begin(), middle, scratch.end());
  agreement.medianAbsZ = static_cast<double>(*middle);
  agreement.consistent = agreement.medianAbsZ <= maxMedianAbsZ;
  return agreement;
}

}  // namespace pipescan::profile
