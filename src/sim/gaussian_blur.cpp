#include "gaussian_blur.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace pipescan::sim::detail {

void gaussianKernel(double sigma, std::vector<float>& kernel) {
  kernel.clear();
  if (!(sigma > 0.0)) {
    kernel.push_back(1.0f);
    return;
  }
  // +-2.5 sigma keeps all but 1e-2 of the weight of a 0.7 px PSF and costs 5 taps.
  const int radius = std::max(1, static_cast<int>(std::ceil(2.5 * sigma)));
  double sum = 0.0;
  std::vector<double> values;
  for (int k = -radius; k <= radius; ++k) {
    values.push_back(std::exp(-0.5 * k * k / (sigma * sigma)));
    sum += values.back();
  }
  for (const double value : values) kernel.push_back(static_cast<float>(value / sum));
}

void blurPlane(float* image, float* scratch, int width, int height, int stride,
               const std::vector<float>& kernel) {
  const int radius = static_cast<int>(kernel.size() / 2);
  if (radius == 0) return;
  // Rows: image -> scratch.
  for (int y = 0; y < height; ++y) {
    const float* row = image + static_cast<std::ptrdiff_t>(y) * stride;
    float* out = scratch + static_cast<std::ptrdiff_t>(y) * stride;
    for (int x = 0; x < width; ++x) {
      float sum = 0.0f;
      if (x >= radius && x < width - radius) {
        for (int k = -radius; k <= radius; ++k)
          sum += kernel[static_cast<std::size_t>(k + radius)] * row[x + k];
      } else {
        for (int k = -radius; k <= radius; ++k) {
          const int xx = std::clamp(x + k, 0, width - 1);
          sum += kernel[static_cast<std::size_t>(k + radius)] * row[xx];
        }
      }
      out[x] = sum;
    }
  }
  // Columns: scratch -> image.
  for (int y = 0; y < height; ++y) {
    float* out = image + static_cast<std::ptrdiff_t>(y) * stride;
    for (int x = 0; x < width; ++x) out[x] = 0.0f;
    for (int k = -radius; k <= radius; ++k) {
      const int yy = std::clamp(y + k, 0, height - 1);
      const float weight = kernel[static_cast<std::size_t>(k + radius)];
      const float* in = scratch + static_cast<std::ptrdiff_t>(yy) * stride;
      for (int x = 0; x < width; ++x) out[x] += weight * in[x];
    }
  }
}

}  // namespace pipescan::sim::detail
