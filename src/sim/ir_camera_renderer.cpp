#include "ir_camera_renderer.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "gaussian_blur.h"
#include "wall_hit.h"

namespace pipescan::sim::detail {

namespace {

constexpr double kWaterAmbientAlbedo = 0.3;

}  // namespace

IrCameraRenderer::IrCameraRenderer(const WallScene& scene, const LaserSheet& laser,
                                   const SensorNoise& noise, const ImagingParams& imaging,
                                   double shadingScale, std::uint64_t seed)
    : scene_(scene),
      laser_(laser),
      noise_(noise),
      imaging_(imaging),
      shadingScale_(shadingScale),
      seed_(seed) {
  gaussianKernel(imaging.blurSigmaPx, kernel_);
}

void IrCameraRenderer::reserveFor(const CameraRays& rays) {
  const std::size_t pixels = rays.pixelCount();
  if (radiance_.size() < pixels) {
    radiance_.resize(pixels);
    scratch_.resize(pixels);
    t_.resize(pixels);
    planeDistance_.resize(pixels);
    surface_.resize(pixels);
  }
  exactPixels_.reserve(pixels);
  if (bulk_.t.size() < static_cast<std::size_t>(rays.width)) {
    bulk_.resize(static_cast<std::size_t>(rays.width));
  }
}

void IrCameraRenderer::render(const CameraRays& rays, NoiseStream stream, std::int64_t frame,
                              const geometry::RigidTransform& pipeFromRig, bool laserOn,
                              cv::Mat& image) {
  reserveFor(rays);
  const View view{rays, pipeFromRig.inverse(), pipeFromRig * rays.centreInRig,
                  pipeFromRig.rotation};
  castReferenceWall(view, pipeFromRig);
  castNearDefects(view);
  if (laserOn) addLaser(view);
  blurPlane(radiance_.data(), scratch_.data(), rays.width, rays.height, rays.width, kernel_);
  expose(rays, SensorNoise::frameKey(seed_, stream, frame), image);
}

void IrCameraRenderer::castReferenceWall(const View& view,
                                         const geometry::RigidTransform& pipeFromRig) {
  const CameraRays& r = view.rays;
  const BulkGeometry g = scene_.bulk.geometry(r.centreInRig, pipeFromRig);
  const DefectScreen screen = scene_.bulk.defectScreen(view.origin);
  const float planeAtCentre = static_cast<float>(laser_.plane().signedDistance(r.centreInRig));
  const float black = static_cast<float>(imaging_.blackLevelDn);
  const float ambientScale = static_cast<float>(imaging_.ambientDn * shadingScale_);
  const float waterAlbedo = static_cast<float>(kWaterAmbientAlbedo);
  exactPixels_.clear();
  for (int v = 0; v < r.height; ++v) {
    const std::size_t first = static_cast<std::size_t>(v) * static_cast<std::size_t>(r.width);
    scene_.bulk.intersectRow(g, r, first, r.width, bulk_);
    for (int u = 0; u < r.width; ++u) {
      const std::size_t i = first + static_cast<std::size_t>(u);
      const std::size_t k = static_cast<std::size_t>(u);
      const float t = bulk_.t[k];
      const float z = bulk_.z[k];
      float albedo = waterAlbedo;
      if (bulk_.surface[k] == kWall) {
        albedo = scene_.texture.irAlbedo(bulk_.turns[k], z);
        if (screen.mayMeetDefect(z, bulk_.turns[k], bulk_.cosIncidence[k])) {
          exactPixels_.push_back(static_cast<std::uint32_t>(i));
        }
      }
      surface_[i] = static_cast<std::uint8_t>(bulk_.surface[k]);
      radiance_[i] = black + ambientScale * albedo * r.beam[i] * bulk_.cosIncidence[k] / (t * t);
      t_[i] = t;
      planeDistance_[i] = planeAtCentre + t * r.planeDot[i];
    }
  }
}

void IrCameraRenderer::castNearDefects(const View& view) {
  const CameraRays& r = view.rays;
  for (const std::uint32_t i : exactPixels_) {
    const Eigen::Vector3d dir = view.rotation * r.direction(i);
    const std::optional<Hit> hit = scene_.caster.castNearDefect(view.origin, dir);
    if (!hit) continue;  // no defect there, or water: the bulk pass had it right
    const double turns = clockTurns(hit->clockRad);
    const double albedo = static_cast<double>(
        scene_.texture.irAlbedo(static_cast<float>(turns), static_cast<float>(hit->pointPipe.z())));
    const double cosIncidence = std::max(0.0, -hit->normalPipe.dot(dir));
    radiance_[i] =
        static_cast<float>(imaging_.blackLevelDn + imaging_.ambientDn * shadingScale_ * albedo *
                                                       static_cast<double>(r.beam[i]) *
                                                       cosIncidence / (hit->t * hit->t));
    t_[i] = static_cast<float>(hit->t);
    planeDistance_[i] = static_cast<float>(laser_.plane().signedDistance(r.centreInRig) +
                                           hit->t * static_cast<double>(r.planeDot[i]));
  }
}

void IrCameraRenderer::addLaser(const View& view) {
  const CameraRays& r = view.rays;
  for (int v = 0; v < r.height; ++v) {
    for (int u = 0; u < r.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(r.width) +
                            static_cast<std::size_t>(u);
      if (!laser_.mayLight(planeDistance_[i])) continue;
      if (imaging_.supersample == 1) {
        radiance_[i] += static_cast<float>(analyticStripe(view, u, v, i));
      } else {
        radiance_[i] += static_cast<float>(supersampledStripe(view, u, v, i));
      }
    }
  }
}

double IrCameraRenderer::planeSlope(std::size_t i, std::size_t minus, bool hasMinus,
                                    std::size_t plus, bool hasPlus) const {
  const float distance = planeDistance_[i];
  hasMinus = hasMinus && surface_[minus] == surface_[i];
  hasPlus = hasPlus && surface_[plus] == surface_[i];
  if (hasMinus && hasPlus)
    return 0.5 *
           (static_cast<double>(planeDistance_[plus]) - static_cast<double>(planeDistance_[minus]));
  if (hasPlus) return static_cast<double>(planeDistance_[plus] - distance);
  if (hasMinus) return static_cast<double>(distance - planeDistance_[minus]);
  return 0.0;
}

double IrCameraRenderer::analyticStripe(const View& view, int u, int v, std::size_t i) const {
  const CameraRays& r = view.rays;
  const int width = r.width;
  const int height = r.height;
  const double du =
      planeSlope(i, i - (u > 0 ? 1 : 0), u > 0, i + (u + 1 < width ? 1 : 0), u + 1 < width);
  const double dv =
      planeSlope(i, i - (v > 0 ? static_cast<std::size_t>(width) : 0), v > 0,
                 i + (v + 1 < height ? static_cast<std::size_t>(width) : 0), v + 1 < height);
  const Eigen::Vector3d dir = view.rotation * r.direction(i);
  Hit hit;
  hit.t = static_cast<double>(t_[i]);
  hit.pointPipe = view.origin + hit.t * dir;
  if (surface_[i] == kWater) {
    hit.surface = Surface::Water;
    hit.normalPipe = -Eigen::Vector3d::UnitY();
  } else {
    hit.surface = Surface::Wall;
    scene_.caster.finishWallHit(hit);
  }
  return laser_.radiance(hit, view.rigFromPipe, std::sqrt((du * du + dv * dv) / 12.0));
}

double IrCameraRenderer::supersampledStripe(const View& view, int u, int v, std::size_t i) const {
  const CameraRays& r = view.rays;
  const int width = r.width;
  const int height = r.height;
  const int samples = imaging_.supersample;
  double sum = 0.0;
  for (int sy = 0; sy < samples; ++sy) {
    const double ov = (sy + 0.5) / samples - 0.5;
    for (int sx = 0; sx < samples; ++sx) {
      const double ou = (sx + 0.5) / samples - 0.5;
      const int nu = std::clamp(u + (ou >= 0.0 ? 1 : -1), 0, width - 1);
      const int nv = std::clamp(v + (ov >= 0.0 ? 1 : -1), 0, height - 1);
      const double wu = nu == u ? 0.0 : std::abs(ou);
      const double wv = nv == v ? 0.0 : std::abs(ov);
      const std::size_t w = static_cast<std::size_t>(width);
      const std::size_t iu = static_cast<std::size_t>(v) * w + static_cast<std::size_t>(nu);
      const std::size_t iv = static_cast<std::size_t>(nv) * w + static_cast<std::size_t>(u);
      const std::size_t iuv = static_cast<std::size_t>(nv) * w + static_cast<std::size_t>(nu);
      const Eigen::Vector3d sub =
          ((1.0 - wu) * (1.0 - wv) * r.direction(i) + wu * (1.0 - wv) * r.direction(iu) +
           (1.0 - wu) * wv * r.direction(iv) + wu * wv * r.direction(iuv))
              .normalized();
      const Hit subHit = scene_.caster.cast(view.origin, view.rotation * sub);
      if (subHit.surface != Surface::None) sum += laser_.radiance(subHit, view.rigFromPipe, 0.0);
    }
  }
  return sum / (samples * samples);
}

void IrCameraRenderer::expose(const CameraRays& rays, std::uint64_t noiseKey,
                              cv::Mat& image) const {
  // Photon transfer: variance read^2 + gain x signal above black.
  const float black = static_cast<float>(imaging_.blackLevelDn);
  const float read2 = static_cast<float>(imaging_.readNoiseDn * imaging_.readNoiseDn);
  const float gain = static_cast<float>(imaging_.gainDnPerElectron);
  const bool noisy = read2 > 0.0f || gain > 0.0f;
  for (int v = 0; v < rays.height; ++v) {
    std::uint8_t* row = image.ptr<std::uint8_t>(v);
    const std::size_t base = static_cast<std::size_t>(v) * static_cast<std::size_t>(rays.width);
    for (int u = 0; u < rays.width; ++u) {
      const std::size_t i = base + static_cast<std::size_t>(u);
      float value = radiance_[i];
      if (noisy) {
        const float variance = read2 + gain * std::max(0.0f, value - black);
        value += std::sqrt(variance) * noise_.sample(noiseKey, i);
      }
      row[u] = static_cast<std::uint8_t>(std::clamp(value, 0.0f, 255.0f) + 0.5f);
    }
  }
}

}  // namespace pipescan::sim::detail
