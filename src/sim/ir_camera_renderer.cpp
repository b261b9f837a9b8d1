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
                                   double shadingScale, std::uint64_t seed,
                                   const IrEffects& effects)
    : scene_(scene),
      laser_(laser),
      noise_(noise),
      imaging_(imaging),
      shadingScale_(shadingScale),
      seed_(seed),
      speckle_(effects.speckle && effects.speckle->active() ? effects.speckle : nullptr),
      glare_(effects.glare && effects.glare->active() ? effects.glare : nullptr),
      bloom_(effects.bloom, imaging.blackLevelDn),
      mirror_(scene.caster, laser, effects.reflection),
      debris_(effects.debris && effects.debris->active() ? effects.debris : nullptr) {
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
    if (debris_) debrisId_.resize(pixels);
  }
  if (debris_) {
    tiles_.start.reserve(rays.tileAxis.size() + 1);
    tiles_.stones.reserve(rays.tileAxis.size() * 4);
    tiles_.cones.reserve(debris_->stones().size());
    sheetStones_.reserve(debris_->stones().size());
  }
  exactPixels_.reserve(pixels);
  if (bulk_.t.size() < static_cast<std::size_t>(rays.width)) {
    bulk_.resize(static_cast<std::size_t>(rays.width));
  }
}

void IrCameraRenderer::render(const CameraRays& rays, const IrExposure& exposure, cv::Mat& image) {
  reserveFor(rays);
  const geometry::RigidTransform& pipeFromRig = exposure.pipeFromRig;
  const View view{rays, pipeFromRig.inverse(), pipeFromRig * rays.centreInRig,
                  pipeFromRig.rotation};
  if (debris_) debris_->cull(rays, view.origin, pipeFromRig.rotation, tiles_);
  castReferenceWall(view, pipeFromRig);
  castNearDefects(view);
  if (debris_ && exposure.laserOn) prepareShadows(view);
  if (exposure.laserOn && mirror_.active()) mirror_.build(pipeFromRig);
  if (exposure.laserOn) addLaser(view, exposure);
  blurPlane(radiance_.data(), scratch_.data(), rays.width, rays.height, rays.width, kernel_);
  if (bloom_.active()) bloom_.apply(radiance_.data(), rays.width, rays.height);
  expose(rays, SensorNoise::frameKey(seed_, exposure.stream, exposure.frame), image);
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
    if (debris_ && tiles_.any) castDebrisRow(view, v);
    if (glare_) {
      // The illuminator's glare on wet patches (a separate loop: the one above vectorises).
      for (int u = 0; u < r.width; ++u) {
        const std::size_t k = static_cast<std::size_t>(u);
        if (bulk_.surface[k] != kWall) continue;
        const float wet = glare_->wetness(bulk_.turns[k], bulk_.z[k]);
        if (!(wet > 0.0f)) continue;
        const std::size_t i = first + k;
        const float t = bulk_.t[k];
        radiance_[i] +=
            ambientScale * wet * glare_->lobe(bulk_.cosIncidence[k]) * r.beam[i] / (t * t);
      }
    }
  }
}

void IrCameraRenderer::castDebrisRow(const View& view, int v) {
  const CameraRays& r = view.rays;
  const int tile = CameraRays::kTilePx;
  const int tileRow = v / tile;
  const std::size_t first = static_cast<std::size_t>(v) * static_cast<std::size_t>(r.width);
  const float black = static_cast<float>(imaging_.blackLevelDn);
  const double ambientScale = imaging_.ambientDn * shadingScale_;
  const float planeAtCentre = static_cast<float>(laser_.plane().signedDistance(r.centreInRig));
  for (int tx = 0; tx < r.tilesAcross; ++tx) {
    const std::size_t tileIndex = static_cast<std::size_t>(tileRow * r.tilesAcross + tx);
    const std::uint32_t begin = tiles_.start[tileIndex];
    const std::uint32_t end = tiles_.start[tileIndex + 1];
    const int u0 = tx * tile;
    const int u1 = std::min(r.width, u0 + tile);
    for (int u = u0; u < u1; ++u) {
      const std::size_t i = first + static_cast<std::size_t>(u);
      debrisId_[i] = 0;
      if (begin == end) continue;
      const Eigen::Vector3d dir = view.rotation * r.direction(i);
      double t = 0.0;
      const int stone = debris_->intersect(view.origin, dir, 0.0, static_cast<double>(t_[i]), t,
                                           tiles_.stones.data() + begin, end - begin);
      if (stone < 0) continue;
      const DebrisStone& s = debris_->stones()[static_cast<std::size_t>(stone)];
      const Eigen::Vector3d point = view.origin + t * dir;
      const double cosIncidence = std::max(0.0, -dir.dot((point - s.centreMm) / s.radiusMm));
      surface_[i] = kDebris;
      debrisId_[i] = static_cast<std::uint16_t>(stone + 1);
      t_[i] = static_cast<float>(t);
      radiance_[i] =
          black + static_cast<float>(ambientScale * laser_.debrisAlbedo() *
                                     static_cast<double>(r.beam[i]) * cosIncidence / (t * t));
      planeDistance_[i] = planeAtCentre + static_cast<float>(t) * r.planeDot[i];
    }
  }
}

