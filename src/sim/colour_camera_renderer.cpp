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
                                           double shadingScale, std::uint64_t seed)
    : rays_(rays),
      scene_(scene),
      noise_(noise),
      imaging_(imaging),
      shadingScale_(shadingScale),
      seed_(seed),
      pixels_(rays.pixelCount()),
      tone_(toneCurve()),
      colour_(3 * pixels_),
      scratch_(pixels_) {
  gaussianKernel(imaging.rgbBlurSigmaPx, kernel_);
  exactPixels_.reserve(pixels_);
  bulk_.resize(static_cast<std::size_t>(rays.width));
}

void ColourCameraRenderer::render(std::int64_t frame, const geometry::RigidTransform& pipeFromRig,
                                  cv::Mat& image) {
  const Eigen::Vector3d origin = pipeFromRig * rays_.centreInRig;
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
