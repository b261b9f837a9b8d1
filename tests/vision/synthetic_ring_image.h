#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include <opencv2/core.hpp>

namespace pipescan::testing {

/// An 8-bit image of a laser ring: background + amplitude(clock) * Gaussian(distance to the
/// circle, sigma), integrated over each pixel by 4x4 supersampling, plus optional Gaussian noise.
/// The amplitude is a function of the clock angle about the centre (degrees, 0 straight up,
/// clockwise: the ray caster's convention): an uneven ring. The stripe centre along any ray
/// from the centre lies exactly at `radius` (to ~1e-4 px).
template <typename AmplitudeAtDeg>
cv::Mat unevenRingImage(int width, int height, double cx, double cy, double radius, double sigmaPx,
                        AmplitudeAtDeg amplitudeAtDeg, double background, double noiseDn = 0.0,
                        unsigned seed = 1) {
  cv::Mat image(height, width, CV_8UC1);
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0.0, noiseDn > 0.0 ? noiseDn : 1.0);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double value = 0.0;
      const double dx0 = x - cx;
      const double dy0 = y - cy;
      if (std::abs(std::hypot(dx0, dy0) - radius) < 6.0 * sigmaPx + 2.0) {
        for (int sy = 0; sy < 4; ++sy) {
          for (int sx = 0; sx < 4; ++sx) {
            const double px = x - 0.375 + 0.25 * sx - cx;
            const double py = y - 0.375 + 0.25 * sy - cy;
            const double d = std::hypot(px, py) - radius;
            value += std::exp(-0.5 * d * d / (sigmaPx * sigmaPx));
          }
        }
        double clock = std::atan2(dx0, -dy0) * 180.0 / 3.14159265358979323846;
        if (clock < 0.0) clock += 360.0;
        value *= amplitudeAtDeg(clock) / 16.0;
      }
      double intensity = background + value;
      if (noiseDn > 0.0) intensity += noise(random);
      image.at<std::uint8_t>(y, x) =
          static_cast<std::uint8_t>(std::clamp(std::lround(intensity), 0L, 255L));
    }
  }
  return image;
}

/// An evenly bright ring (unevenRingImage with a constant amplitude).
inline cv::Mat syntheticRingImage(int width, int height, double cx, double cy, double radius,
                                  double sigmaPx, double amplitude, double background,
                                  double noiseDn = 0.0, unsigned seed = 1) {
  return unevenRingImage(
      width, height, cx, cy, radius, sigmaPx, [amplitude](double) { return amplitude; }, background,
      noiseDn, seed);
}

}  // namespace pipescan::testing
