#pragma once

// The per-pixel rays of a simulated camera, back-projected once at start-up.

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pipescan/geometry/camera_model.h"
#include "pipescan/geometry/rigid_transform.h"

namespace pipescan::sim::detail {

/// Per-pixel rays of one camera: unit directions in the rig frame (float, for the vectorised
/// bulk pass), the illuminator beam weight and (IR cameras) the dot product with the laser-plane
/// normal. Row-major, width x height. Plain data; immutable after buildCameraRays().
struct CameraRays {
  int width = 0;
  int height = 0;
  Eigen::Vector3d centreInRig = Eigen::Vector3d::Zero();
  std::vector<float> dx, dy, dz;
  std::vector<float> beam;      ///< cos^4 of the angle off the optical axis
  std::vector<float> planeDot;  ///< laser normal . direction
  /// Tiles of kTilePx x kTilePx pixels, row-major: the unit mean direction of their rays (rig
  /// frame) and the cosine of the largest angle between it and any of them (ray culling).
  static constexpr int kTilePx = 16;
  int tilesAcross = 0;
  int tilesDown = 0;
  std::vector<Eigen::Vector3f> tileAxis;
  std::vector<float> tileCos;

  std::size_t pixelCount() const { return dx.size(); }
  Eigen::Vector3d direction(std::size_t i) const {
    return {static_cast<double>(dx[i]), static_cast<double>(dy[i]), static_cast<double>(dz[i])};
  }
};

/// Back-projects every pixel of `camera` (pose `camFromRig`) through its lens model. Throws
/// InputError naming the camera ("rig: the `name` camera ...") when it has no positive size and
/// focal length or its distortion cannot be inverted inside the image.
CameraRays buildCameraRays(const geometry::CameraModel& camera,
                           const geometry::RigidTransform& camFromRig,
                           const Eigen::Vector3d& laserNormal, const std::string& name);

/// Normalisation of the cameras' shading cos(incidence) x beam / t^2 so that it is 1 at the
/// nominal ring point beside the camera (clock 90): the ring lies `ringAheadMm` ahead of the
/// camera on a wall of `radiusMm`.
double ringShadingScale(double radiusMm, double ringAheadMm);

}  // namespace pipescan::sim::detail
