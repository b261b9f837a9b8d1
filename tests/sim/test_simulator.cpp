#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"
#include "sim_test_support.h"

using namespace pipescan;
using namespace pipescan::sim;
using pipescan::sim::testing::bilinear;
using pipescan::sim::testing::noiseFree;
using pipescan::sim::testing::ringNormal;

namespace {

struct StripeError {
  double meanPx = 0.0;
  double worstPx = 0.0;
  int points = 0;
};

// Centre of the laser stripe along the ring normal at each true ring point, found in the
// difference of a laser-on and a laser-off render (so the wall texture drops out) by the
// intensity centroid over +-6 px; compared with the point projected through the rig.
StripeError stripeError(const cv::Mat& laserOn, const cv::Mat& laserOff,
                        const std::vector<TrueRingPoint>& points, bool left) {
  cv::Mat on, off, difference;
  laserOn.convertTo(on, CV_32F);
  laserOff.convertTo(off, CV_32F);
  difference = on - off;
  std::vector<Eigen::Vector2d> pixels;
  for (const TrueRingPoint& p : points) pixels.push_back(left ? p.leftPixel : p.rightPixel);
  StripeError result;
  double sum = 0.0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const bool visible = left ? points[k].visibleLeft : points[k].visibleRight;
    if (!visible || std::abs(points[k].deviationMm) > 0.0) continue;
    const Eigen::Vector2d normal = ringNormal(pixels, k);
    double weight = 0.0;
    double moment = 0.0;
    for (double s = -6.0; s <= 6.0 + 1e-9; s += 0.05) {
      const Eigen::Vector2d at = pixels[k] + s * normal;
      const double value = std::max(0.0, bilinear(difference, at.x(), at.y()));
      weight += value;
      moment += value * s;
    }
    if (!(weight > 0.0)) continue;
    const double error = std::abs(moment / weight);
    sum += error;
    result.worstPx = std::max(result.worstPx, error);
    ++result.points;
  }
  result.meanPx = result.points > 0 ? sum / result.points : 1e9;
  return result;
}

}  // namespace

TEST_CASE("true ring points land on the rendered stripe centre in both IR images",
          "[sim][stripe]") {
  // Issue: within 0.05 px on average. The renderer integrates each pixel near the sheet
  // (supersampling) and blurs with a symmetric PSF, so the only bias left is the wall's
  // low-frequency IR reflectance under the stripe and perspective across it (both ~0.01 px).
  struct Case {
    const char* name;
    int supersample;
  };
  // The analytic pixel integration of every scenario's default, and the sub-ray reference.
  for (const Case& c : {Case{"clean_300", 1}, Case{"tilted_oval_300", 1}, Case{"corroded_600", 1},
                        Case{"clean_300", 3}}) {
    const char* name = c.name;
    ScenarioParams params = noiseFree(name);
    params.imaging.supersample = c.supersample;
    params.imaging.renderRgb = false;
    // Laser on at frame 7, off at frame 8; the robot creeps (3e-5 mm between the two frames),
    // so both renders see the same wall and the difference is the stripe alone.
    params.motion.speedMmPerS = 1e-3;
    params.harsh.laserOffFrames = {8};
    Simulator simulator(params);
    FrameSet on, off;
    simulator.render(7, on);
    simulator.render(8, off);
    const std::vector<TrueRingPoint> points = simulator.trueRingPoints(7, 720);
    const StripeError left = stripeError(on.left, off.left, points, true);
    const StripeError right = stripeError(on.right, off.right, points, false);
    std::printf(
        "stripe self-check %-16s S=%d left: mean %.4f px, worst %.4f px (%d points); right: "
        "mean %.4f px, worst %.4f px (%d points)\n",
        name, c.supersample, left.meanPx, left.worstPx, left.points, right.meanPx, right.worstPx,
        right.points);
    INFO(name);
    CHECK(left.points > 300);
    CHECK(right.points > 300);
    CHECK(left.meanPx < 0.05);
    CHECK(right.meanPx < 0.05);
    // Single points: the wall reflectance gradient can move one centroid by a few 0.01 px.
    CHECK(left.worstPx < 0.2);
    CHECK(right.worstPx < 0.2);
  }
}

namespace {

// Mean image profile across the ring (along its normal, -8..8 px in 0.5 px steps) over the
// visible true ring points, for a single-channel float image and the points' pixels.
std::vector<double> meanProfile(const cv::Mat& image, const std::vector<Eigen::Vector2d>& pixels,
                                const std::vector<bool>& use) {
  std::vector<double> profile(33, 0.0);
  int count = 0;
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    if (!use[k]) continue;
    const Eigen::Vector2d normal = ringNormal(pixels, k);
    for (int j = 0; j < 33; ++j) {
      const Eigen::Vector2d at = pixels[k] + (0.5 * j - 8.0) * normal;
      profile[static_cast<std::size_t>(j)] += bilinear(image, at.x(), at.y());
    }
    ++count;
  }
  for (double& value : profile) value /= std::max(count, 1);
  return profile;
}

// Height of the profile's centre above the mean of its outer parts (|offset| >= 6 px).
double centreBump(const std::vector<double>& profile) {
  double outer = 0.0;
  int n = 0;
  for (int j = 0; j < 33; ++j) {
    if (std::abs(0.5 * j - 8.0) >= 6.0) {
      outer += profile[static_cast<std::size_t>(j)];
      ++n;
    }
  }
  return profile[16] - outer / n;
}

}  // namespace

