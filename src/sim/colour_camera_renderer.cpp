#include "colour_camera_renderer.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "gaussian_blur.h"
#include "wall_hit.h"

namespace pipescan::sim::detail {

namespace {

constexpr float kWaterBgr[3] = {0.16f, 0.20f, 0.19f};
constexpr float kJoint[3] = {0.22f, 0.22f, 0.22f};
constexpr float kRustPit[3] = {0.08f, 0.18f, 0.36f};
constexpr float kDeposit[3] = {0.55f, 0.45f, 0.38f};
constexpr float kFill = 0.02f;  // dim fill light so that the far pipe is not pure black

// The colour camera's response compresses highlights (the wall beside the lamp is 3-5 times
// brighter than at the ring): 255 (1 - exp(-x / 180)), slope 1.4 at black.
std::vector<std::uint8_t> toneCurve() {
  std::vector<std::uint8_t> tone(2048);
  for (std::size_t i = 0; i < tone.size(); ++i) {
    const double linear = 0.5 * static_cast<double>(i);
    tone[i] = static_cast<std::uint8_t>(std::lround(255.0 * (1.0 - std::exp(-linear / 180.0))));
  }
  return tone;
}

}  // namespace

ColourCameraRenderer::ColourCameraRenderer(const CameraRays& rays, const WallScene& scene,
                                           const SensorNoise& noise, const ImagingParams& imaging,
                                           double shadingScale, std::uint64_t seed,
                                           const GlarePatches* glare, const Debris* debris,
                                           const Eigen::Vector3d& debrisBgr)
    : rays_(rays),
      scene_(scene),
      noise_(noise),
      imaging_(imaging),
      shadingScale_(shadingScale),
      seed_(seed),
      glare_(glare && glare->active() ? glare : nullptr),
      debris_(debris && debris->active() ? debris : nullptr),
      debrisBgr_{static_cast<float>(debrisBgr.x() / 255.0),
                 static_cast<float>(debrisBgr.y() / 255.0),
                 static_cast<float>(debrisBgr.z() / 255.0)},
      pixels_(rays.pixelCount()),
      tone_(toneCurve()),
      colour_(3 * pixels_),
      scratch_(pixels_) {
  gaussianKernel(imaging.rgbBlurSigmaPx, kernel_);
  exactPixels_.reserve(pixels_);
  bulk_.resize(static_cast<std::size_t>(rays.width));
  if (debris_) {
    t_.resize(pixels_);
    onDebris_.resize(pixels_);
    tiles_.start.reserve(rays.tileAxis.size() + 1);
    tiles_.stones.reserve(rays.tileAxis.size() * 4);
    tiles_.cones.reserve(debris_->stones().size());
  }
}

void ColourCameraRenderer::render(std::int64_t frame, const geometry::RigidTransform& pipeFromRig,
                                  cv::Mat& image) {
  const Eigen::Vector3d origin = pipeFromRig * rays_.centreInRig;
  if (debris_) debris_->cull(rays_, origin, pipeFromRig.rotation, tiles_);
  castReferenceWall(origin, pipeFromRig);
  castNearDefects(origin, pipeFromRig.rotation);
  for (int c = 0; c < 3; ++c) {
    blurPlane(plane(c), scratch_.data(), rays_.width, rays_.height, rays_.width, kernel_);
  }
  expose(SensorNoise::frameKey(seed_, kRgbNoise, frame), image);
}

void ColourCameraRenderer::castReferenceWall(const Eigen::Vector3d& origin,
                                             const geometry::RigidTransform& pipeFromRig) {
  const CameraRays& r = rays_;
  float* planes[3] = {plane(0), plane(1), plane(2)};
  const BulkGeometry g = scene_.bulk.geometry(r.centreInRig, pipeFromRig);
  const DefectScreen screen = scene_.bulk.defectScreen(origin);
  const float lamp = static_cast<float>(imaging_.lampDn);
  const float shadingScale = static_cast<float>(shadingScale_);
  exactPixels_.clear();
  for (int v = 0; v < r.height; ++v) {
    const std::size_t first = static_cast<std::size_t>(v) * static_cast<std::size_t>(r.width);
    scene_.bulk.intersectRow(g, r, first, r.width, bulk_);
    for (int u = 0; u < r.width; ++u) {
      const std::size_t i = first + static_cast<std::size_t>(u);
      const std::size_t k = static_cast<std::size_t>(u);
      float colour[3];
      if (bulk_.surface[k] == kWater) {
        for (int c = 0; c < 3; ++c) colour[c] = kWaterBgr[c];
      } else {
        scene_.texture.bgr(bulk_.turns[k], bulk_.z[k], colour);
        if (screen.mayMeetDefect(bulk_.z[k], bulk_.turns[k], bulk_.cosIncidence[k])) {
          exactPixels_.push_back(static_cast<std::uint32_t>(i));
        }
      }
      const float t = bulk_.t[k];
      const float shading = r.beam[i] * bulk_.cosIncidence[k] * shadingScale / (t * t);
      for (int c = 0; c < 3; ++c) planes[c][i] = lamp * colour[c] * (shading + kFill);
      if (debris_) {
        t_[i] = t;
        onDebris_[i] = 0;
      }
    }
    if (debris_ && tiles_.any) castDebrisRow(origin, pipeFromRig.rotation, v);
    if (glare_) {
      // The head-lamp's glare on wet patches: specular, so white.
      for (int u = 0; u < r.width; ++u) {
        const std::size_t k = static_cast<std::size_t>(u);
        if (bulk_.surface[k] != kWall) continue;
        const float wet = glare_->wetness(bulk_.turns[k], bulk_.z[k]);
        if (!(wet > 0.0f)) continue;
        const std::size_t i = first + k;
        if (debris_ && onDebris_[i]) continue;
        const float t = bulk_.t[k];
        const float glare =
            lamp * wet * glare_->lobe(bulk_.cosIncidence[k]) * r.beam[i] * shadingScale / (t * t);
        for (int c = 0; c < 3; ++c) planes[c][i] += glare;
      }
    }
  }
}

void ColourCameraRenderer::castNearDefects(const Eigen::Vector3d& origin,
                                           const Eigen::Matrix3d& rotation) {
  const CameraRays& r = rays_;
  float* planes[3] = {plane(0), plane(1), plane(2)};
  const float lamp = static_cast<float>(imaging_.lampDn);
  const std::vector<Defect>& defects = scene_.caster.pipe().defects();
  for (const std::uint32_t i : exactPixels_) {
    const Eigen::Vector3d dir = rotation * r.direction(i);
    const std::optional<Hit> hit = scene_.caster.castNearDefect(origin, dir);
    if (!hit) continue;
    if (debris_ && onDebris_[i] && hit->t > static_cast<double>(t_[i])) continue;
    const double turns = clockTurns(hit->clockRad);
    float colour[3];
    scene_.texture.bgr(static_cast<float>(turns), static_cast<float>(hit->pointPipe.z()), colour);
    if (hit->dominantDefect >= 0) {
      const Defect& d = defects[static_cast<std::size_t>(hit->dominantDefect)];
      const float* tint = d.shape == DefectShape::Band ? kJoint
                          : d.peakMm > 0.0             ? kRustPit
                                                       : kDeposit;
      const float weight = static_cast<float>(0.8 * hit->defectWeight);
      for (int c = 0; c < 3; ++c) colour[c] = colour[c] * (1.0f - weight) + tint[c] * weight;
    }
    const double cosIncidence = std::max(0.0, -hit->normalPipe.dot(dir));
    const float shading = static_cast<float>(static_cast<double>(r.beam[i]) * cosIncidence *
                                             shadingScale_ / (hit->t * hit->t));
    for (int c = 0; c < 3; ++c) planes[c][i] = lamp * colour[c] * (shading + kFill);
    if (glare_) {
      const float wet =
          glare_->wetness(static_cast<float>(turns), static_cast<float>(hit->pointPipe.z()));
      const float glare =
          lamp * wet * glare_->lobe(static_cast<float>(cosIncidence)) *
          static_cast<float>(static_cast<double>(r.beam[i]) * shadingScale_ / (hit->t * hit->t));
      for (int c = 0; c < 3; ++c) planes[c][i] += glare;
    }
  }
}

void ColourCameraRenderer::castDebrisRow(const Eigen::Vector3d& origin,
                                         const Eigen::Matrix3d& rotation, int v) {
  const CameraRays& r = rays_;
  float* planes[3] = {plane(0), plane(1), plane(2)};
  const int tile = CameraRays::kTilePx;
  const int tileRow = v / tile;
  const std::size_t first = static_cast<std::size_t>(v) * static_cast<std::size_t>(r.width);
  const float lamp = static_cast<float>(imaging_.lampDn);
  for (int tx = 0; tx < r.tilesAcross; ++tx) {
    const std::size_t t = static_cast<std::size_t>(tileRow * r.tilesAcross + tx);
    const std::uint32_t begin = tiles_.start[t];
    const std::uint32_t end = tiles_.start[t + 1];
    const int u0 = tx * tile;
    const int u1 = std::min(r.width, u0 + tile);
    for (int u = u0; u < u1; ++u) {
      const std::size_t i = first + static_cast<std::size_t>(u);
      onDebris_[i] = 0;
      if (begin == end) continue;
      const Eigen::Vector3d dir = rotation * r.direction(i);
      double hitT = 0.0;
      const int stone = debris_->intersect(origin, dir, 0.0, static_cast<double>(t_[i]), hitT,
                                           tiles_.stones.data() + begin, end - begin);
      if (stone < 0) continue;
      const DebrisStone& s = debris_->stones()[static_cast<std::size_t>(stone)];
      const Eigen::Vector3d point = origin + hitT * dir;
      const double cosIncidence = std::max(0.0, -dir.dot((point - s.centreMm) / s.radiusMm));
      const float shading = static_cast<float>(static_cast<double>(r.beam[i]) * cosIncidence *
                                               shadingScale_ / (hitT * hitT));
      for (int c = 0; c < 3; ++c) planes[c][i] = lamp * debrisBgr_[c] * (shading + kFill);
      onDebris_[i] = 1;
      t_[i] = static_cast<float>(hitT);
    }
  }
}

void ColourCameraRenderer::expose(std::uint64_t noiseKey, cv::Mat& image) const {
  const float read2 = static_cast<float>(imaging_.rgbReadNoiseDn * imaging_.rgbReadNoiseDn);
  const float gain = static_cast<float>(imaging_.rgbGainDnPerElectron);
  const bool noisy = read2 > 0.0f || gain > 0.0f;
  const float* planes[3] = {plane(0), plane(1), plane(2)};
  for (int v = 0; v < rays_.height; ++v) {
    std::uint8_t* row = image.ptr<std::uint8_t>(v);
    for (int u = 0; u < rays_.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(rays_.width) +
                            static_cast<std::size_t>(u);
      for (int c = 0; c < 3; ++c) {
        float value = planes[c][i];
        if (noisy) {
          const float variance = read2 + gain * std::max(0.0f, value);
          value += std::sqrt(variance) *
                   noise_.sample(noiseKey + static_cast<std::uint64_t>(c) * pixels_, i);
        }
        const int index = static_cast<int>(std::clamp(2.0f * value + 0.5f, 0.0f, 2047.0f));
        row[3 * u + c] = tone_[static_cast<std::size_t>(index)];
      }
    }
  }
}

}  // namespace pipescan::sim::detail
