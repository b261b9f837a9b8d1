#include <random>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include "map/synthetic_pipe.h"
#include "pipescan/map/deviation_map.h"
#include "pipescan/map/profile_series.h"
#include "pipescan/report/map_images.h"
#include "pipescan/report/profile_plot.h"
#include "report/scan_run.h"

using pipescan::report::deviationColour;
using pipescan::report::MapImageOptions;

namespace {

// A map of 0..300 mm with a 3 mm cavity and a 3 mm protrusion, and no rings 220..260 mm.
pipescan::map::DeviationMap sampleMap() {
  pipescan::testing::SyntheticPipe pipe;
  pipe.defects = {pipescan::testing::plate(50.0, 40.0, 90.0, 60.0, 3.0, pipe.radiusMm),
                  pipescan::testing::plate(120.0, 40.0, 270.0, 60.0, -3.0, pipe.radiusMm)};
  pipescan::testing::RingSampling sampling;
  sampling.points = 720;
  std::mt19937 random(4);
  pipescan::map::DeviationMap map{pipescan::map::DeviationMapOptions{}};
  for (double d = 0.0; d <= 300.0; d += 1.0) {
    if (d > 220.0 && d < 260.0) continue;
    auto ring = pipescan::testing::sampleRing(pipe, d, sampling, random);
    pipescan::testing::paintRing(ring);
    map.addRing(ring);
  }
  map.finish();
  return map;
}

cv::Vec3b at(const cv::Mat& image, const cv::Point2d& p) {
  return image.at<cv::Vec3b>(static_cast<int>(p.y), static_cast<int>(p.x));
}

}  // namespace

TEST_CASE("the diverging scale is white at zero, red for cavities, blue for protrusions",
          "[report][pictures]") {
  const cv::Vec3b zero = deviationColour(0.0, 5.0);
  CHECK(zero == cv::Vec3b(247, 247, 247));
  const cv::Vec3b cavity = deviationColour(5.0, 5.0);
  CHECK(cavity == cv::Vec3b(31, 0, 103));       // BGR of #67001f
  CHECK(deviationColour(50.0, 5.0) == cavity);  // saturates
  CHECK(deviationColour(-5.0, 5.0) == cv::Vec3b(97, 48, 5));
  for (double v = 0.5; v <= 5.0; v += 0.5) {
    const cv::Vec3b plus = deviationColour(v, 5.0);
    const cv::Vec3b minus = deviationColour(-v, 5.0);
    CHECK(plus[2] > plus[0]);    // red over blue
    CHECK(minus[0] > minus[2]);  // blue over red
  }
}

TEST_CASE("heatmap.png shows cavities red, protrusions blue, no data grey", "[report][pictures]") {
  const auto map = sampleMap();
  REQUIRE(map.defects().size() == 2);
  const MapImageOptions options;
  const cv::Mat image =
      pipescan::report::renderHeatmap(map.overview(), map.defects(), 1.0, options);
  const auto layout = pipescan::report::unrolledLayout(map.overview(), options);
  CHECK(image.cols > layout.plot.x + layout.plot.width);
  CHECK(image.rows > layout.plot.y + layout.plot.height);
  // Automatic scale: the 99.9th percentile of |deviation| is the defects' 3 mm plus noise (they
  // cover 2 % of the wall), above twice the 1 mm threshold: rounded up to a whole 1 mm step.
  CHECK(pipescan::report::heatmapRangeMm(map.overview(), 1.0, options) == 4.0);
  MapImageOptions fixed;
  fixed.colourRangeMm = 2.0;
  CHECK(pipescan::report::heatmapRangeMm(map.overview(), 1.0, fixed) == 2.0);
  const cv::Vec3b cavity = at(image, layout.pixelOf(90.0, 70.0));
  CHECK(static_cast<int>(cavity[2]) > static_cast<int>(cavity[0]) + 60);
  const cv::Vec3b protrusion = at(image, layout.pixelOf(270.0, 140.0));
  CHECK(static_cast<int>(protrusion[0]) > static_cast<int>(protrusion[2]) + 60);
  const cv::Vec3b clean = at(image, layout.pixelOf(0.0 + 10.0, 180.0));
  CHECK(clean[0] > 200);
  CHECK(clean[1] > 200);
  CHECK(clean[2] > 200);
  const cv::Vec3b gap = at(image, layout.pixelOf(180.0, 240.0));
  CHECK(gap == cv::Vec3b(150, 150, 150));
  // Each defect is outlined: a black edge pixel just outside the cavity's left side.
  const cv::Point2d edge = layout.pixelOf(map.defects()[0].clockFromDeg, 70.0);
  bool black = false;
  for (int dx = -3; dx <= 1; ++dx) {
    black = black || at(image, {edge.x + dx, edge.y}) == cv::Vec3b(0, 0, 0);
  }
  CHECK(black);
}

TEST_CASE("texture.png shows the wall's colour on the same axes", "[report][pictures]") {
  const auto map = sampleMap();
  const MapImageOptions options;
  const cv::Mat image = pipescan::report::renderTexture(map.overview(), options);
  const auto layout = pipescan::report::unrolledLayout(map.overview(), options);
  // paintRing: red = 140 + 100 sin(clock) at 3 o'clock, no colour at 6 o'clock.
  const cv::Vec3b right = at(image, layout.pixelOf(90.0, 30.0));
  CHECK(std::abs(static_cast<int>(right[2]) - 240) <= 3);
  CHECK(at(image, layout.pixelOf(180.0, 30.0)) == cv::Vec3b(150, 150, 150));
}

TEST_CASE("profile.png plots diameter and ovality, with or without data", "[report][pictures]") {
  pipescan::map::ProfileSeries series;
  pipescan::profile::RingScan ring;
  ring.valid = true;
  for (int i = 0; i < 500; ++i) {
    ring.distanceMm = i;
    ring.diameterMm = 300.0 + 0.5 * std::sin(i / 40.0);
    ring.minDiameterMm = ring.diameterMm - 1.0;
    ring.maxDiameterMm = ring.diameterMm + 1.2;
    ring.ovalityPct = 0.4;
    series.addRing(ring);
  }
  const cv::Mat plot = pipescan::report::renderProfilePlot(series.bins(), 300.0);
  CHECK(plot.cols == 1000);
  CHECK(plot.rows == 640);
  // The mean diameter line (dark blue) and the ovality line (orange) are drawn.
  int blue = 0;
  int orange = 0;
  for (int y = 0; y < plot.rows; ++y) {
    for (int x = 0; x < plot.cols; ++x) {
      const cv::Vec3b p = plot.at<cv::Vec3b>(y, x);
      blue += p == cv::Vec3b(160, 80, 20) ? 1 : 0;
      orange += p == cv::Vec3b(20, 120, 230) ? 1 : 0;
    }
  }
  CHECK(blue > 500);
  CHECK(orange > 500);
  const cv::Mat empty = pipescan::report::renderProfilePlot({}, std::nullopt);
  CHECK(empty.cols == 1000);
}
