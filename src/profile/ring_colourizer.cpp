#include "pipescan/profile/ring_colourizer.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/core.hpp>

namespace pipescan::profile {

namespace {

// Largest undistorted radius up to which the radial part of the lens model is monotonic
// (d/dr [r (1 + k1 r^2 + k2 r^4 + k3 r^6)] > 0); beyond it the polynomial folds back.
double foldRadius(const geometry::Distortion& d) {
  constexpr double kStep = 1e-3;
  constexpr double kLimit = 10.0;
  for (double r = kStep; r < kLimit; r += kStep) {
    const double r2 = r * r;
    const double slope = 1.0 + r2 * (3.0 * d.k1 + r2 * (5.0 * d.k2 + r2 * 7.0 * d.k3));
    if (!(slope > 0.0)) return r - kStep;
  }
  return kLimit;
}

}  // namespace

RingColourizer::RingColourizer(const geometry::Rig& rig)
    : camera_(rig.rgb), rgbFromLeft_(rig.rgbFromLeft) {
  // The valid field: inside the fold radius, and no wider than the image itself (its corners
  // and edge midpoints, unprojected) with a 10 % margin so that the whole image stays usable.
  const double fold = foldRadius(camera_.distortion);
  double imageRadius = 0.0;
  const double w = camera_.widthPx - 1.0;
  const double h = camera_.heightPx - 1.0;
  const std::array<Eigen::Vector2d, 8> border = {
      Eigen::Vector2d(0, 0),     Eigen::Vector2d(w, 0),     Eigen::Vector2d(0, h),
      Eigen::Vector2d(w, h),     Eigen::Vector2d(w / 2, 0), Eigen::Vector2d(w / 2, h),
      Eigen::Vector2d(0, h / 2), Eigen::Vector2d(w, h / 2)};
  bool allInvertible = true;
  for (const Eigen::Vector2d& pixel : border) {
    const auto normalized = camera_.unproject(pixel);
    if (!normalized) {
      allInvertible = false;
      continue;
    }
    imageRadius = std::max(imageRadius, normalized->norm());
  }
  const double radius = allInvertible ? std::min(fold, 1.1 * imageRadius) : fold;
  maxNormalizedRadiusSq_ = radius * radius;
}

bool RingColourizer::projectToColourImage(const Eigen::Vector3d& pointInRig,
                                          Eigen::Vector2d& pixel) const {
  const Eigen::Vector3d inCamera = rgbFromLeft_ * pointInRig;
  constexpr double kMinDepthMm = 1e-3;
  if (!(inCamera.z() > kMinDepthMm)) return false;
  const Eigen::Vector2d normalized(inCamera.x() / inCamera.z(), inCamera.y() / inCamera.z());
  if (!(normalized.squaredNorm() <= maxNormalizedRadiusSq_)) return false;
  pixel = camera_.normalizedToPixel(camera_.distort(normalized));
  return true;
}

bool RingColourizer::accepts(const cv::Mat& bgr) const {
  return !bgr.empty() && bgr.type() == CV_8UC3 && bgr.cols == camera_.widthPx &&
         bgr.rows == camera_.heightPx && bgr.cols >= 2 && bgr.rows >= 2;
}

std::size_t RingColourizer::colour(RingScan& ring, const cv::Mat& bgr) const {
  return colour(ring, bgr, Eigen::Vector3d::Zero());
}

std::size_t RingColourizer::colour(RingScan& ring, const cv::Mat& bgr,
                                   const Eigen::Vector3d& rigShiftMm) const {
  const bool usable = accepts(bgr);
  std::size_t coloured = 0;
  for (RingPoint& point : ring.points) {
    point.hasColour = false;
    point.red = point.green = point.blue = 0;
    if (!usable || !point.valid) continue;
    Eigen::Vector2d pixel;
    if (!projectToColourImage(point.positionMm.cast<double>() - rigShiftMm, pixel)) continue;
    if (!camera_.contains(pixel)) continue;
    // Bilinear interpolation between the four pixel centres around `pixel`; at the last
    // row/column the cell to the left/above is used with weight 1 on the border pixel.
    const int x0 = std::min(static_cast<int>(pixel.x()), bgr.cols - 2);
    const int y0 = std::min(static_cast<int>(pixel.y()), bgr.rows - 2);
    const double ax = pixel.x() - x0;
    const double ay = pixel.y() - y0;
    const cv::Vec3b* row0 = bgr.ptr<cv::Vec3b>(y0);
    const cv::Vec3b* row1 = bgr.ptr<cv::Vec3b>(y0 + 1);
    std::array<std::uint8_t, 3> sampled{};
    for (int channel = 0; channel < 3; ++channel) {
      const double top = (1.0 - ax) * row0[x0][channel] + ax * row0[x0 + 1][channel];
      const double bottom = (1.0 - ax) * row1[x0][channel] + ax * row1[x0 + 1][channel];
      const double value = (1.0 - ay) * top + ay * bottom;
      sampled[static_cast<std::size_t>(channel)] =
          static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
    }
    point.blue = sampled[0];
    point.green = sampled[1];
    point.red = sampled[2];
    point.hasColour = true;
    ++coloured;
  }
  return coloured;
}

std::size_t colourRing(RingScan& ring, const cv::Mat& bgr, const geometry::Rig& rig) {
  return RingColourizer(rig).colour(ring, bgr);
}

}  // namespace pipescan::profile