TEST_CASE("the colour image shows no laser", "[sim][rgb]") {
  ScenarioParams params = noiseFree("clean_300");
  ScenarioParams dark = params;
  dark.harsh.laserOffFrames = {4};
  Simulator simulator(params);
  Simulator laserOff(dark);
  FrameSet on, off;
  simulator.render(4, on);
  laserOff.render(4, off);
  REQUIRE(on.rgb.type() == CV_8UC3);
  // The IR images differ (the stripe), the colour images not at all.
  CHECK(cv::norm(on.left, off.left, cv::NORM_L1) > 1e5);
  CHECK(cv::norm(on.rgb, off.rgb, cv::NORM_INF) == 0.0);
  // And across the ring, averaged over its points, the colour shows no peak where the IR image
  // shows the stripe. Averaging 720 points leaves ~1 DN of wall texture.
  const geometry::Rig& rig = simulator.rig();
  const std::vector<TrueRingPoint> points = simulator.trueRingPoints(4, 720);
  std::vector<Eigen::Vector2d> rgbPixels;
  std::vector<Eigen::Vector2d> leftPixels;
  std::vector<bool> inRgb;
  std::vector<bool> inLeft;
  for (const TrueRingPoint& p : points) {
    const Eigen::Vector3d inCamera = rig.rgbFromLeft * p.inRigMm;
    const Eigen::Vector2d pixel = rig.rgb.project(inCamera);
    rgbPixels.push_back(pixel);
    inRgb.push_back(inCamera.z() > 0.0 && rig.rgb.contains(pixel, 10.0));
    leftPixels.push_back(p.leftPixel);
    inLeft.push_back(p.visibleLeft);
  }
  cv::Mat grey, leftFloat;
  cv::Mat bgr;
  on.rgb.convertTo(bgr, CV_32FC3);
  cv::transform(bgr, grey, cv::Matx13f(0.114f, 0.587f, 0.299f));
  on.left.convertTo(leftFloat, CV_32F);
  const double rgbBump = centreBump(meanProfile(grey, rgbPixels, inRgb));
  const double irBump = centreBump(meanProfile(leftFloat, leftPixels, inLeft));
  CHECK(std::count(inRgb.begin(), inRgb.end(), true) > 500);
  CHECK(irBump > 60.0);
  CHECK(std::abs(rgbBump) < 3.0);
}

TEST_CASE("frames are deterministic and independent of the rendering order", "[sim][render]") {
  ScenarioParams params = makeScenario("defects_300");
  Simulator first(params);
  Simulator second(params);
  FrameSet a5, a2, b2, b5;
  first.render(5, a5);
  first.render(2, a2);
  second.render(2, b2);
  second.render(5, b5);
  CHECK(cv::norm(a5.left, b5.left, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(a5.right, b5.right, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(a5.rgb, b5.rgb, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(a2.left, b2.left, cv::NORM_INF) == 0.0);
  CHECK(a5.encoderCounts == b5.encoderCounts);
  CHECK(a5.timestampNs == b5.timestampNs);
  // Rendering into the same FrameSet again reuses its pixel buffers.
  const std::uint8_t* buffer = a5.left.data;
  first.render(6, a5);
  CHECK(a5.left.data == buffer);
  CHECK(a5.index == 6);
  // Another seed gives other noise (and texture).
  params.seed = 2;
  Simulator other(params);
  FrameSet c5;
  other.render(5, c5);
  CHECK(cv::norm(b5.left, c5.left, cv::NORM_L1) > 1e5);
}

TEST_CASE("the harsh scenario hides the invert under water and drops the laser on listed frames",
          "[sim][harsh]") {
  const ScenarioParams params = makeScenario("harsh_300");
  REQUIRE(params.harsh.laserOffFrames.size() >= 2);
  Simulator simulator(params);
  const std::int64_t offFrame = params.harsh.laserOffFrames.front();
  CHECK_FALSE(simulator.truth(offFrame).laserOn);
  CHECK(simulator.truth(offFrame - 1).laserOn);
  FrameSet on, off;
  simulator.render(offFrame - 1, on);
  simulator.render(offFrame, off);
  const std::vector<TrueRingPoint> points = simulator.trueRingPoints(offFrame, 360);
  int underWater = 0;
  double onSum = 0.0;
  double offSum = 0.0;
  int visible = 0;
  for (const TrueRingPoint& p : points) {
    if (p.underWater) {
      ++underWater;
      CHECK_FALSE(p.visibleLeft);
      // 30 mm of water in a 300 mm pipe covers the invert between about 143 and 217 deg.
      CHECK(std::abs(p.clockDeg - 180.0) < 40.0);
      continue;
    }
    if (!p.visibleLeft) continue;
    ++visible;
    const int u = static_cast<int>(std::lround(p.leftPixel.x()));
    const int v = static_cast<int>(std::lround(p.leftPixel.y()));
    onSum += on.left.at<std::uint8_t>(v, u);
    offSum += off.left.at<std::uint8_t>(v, u);
  }
  CHECK(underWater > 30);
  CHECK(underWater < 80);
  REQUIRE(visible > 200);
  // The stripe (>= 90 DN peak) is there one frame before and gone in the listed frame.
  CHECK(onSum / visible - offSum / visible > 50.0);
}
