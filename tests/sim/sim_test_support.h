#pragma once

// Helpers shared by the sim module's tests.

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

}  // namespace pipescan::sim::testing
