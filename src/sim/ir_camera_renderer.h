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
#include "debris.h"
#include "glare_patches.h"
#include "laser_sheet.h"
#include "laser_speckle.h"
#include "mirror_sheet.h"
#include "pipescan/geometry/rigid_transform.h"
#include "pipescan/sim/scenario_params.h"
#include "sensor_bloom.h"
#include "sensor_noise.h"
#include "wall_scene.h"

namespace pipescan::sim::detail {

/// One IR camera's exposure: which camera, when, and where the rig is then. Plain value type.
struct IrExposure {
  NoiseStream stream = kLeftNoise;
  std::int64_t frame = 0;
  geometry::RigidTransform pipeFromRig;
  bool laserOn = true;
  double ringAxialMm = 0.0;  ///< Where the ring lies on the wall (the speckle's clock).
};

/// The sensor effects beyond version 1 (each inactive by default). Plain aggregate.
struct IrEffects {
  const LaserSpeckle* speckle = nullptr;  ///< Shared, must outlive the renderer; may be null.
  const GlarePatches* glare = nullptr;    ///< Shared, must outlive the renderer; may be null.
  const Debris* debris = nullptr;         ///< Shared, must outlive the renderer; may be null.
  BloomParams bloom;
  ReflectionParams reflection;  ///< The mirror ring (built per exposure by the renderer).
};

/// Renders one IR image of the rig's cameras per call, in passes over preallocated buffers:
/// 1. every pixel against the reference wall and the water (BulkWallCaster, float): radiance =
///    black level + ambient x IR albedo x beam x cos(incidence) / t^2 x `shadingScale`;
/// 2. the pixels whose ray may meet a defect, exactly (WallRayCaster, double);
/// 3. the laser sheet and its ghost (LaserSheet) where the hit lies near them, integrated over
///    the pixel analytically, or by S x S sub-rays with imaging.supersample > 1;
///    times the laser speckle (LaserSpeckle) where it is on;
/// 4. the Gaussian PSF, blooming (SensorBloom) where on, then read and shot noise (SensorNoise)
///    and rounding to 8 bits.
/// The scene, laser and noise are shared references that must outlive it. Bound to one thread
/// (render() writes the buffers); render() allocates nothing once reserveFor() saw the camera.
class IrCameraRenderer {
 public:
  IrCameraRenderer(const WallScene& scene, const LaserSheet& laser, const SensorNoise& noise,
                   const ImagingParams& imaging, double shadingScale, std::uint64_t seed,
                   const IrEffects& effects = {});

  /// Sizes the buffers for `rays`' camera.
  void reserveFor(const CameraRays& rays);

  /// Renders the camera of `rays` in `exposure` into `image` (CV_8UC1 of the camera's size).
  void render(const CameraRays& rays, const IrExposure& exposure, cv::Mat& image);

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
  // Row v against the stones its tiles may see (after the bulk pass of the row).
  void castDebrisRow(const View& view, int v);
  // The stones the sheet may graze, and the emitter, for the laser's shadows in this exposure.
  void prepareShadows(const View& view);
  bool shadowed(const View& view, std::size_t i) const;
  void addLaser(const View& view, const IrExposure& exposure);
  // Pixel (u, v) = i integrated analytically: the footprint across the sheet from the plane
  // distances of its neighbours.
  double analyticStripe(const View& view, int u, int v, std::size_t i) const;
  // The rms footprint (mm) of pixel (u, v) = i across the sheet, from its neighbours' plane
  // distances.
  double footprintMm(int u, int v, std::size_t i, int width, int height) const;
  // The mirror ring's light at pixel i (MirrorSheet), 0 where it passes nowhere near.
  double mirrorLight(const View& view, int u, int v, std::size_t i) const;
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
  const LaserSpeckle* speckle_;
  const GlarePatches* glare_;
  SensorBloom bloom_;
  MirrorSheet mirror_;
  const Debris* debris_;
  Debris::TileLists tiles_;
  std::vector<std::uint16_t> debrisId_;     // per pixel (debris only): stone index + 1, or 0
  std::vector<std::uint16_t> sheetStones_;  // stones within reach of the sheet
  Eigen::Vector3d emitterPipe_ = Eigen::Vector3d::Zero();
  std::vector<float> kernel_;
  std::vector<float> radiance_;  // per pixel, DN
  std::vector<float> scratch_;
  std::vector<float> t_;                    // per pixel: distance along the ray, mm
  std::vector<float> planeDistance_;        // per pixel: signed distance of the hit to the sheet
  std::vector<std::uint8_t> surface_;       // per pixel: kWall, kWater or kDebris
  std::vector<std::uint32_t> exactPixels_;  // reserved for the whole image
  BulkRow bulk_;
};

}  // namespace pipescan::sim::detail
