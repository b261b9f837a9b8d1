#pragma once

// Helpers shared by the sim module's tests.

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"

namespace pipescan::sim::testing {

/// A built-in scenario with the sensor noise switched off (texture and blur kept), for tests
/// that locate image features by an independent method.
inline ScenarioParams noiseFree(const std::string& name) {
  ScenarioParams params = makeScenario(name);
  params.imaging.readNoiseDn = 0.0;
  params.imaging.gainDnPerElectron = 0.0;
  params.imaging.rgbReadNoiseDn = 0.0;
  params.imaging.rgbGainDnPerElectron = 0.0;
  return params;
}

/// Bilinear sample of a single-channel float image at a sub-pixel position (pixel centres at
/// integer coordinates); 0 outside.
inline double bilinear(const cv::Mat& image, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x));
  const int y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= image.cols || y0 + 1 >= image.rows) return 0.0;
  const double fx = x - x0;
  const double fy = y - y0;
  const double v00 = static_cast<double>(image.at<float>(y0, x0));
  const double v10 = static_cast<double>(image.at<float>(y0, x0 + 1));
  const double v01 = static_cast<double>(image.at<float>(y0 + 1, x0));
  const double v11 = static_cast<double>(image.at<float>(y0 + 1, x0 + 1));
  return (1 - fy) * ((1 - fx) * v00 + fx * v10) + fy * ((1 - fx) * v01 + fx * v11);
}

/// Unit normal of the imaged ring at point k of `pixels` (a closed, evenly spaced polygon),
/// from its neighbours.
inline Eigen::Vector2d ringNormal(const std::vector<Eigen::Vector2d>& pixels, std::size_t k) {
  const std::size_t n = pixels.size();
  const Eigen::Vector2d tangent = pixels[(k + 1) % n] - pixels[(k + n - 1) % n];
  return Eigen::Vector2d(-tangent.y(), tangent.x()).normalized();
}

/// The laser stripe across the ring at one true point: the laser-on minus laser-off image
/// sampled along the ring's normal.
struct StripeCut {
  double centroidPx = 0.0;  ///< Intensity centroid along the normal from the point, px.
  double integral = 0.0;    ///< Sum of the samples (1 px apart), DN px.
  double peak = 0.0;        ///< Largest sample, DN.
};

/// Samples `difference` (CV_32F) at `pixel` + s `normal` for s in [-halfPx, halfPx] in
/// `stepPx` steps (negative values clipped to 0 for the centroid).
inline StripeCut cutAcross(const cv::Mat& difference, const Eigen::Vector2d& pixel,
                           const Eigen::Vector2d& normal, double halfPx = 6.0,
                           double stepPx = 0.05) {
  StripeCut cut;
  double weight = 0.0;
  double moment = 0.0;
  for (double s = -halfPx; s <= halfPx + 1e-9; s += stepPx) {
    const Eigen::Vector2d at = pixel + s * normal;
    const double value = bilinear(difference, at.x(), at.y());
    cut.integral += value * stepPx;
    cut.peak = std::max(cut.peak, value);
    weight += std::max(0.0, value);
    moment += std::max(0.0, value) * s;
  }
  cut.centroidPx = weight > 0.0 ? moment / weight : 1e9;
  return cut;
}

/// laserOn - laserOff as CV_32F.
inline cv::Mat laserDifference(const cv::Mat& laserOn, const cv::Mat& laserOff) {
  cv::Mat on, off;
  laserOn.convertTo(on, CV_32F);
  laserOff.convertTo(off, CV_32F);
  return on - off;
}

}  // namespace pipescan::sim::testing
