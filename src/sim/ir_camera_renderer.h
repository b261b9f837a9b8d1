#pragma once

// The IR cameras' sensor model: the ambient-lit wall, the laser stripe, optical blur, noise and
// 8-bit quantisation.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "bulk_wall_caster.h"
#include "camera_rays.h"
#include "laser_sheet.h"
#include "pipescan/geometry/rigid_transform.h"
#include "pipescan/sim/scenario_params.h"
#include "sensor_noise.h"
#include "wall_scene.h"

namespace pipescan::sim::detail {

/// Renders one IR image of the rig's cameras per call, in passes over preallocated buffers:
/// 1. every pixel against the reference wall and the water (BulkWallCaster, float): radiance =
///    black level + ambient x IR albedo x beam x cos(incidence) / t^2 x `shadingScale`;
/// 2. the pixels whose ray may meet a defect, exactly (WallRayCaster, double);
/// 3. the laser sheet and its ghost (LaserSheet) where the hit lies near them, integrated over
///    the pixel analytically, or by S x S sub-rays with imaging.supersample > 1;
/// 4. the Gaussian PSF, then read and shot noise (SensorNoise) and rounding to 8 bits.
/// The scene, laser and noise are shared references that must outlive it. Bound to one thread
/// (render() writes the buffers); render() allocates nothing once reserveFor() saw the camera.
class IrCameraRenderer {
 public:
  IrCameraRenderer(const WallScene& scene, const LaserSheet& laser, const SensorNoise& noise,
                   const ImagingParams& imaging, double shadingScale, std::uint64_t seed);

  /// Sizes the buffers for `rays`' camera.
  void reserveFor(const CameraRays& rays);

  /// Renders the camera of `rays` (noise stream `stream`) in frame `frame`, the rig at
  /// `pipeFromRig`, the laser on or off, into `image` (CV_8UC1 of the camera's size).
  void render(const CameraRays& rays, NoiseStream stream, std::int64_t frame,
              const geometry::RigidTransform& pipeFromRig, bool laserOn, cv::Mat& image);

 private:
  // One camera in one frame.
  struct View {
    const CameraRays& rays;
    geometry::RigidTransform rigFromPipe;
    Eigen::Vector3d origin;  // camera centre, pipe frame
    const Eigen::Matrix3d& rotation;
  };

  void castReferenceWall(const View& view, const geometry::RigidTransform& pipeFromRig);
  void castNearDefects(const View& view);
  void addLaser(const View& view);
  // Pixel (u, v) = i integrated analytically: the footprint across the sheet from the plane
  // distances of its neighbours.
  double analyticStripe(const View& view, int u, int v, std::size_t i) const;
  // Pixel (u, v) = i as the mean of S x S sub-rays interpolated from the neighbouring rays.
  double supersampledStripe(const View& view, int u, int v, std::size_t i) const;
  // Change of the plane distance across pixel i towards its neighbours `minus` and `plus` on the
  // same surface: central differences, one-sided at borders and surface changes.
  double planeSlope(std::size_t i, std::size_t minus, bool hasMinus, std::size_t plus,
                    bool hasPlus) const;
  void expose(const CameraRays& rays, std::uint64_t noiseKey, cv::Mat& image) const;

  WallScene scene_;
  const LaserSheet& laser_;
  const SensorNoise& noise_;
  ImagingParams imaging_;
  double shadingScale_;
  std::uint64_t seed_;
  std::vector<float> kernel_;
  std::vector<float> radiance_;  // per pixel, DN
  std::vector<float> scratch_;
  std::vector<float> t_;                    // per pixel: distance along the ray, mm
  std::vector<float> planeDistance_;        // per pixel: signed distance of the hit to the sheet
  std::vector<std::uint8_t> surface_;       // per pixel: kWall or kWater
  std::vector<std::uint32_t> exactPixels_;  // reserved for the whole image
  BulkRow bulk_;
};

}  // namespace pipescan::sim::detail