void IrCameraRenderer::prepareShadows(const View& view) {
  // Only stones the sheet reaches can cast its shadow: centre within radius + 4.5 sigma of it.
  sheetStones_.clear();
  const geometry::RigidTransform pipeFromRig = view.rigFromPipe.inverse();
  emitterPipe_ = pipeFromRig * laser_.emitterInRigMm();
  const double reach = 4.5 * laser_.sigmaMm() + 1.0;
  const std::vector<DebrisStone>& stones = debris_->stones();
  for (std::size_t k = 0; k < stones.size(); ++k) {
    const double distance = laser_.plane().signedDistance(view.rigFromPipe * stones[k].centreMm);
    if (std::abs(distance) < stones[k].radiusMm + reach) {
      sheetStones_.push_back(static_cast<std::uint16_t>(k));
    }
  }
}

bool IrCameraRenderer::shadowed(const View& view, std::size_t i) const {
  if (sheetStones_.empty()) return false;
  const Eigen::Vector3d point =
      view.origin + static_cast<double>(t_[i]) * (view.rotation * view.rays.direction(i));
  const Eigen::Vector3d toPoint = point - emitterPipe_;
  const double length = toPoint.norm();
  double t = 0.0;
  // Short of the point itself (a stone's lit face is not its own shadow).
  return debris_->intersect(emitterPipe_, toPoint / length, 0.0, length - 1e-3, t,
                            sheetStones_.data(), sheetStones_.size()) >= 0;
}

void IrCameraRenderer::castNearDefects(const View& view) {
  const CameraRays& r = view.rays;
  for (const std::uint32_t i : exactPixels_) {
    const Eigen::Vector3d dir = view.rotation * r.direction(i);
    const std::optional<Hit> hit = scene_.caster.castNearDefect(view.origin, dir);
    if (!hit) continue;  // no defect there, or water: the bulk pass had it right
    if (surface_[i] == kDebris) {
      if (hit->t > static_cast<double>(t_[i])) continue;  // the stone is in front
      surface_[i] = kWall;
      debrisId_[i] = 0;
    }
    const double turns = clockTurns(hit->clockRad);
    const double albedo = static_cast<double>(
        scene_.texture.irAlbedo(static_cast<float>(turns), static_cast<float>(hit->pointPipe.z())));
    const double cosIncidence = std::max(0.0, -hit->normalPipe.dot(dir));
    radiance_[i] =
        static_cast<float>(imaging_.blackLevelDn + imaging_.ambientDn * shadingScale_ * albedo *
                                                       static_cast<double>(r.beam[i]) *
                                                       cosIncidence / (hit->t * hit->t));
    if (glare_) {
      const float wet =
          glare_->wetness(static_cast<float>(turns), static_cast<float>(hit->pointPipe.z()));
      if (wet > 0.0f) {
        radiance_[i] +=
            static_cast<float>(imaging_.ambientDn * shadingScale_ * static_cast<double>(wet) *
                               static_cast<double>(glare_->lobe(static_cast<float>(cosIncidence))) *
                               static_cast<double>(r.beam[i]) / (hit->t * hit->t));
      }
    }
    t_[i] = static_cast<float>(hit->t);
    planeDistance_[i] = static_cast<float>(laser_.plane().signedDistance(r.centreInRig) +
                                           hit->t * static_cast<double>(r.planeDot[i]));
  }
}

