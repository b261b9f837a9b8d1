#pragma once

// The colour camera's sensor model: the head-lamp-lit textured wall with defect tints, blur,
// noise and the camera's tone curve. It does not see the laser (850 nm is filtered).

#include <cstddef>
#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "bulk_wall_caster.h"
#include "camera_rays.h"
#include "debris.h"
#include "glare_patches.h"
#include "pipescan/geometry/rigid_transform.h"
#include "pipescan/sim/scenario_params.h"
#include "sensor_noise.h"
#include "wall_scene.h"

namespace pipescan::sim::detail {

/// Renders the colour camera of `rays` (kept by reference, like the scene and the noise, which
/// must outlive it): per pixel lamp x colour x (beam x cos(incidence) / t^2 x `shadingScale` +
/// a dim fill), the colour from the wall texture, tinted over defects (pits rust, protrusions a
/// deposit colour, joints a dark seam); water a fixed colour; then the PSF, read and shot noise
/// and the response 255 (1 - exp(-x / 180)). Bound to one thread; render() allocates nothing.
class ColourCameraRenderer {
 public:
  /// `glare` (shared, may be null) adds the head-lamp's glare on wet patches; `debris` (shared,
  /// may be null) the stones on the invert, of colour `debrisBgr` (0-255).
  ColourCameraRenderer(const CameraRays& rays, const WallScene& scene, const SensorNoise& noise,
                       const ImagingParams& imaging, double shadingScale, std::uint64_t seed,
                       const GlarePatches* glare = nullptr, const Debris* debris = nullptr,
                       const Eigen::Vector3d& debrisBgr = Eigen::Vector3d::Zero());

  /// Renders frame `frame`, the rig at `pipeFromRig`, into `image` (CV_8UC3 BGR of the
  /// camera's size).
  void render(std::int64_t frame, const geometry::RigidTransform& pipeFromRig, cv::Mat& image);

 private:
  void castReferenceWall(const Eigen::Vector3d& origin,
                         const geometry::RigidTransform& pipeFromRig);
  void castNearDefects(const Eigen::Vector3d& origin, const Eigen::Matrix3d& rotation);
  // Row v against the stones its tiles may see; records the nearest hit's distance in t_.
  void castDebrisRow(const Eigen::Vector3d& origin, const Eigen::Matrix3d& rotation, int v);
  void expose(std::uint64_t noiseKey, cv::Mat& image) const;
  float* plane(int channel) { return colour_.data() + static_cast<std::size_t>(channel) * pixels_; }
  const float* plane(int channel) const {
    return colour_.data() + static_cast<std::size_t>(channel) * pixels_;
  }

  const CameraRays& rays_;
  WallScene scene_;
  const SensorNoise& noise_;
  ImagingParams imaging_;
  double shadingScale_;
  std::uint64_t seed_;
  const GlarePatches* glare_;
  const Debris* debris_;
  float debrisBgr_[3];
  Debris::TileLists tiles_;
  std::vector<float> t_;  // per pixel (debris only): the bulk hit's distance
  std::vector<std::uint8_t> onDebris_;
  std::size_t pixels_;
  std::vector<std::uint8_t> tone_;  // response: linear DN (0.5 DN steps) -> 8 bit
  std::vector<float> kernel_;
  std::vector<float> colour_;  // B, G, R planes, linear DN
  std::vector<float> scratch_;
  std::vector<std::uint32_t> exactPixels_;  // reserved for the whole image
  BulkRow bulk_;
};

}  // namespace pipescan::sim::detail
