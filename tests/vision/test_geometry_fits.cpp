#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "pipescan/vision/circle_fit.h"
#include "pipescan/vision/laser_plane_estimator.h"
#include "pipescan/vision/row_stereo_matcher.h"

using namespace pipescan::vision;

TEST_CASE("the robust circle fit ignores a fifth of gross outliers", "[vision][fit]") {
  std::mt19937 random(5);
  std::normal_distribution<float> noise(0.0f, 0.3f);
  const std::size_t n = 1000;
  std::vector<float> x(n), y(n), weights(n), scratch(n);
  std::vector<unsigned char> use(n, 1);
  for (std::size_t i = 0; i < n; ++i) {
    const double angle = 2.0 * std::numbers::pi * static_cast<double>(i) / n;
    double radius = 200.0;
    // A water line: the bottom fifth lies on a chord, far inside the circle.
    if (i > 400 && i < 600)
      radius =
          200.0 * std::cos(std::numbers::pi / 5.0) / std::abs(std::cos(angle - std::numbers::pi));
    x[i] = static_cast<float>(50.0 + radius * std::sin(angle)) + noise(random);
    y[i] = static_cast<float>(-30.0 - radius * std::cos(angle)) + noise(random);
  }
  const Circle2 circle =
      fitCircleRobust(x.data(), y.data(), use.data(), n, 0.1, weights.data(), scratch.data());
  REQUIRE(circle.valid);
  // 800 good points with 0.3 px noise: the centre is known to ~0.02; 0.1 leaves room.
  CHECK(circle.centre.x() == Approx(50.0).margin(0.1));
  CHECK(circle.centre.y() == Approx(-30.0).margin(0.1));
  CHECK(circle.radius == Approx(200.0).margin(0.1));
}

TEST_CASE("row matching picks the crossing on the same side at the predicted disparity",
          "[vision][stereo]") {
  const int n = 2000;
  RectifiedRing right;
  right.resize(n);
  const float cx = 500.0f, cy = 360.0f, radius = 280.0f;
  for (int i = 0; i < n; ++i) {
    const float angle = 2.0f * std::numbers::pi_v<float> * static_cast<float>(i) / n;
    right.pointPx[static_cast<std::size_t>(i)] = {cx + radius * std::sin(angle),
                                                  cy - radius * std::cos(angle)};
    right.sigmaPx[static_cast<std::size_t>(i)] = 0.05f;
    right.valid[static_cast<std::size_t>(i)] = 1;
  }
  right.centrePx = {cx, cy};
  RowStereoMatcher matcher(n, -360, 1080, StereoMatchOptions{});
  matcher.indexRight(right);
  const float disparity = 110.0f;
  // A left point at 60 degrees from the top on the right side of its ring.
  const float angle = std::numbers::pi_v<float> / 3.0f;
  const Eigen::Vector2f left(cx + disparity + radius * std::sin(angle),
                             cy - radius * std::cos(angle));
  const StereoMatch match = matcher.match(left, 0.05f, cx + disparity, disparity);
  REQUIRE(match.found);
  CHECK(match.wellConditioned);
  CHECK(left.x() - match.xRightPx == Approx(disparity).margin(0.01));
  // sigma_d = sqrt(2) * 0.05 / sin(angle to the row) = 0.0707 / sin(60°)
  CHECK(match.sigmaDisparityPx == Approx(0.0707f / std::sin(angle)).epsilon(0.05));
  // The same row's other crossing is on the left side: a left-side query must land there.
  const Eigen::Vector2f leftSide(cx + disparity - radius * std::sin(angle), left.y());
  const StereoMatch other = matcher.match(leftSide, 0.05f, cx + disparity, disparity);
  REQUIRE(other.found);
  CHECK(leftSide.x() - other.xRightPx == Approx(disparity).margin(0.01));
  // Near the top the stripe runs along the row: found but flagged ill-conditioned.
  const Eigen::Vector2f top(cx + disparity + radius * std::sin(0.02f),
                            cy - radius * std::cos(0.02f));
  const StereoMatch flat = matcher.match(top, 0.05f, cx + disparity, disparity);
  CHECK_FALSE(flat.wellConditioned);
}

TEST_CASE("gaps in the right ring are not bridged", "[vision][stereo]") {
  const int n = 1000;
  RectifiedRing right;
  right.resize(n);
  for (int i = 0; i < n; ++i) {
    const float angle = 2.0f * std::numbers::pi_v<float> * static_cast<float>(i) / n;
    right.pointPx[static_cast<std::size_t>(i)] = {400.0f + 280.0f * std::sin(angle),
                                                  360.0f - 280.0f * std::cos(angle)};
    right.sigmaPx[static_cast<std::size_t>(i)] = 0.05f;
    // Rays 230..270 (around 3 o'clock) saw nothing.
    right.valid[static_cast<std::size_t>(i)] = (i >= 230 && i <= 270) ? 0 : 1;
  }
  right.centrePx = {400.0f, 360.0f};
  RowStereoMatcher matcher(n, -360, 1080, StereoMatchOptions{});
  matcher.indexRight(right);
  const Eigen::Vector2f atGap(400.0f + 100.0f + 280.0f, 360.0f);
  CHECK_FALSE(matcher.match(atGap, 0.05f, 500.0f, 100.0f).found);
}

TEST_CASE("the laser plane is estimated from noisy points with outliers", "[vision][plane]") {
  std::mt19937 random(11);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  const Eigen::Vector3d normal = Eigen::Vector3d(0.01, -0.008, 1.0).normalized();
  const double offset = -300.0;
  LaserPlaneEstimator estimator(4000, PlaneEstimatorOptions{});
  for (int frame = 0; frame < 20; ++frame) {
    estimator.beginFrame();
    for (int i = 0; i < 3000; ++i) {
      const double angle = 2.0 * std::numbers::pi * i / 3000.0;
      Eigen::Vector3d p(150.0 * std::sin(angle), -150.0 * std::cos(angle), 0.0);
      p.z() = -(offset + normal.x() * p.x() + normal.y() * p.y()) / normal.z();
      const float sigma = 0.3f;
      Eigen::Vector3f noisy = p.cast<float>() + Eigen::Vector3f(0, 0, sigma * noise(random));
      if (i % 10 == 0) noisy.z() += 25.0f;  // 10 % wrong matches
      estimator.addPoint(noisy, sigma);
    }
    REQUIRE(estimator.endFrame());
  }
  REQUIRE(estimator.plane());
  const auto& plane = *estimator.plane();
  // 2700 inliers per frame with 0.3 mm noise: offset known to 0.006 mm per frame.
  CHECK(plane.offset == Approx(offset).margin(0.05));
  CHECK(plane.normal.dot(normal) > std::cos(0.02 * std::numbers::pi / 180.0));
  CHECK(estimator.offsetSigmaMm() < 0.02);
  CHECK(estimator.rmsResidualMm() == Approx(0.3).epsilon(0.15));
}