void IrCameraRenderer::addLaser(const View& view, const IrExposure& exposure) {
  const CameraRays& r = view.rays;
  LaserSpeckle::Pattern pattern;
  if (speckle_) pattern = speckle_->pattern(exposure.stream, exposure.ringAxialMm);
  for (int v = 0; v < r.height; ++v) {
    for (int u = 0; u < r.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(r.width) +
                            static_cast<std::size_t>(u);
      const bool mirror = mirror_.active() && mirror_.nearPlane(planeDistance_[i]);
      if (!laser_.mayLight(planeDistance_[i]) && !mirror) continue;
      float light = 0.0f;
      if (laser_.mayLight(planeDistance_[i])) {
        light = imaging_.supersample == 1 ? static_cast<float>(analyticStripe(view, u, v, i))
                                          : static_cast<float>(supersampledStripe(view, u, v, i));
      }
      if (light > 0.0f && debris_ && shadowed(view, i)) light = 0.0f;
      if (mirror) light += static_cast<float>(mirrorLight(view, u, v, i));
      if (speckle_ && light > 0.0f) light *= speckle_->factor(pattern, u, v, r.width);
      radiance_[i] += light;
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

double IrCameraRenderer::footprintMm(int u, int v, std::size_t i, int width, int height) const {
  const double du =
      planeSlope(i, i - (u > 0 ? 1 : 0), u > 0, i + (u + 1 < width ? 1 : 0), u + 1 < width);
  const double dv =
      planeSlope(i, i - (v > 0 ? static_cast<std::size_t>(width) : 0), v > 0,
                 i + (v + 1 < height ? static_cast<std::size_t>(width) : 0), v + 1 < height);
  return std::sqrt((du * du + dv * dv) / 12.0);
}

double IrCameraRenderer::mirrorLight(const View& view, int u, int v, std::size_t i) const {
  const CameraRays& r = view.rays;
  const Eigen::Vector3d point =
      view.origin + static_cast<double>(t_[i]) * (view.rotation * r.direction(i));
  const float turns = static_cast<float>(clockTurns(std::atan2(point.x(), -point.y())));
  const float z = static_cast<float>(point.z());
  if (!mirror_.mayLight(turns, z)) return 0.0;
  double reflectance = surface_[i] == kDebris ? laser_.debrisAlbedo() : laser_.waterLaserAlbedo();
  if (surface_[i] == kWall) reflectance = static_cast<double>(scene_.texture.laserAlbedo(turns, z));
  // The sheet's footprint across the pixel stands in for the mirrored sheet's (both cross the
  // wall nearly square to the axis); it only widens the Gaussian, keeping its centre and area.
  return mirror_.radiance(point, reflectance, footprintMm(u, v, i, r.width, r.height));
}

double IrCameraRenderer::analyticStripe(const View& view, int u, int v, std::size_t i) const {
  const CameraRays& r = view.rays;
  const Eigen::Vector3d dir = view.rotation * r.direction(i);
  Hit hit;
  hit.t = static_cast<double>(t_[i]);
  hit.pointPipe = view.origin + hit.t * dir;
  if (surface_[i] == kWater) {
    hit.surface = Surface::Water;
    hit.normalPipe = -Eigen::Vector3d::UnitY();
  } else if (surface_[i] == kDebris) {
    const DebrisStone& stone = debris_->stones()[static_cast<std::size_t>(debrisId_[i] - 1)];
    hit.surface = Surface::Debris;
    hit.normalPipe = (hit.pointPipe - stone.centreMm) / stone.radiusMm;
  } else {
    hit.surface = Surface::Wall;
    scene_.caster.finishWallHit(hit);
  }
  return laser_.radiance(hit, view.rigFromPipe, footprintMm(u, v, i, r.width, r.height));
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
      const Eigen::Vector3d subDir = view.rotation * sub;
      Hit subHit = scene_.caster.cast(view.origin, subDir);
      if (debris_) {
        double t = 0.0;
        const int stone = debris_->intersect(view.origin, subDir, 0.0,
                                             subHit.surface == Surface::None ? 1e30 : subHit.t, t);
        if (stone >= 0) {
          const DebrisStone& s = debris_->stones()[static_cast<std::size_t>(stone)];
          subHit.surface = Surface::Debris;
          subHit.t = t;
          subHit.pointPipe = view.origin + t * subDir;
          subHit.normalPipe = (subHit.pointPipe - s.centreMm) / s.radiusMm;
        }
      }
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
