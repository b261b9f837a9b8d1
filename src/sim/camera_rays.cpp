#include "camera_rays.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Geometry>

#include "pipescan/common/input_error.h"

namespace pipescan::sim::detail {

CameraRays buildCameraRays(const geometry::CameraModel& camera,
                           const geometry::RigidTransform& camFromRig,
                           const Eigen::Vector3d& laserNormal, const std::string& name) {
  if (camera.widthPx <= 0 || camera.heightPx <= 0 || !(camera.fx > 0.0) || !(camera.fy > 0.0)) {
    throw InputError("rig: " + name + " camera needs a positive size and focal length");
  }
  CameraRays rays;
  rays.width = camera.widthPx;
  rays.height = camera.heightPx;
  const std::size_t count =
      static_cast<std::size_t>(rays.width) * static_cast<std::size_t>(rays.height);
  rays.dx.resize(count);
  rays.dy.resize(count);
  rays.dz.resize(count);
  rays.beam.resize(count);
  rays.planeDot.resize(count);
  const Eigen::Matrix3d rigFromCam = camFromRig.rotation.transpose();
  rays.centreInRig = -(rigFromCam * camFromRig.translation);
  for (int v = 0; v < rays.height; ++v) {
    Eigen::Vector2d guess = camera.pixelToNormalized({0.0, v});
    for (int u = 0; u < rays.width; ++u) {
      const Eigen::Vector2d distorted = camera.pixelToNormalized({u, v});
      auto normalized = camera.undistort(distorted, u == 0 ? distorted : guess);
      if (!normalized) normalized = camera.undistort(distorted);
      if (!normalized) {
        throw InputError("rig: the " + name + " camera's lens model cannot be inverted at pixel (" +
                         std::to_string(u) + ", " + std::to_string(v) +
                         "): its distortion folds back inside the image");
      }
      guess = *normalized;
      const Eigen::Vector3d inCam =
          Eigen::Vector3d(normalized->x(), normalized->y(), 1.0).normalized();
      const Eigen::Vector3d inRig = rigFromCam * inCam;
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(rays.width) +
                            static_cast<std::size_t>(u);
      rays.dx[i] = static_cast<float>(inRig.x());
      rays.dy[i] = static_cast<float>(inRig.y());
      rays.dz[i] = static_cast<float>(inRig.z());
      const double c = inCam.z();
      rays.beam[i] = static_cast<float>(c * c * c * c);
      rays.planeDot[i] = static_cast<float>(laserNormal.dot(inRig));
    }
  }
  const int tile = CameraRays::kTilePx;
  rays.tilesAcross = (rays.width + tile - 1) / tile;
  rays.tilesDown = (rays.height + tile - 1) / tile;
  rays.tileAxis.resize(static_cast<std::size_t>(rays.tilesAcross * rays.tilesDown));
  rays.tileCos.resize(rays.tileAxis.size());
  for (int ty = 0; ty < rays.tilesDown; ++ty) {
    for (int tx = 0; tx < rays.tilesAcross; ++tx) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int v = ty * tile; v < std::min(rays.height, (ty + 1) * tile); ++v) {
        for (int u = tx * tile; u < std::min(rays.width, (tx + 1) * tile); ++u) {
          sum += rays.direction(static_cast<std::size_t>(v) * static_cast<std::size_t>(rays.width) +
                                static_cast<std::size_t>(u));
        }
      }
      const Eigen::Vector3d axis = sum.normalized();
      double widest = 1.0;
      for (int v = ty * tile; v < std::min(rays.height, (ty + 1) * tile); ++v) {
        for (int u = tx * tile; u < std::min(rays.width, (tx + 1) * tile); ++u) {
          widest =
              std::min(widest, axis.dot(rays.direction(static_cast<std::size_t>(v) *
                                                           static_cast<std::size_t>(rays.width) +
                                                       static_cast<std::size_t>(u))));
        }
      }
      const std::size_t t = static_cast<std::size_t>(ty * rays.tilesAcross + tx);
      rays.tileAxis[t] = axis.cast<float>();
      rays.tileCos[t] = static_cast<float>(widest) - 1e-4f;  // float rays: a little wider
    }
  }
  return rays;
}

double ringShadingScale(double radiusMm, double ringAheadMm) {
  const double t = std::hypot(radiusMm, ringAheadMm);
  const double cosIncidence = radiusMm / t;
  const double beam = std::pow(ringAheadMm / t, 4.0);
  return t * t / (cosIncidence * beam);
}

}  // namespace pipescan::sim::detail
