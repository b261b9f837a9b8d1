#include "sensor_bloom.h"

#include <algorithm>
#include <cmath>

namespace pipescan::sim::detail {

SensorBloom::SensorBloom(const BloomParams& bloom, double blackLevelDn)
    : black_(static_cast<float>(blackLevelDn)),
      fullWellDn_(static_cast<float>(bloom.fullWellDn)),
      spillFraction_(static_cast<float>(bloom.spillFraction)),
      maxSpreadPx_(bloom.maxSpreadPx),
      haloFraction_(static_cast<float>(bloom.haloFraction)),
      haloRadius_(static_cast<int>(std::ceil(3.0 * bloom.haloSigmaPx))) {
  const int size = 2 * haloRadius_ + 1;
  haloKernel_.resize(static_cast<std::size_t>(size * size));
  double sum = 0.0;
  for (int dy = -haloRadius_; dy <= haloRadius_; ++dy) {
    for (int dx = -haloRadius_; dx <= haloRadius_; ++dx) {
      const double r2 = dx * dx + dy * dy;
      const double value = r2 <= 9.0 * bloom.haloSigmaPx * bloom.haloSigmaPx
                               ? std::exp(-0.5 * r2 / (bloom.haloSigmaPx * bloom.haloSigmaPx))
                               : 0.0;
      haloKernel_[static_cast<std::size_t>((dy + haloRadius_) * size + dx + haloRadius_)] =
          static_cast<float>(value);
      sum += value;
    }
  }
  for (float& value : haloKernel_) value = static_cast<float>(static_cast<double>(value) / sum);
}

void SensorBloom::spill(float* signal, int width, int height, const Excess& excess,
                        int direction) const {
  const float full = black_ + fullWellDn_;
  float carry = 0.5f * spillFraction_ * excess.charge;
  const int u = static_cast<int>(excess.pixel % static_cast<std::uint32_t>(width));
  int v = static_cast<int>(excess.pixel / static_cast<std::uint32_t>(width));
  for (int step = 1; step <= maxSpreadPx_ && carry > 0.0f; ++step) {
    v += direction;
    if (v < 0 || v >= height) return;  // off the sensor: into the drain at its edge
    float& value = signal[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) +
                          static_cast<std::size_t>(u)];
    const float room = full - value;
    if (room <= 0.0f) continue;  // a full pixel passes the charge on
    const float take = std::min(room, carry);
    value += take;
    carry -= take;
  }
}

void SensorBloom::apply(float* signal, int width, int height) {
  if (!active()) return;
  const float full = black_ + fullWellDn_;
  excess_.clear();
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  for (std::size_t i = 0; i < pixels; ++i) {
    if (signal[i] > full) {
      excess_.push_back({static_cast<std::uint32_t>(i), signal[i] - full});
      signal[i] = full;
    }
  }
  if (excess_.empty()) return;
  // Spill first (the charge fills the column's pixels up to the full well), then the halo.
  for (const Excess& e : excess_) {
    spill(signal, width, height, e, -1);
    spill(signal, width, height, e, +1);
  }
  if (haloFraction_ > 0.0f) {
    const int size = 2 * haloRadius_ + 1;
    for (const Excess& e : excess_) {
      const int u = static_cast<int>(e.pixel % static_cast<std::uint32_t>(width));
      const int v = static_cast<int>(e.pixel / static_cast<std::uint32_t>(width));
      const float charge = haloFraction_ * e.charge;
      for (int dy = -haloRadius_; dy <= haloRadius_; ++dy) {
        const int y = v + dy;
        if (y < 0 || y >= height) continue;
        float* row = signal + static_cast<std::size_t>(y) * static_cast<std::size_t>(width);
        const float* kernel =
            haloKernel_.data() + static_cast<std::size_t>((dy + haloRadius_) * size + haloRadius_);
        const int x0 = std::max(0, u - haloRadius_);
        const int x1 = std::min(width - 1, u + haloRadius_);
        for (int x = x0; x <= x1; ++x) row[x] += charge * kernel[x - u];
      }
    }
    for (std::size_t i = 0; i < pixels; ++i) signal[i] = std::min(signal[i], full);
  }
}

}  // namespace pipescan::sim::detail
