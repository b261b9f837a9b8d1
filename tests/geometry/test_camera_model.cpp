#include <random>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/calib3d.hpp>

#include "pipescan/geometry/camera_model.h"

using pipescan::geometry::CameraModel;

namespace {

// A wide IR lens like the simulated rig's: strong barrel distortion and some decentring.
CameraModel wideLens() {
  CameraModel camera;
  camera.widthPx = 1280;
  camera.heightPx = 720;
  camera.fx = 560.0;
  camera.fy = 558.0;
  camera.cx = 641.3;
  camera.cy = 359.2;
  camera.distortion = {-0.12, 0.02, 0.0006, -0.0004, -0.002};
  return camera;
}

cv::Mat intrinsics(const CameraModel& camera) {
  return (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
}

cv::Mat distortion(const CameraModel& camera) {
  const auto& d = camera.distortion;
  return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
}

}  // namespace

TEST_CASE("projection matches cv::projectPoints", "[geometry][camera]") {
  const CameraModel camera = wideLens();
  std::mt19937 random(7);
  std::uniform_real_distribution<double> lateral(-1.1, 1.1);
  std::vector<cv::Point3d> points;
  for (int i = 0; i < 500; ++i) {
    const double z = 100.0 + 400.0 * (i % 7) / 7.0;
    points.emplace_back(lateral(random) * z, 0.6 * lateral(random) * z, z);
  }
  std::vector<cv::Point2d> expected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), intrinsics(camera),
                    distortion(camera), expected);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d pixel = camera.project({points[i].x, points[i].y, points[i].z});
    CHECK(pixel.x() == Approx(expected[i].x).margin(1e-9));
    CHECK(pixel.y() == Approx(expected[i].y).margin(1e-9));
  }
}

TEST_CASE("undistortion inverts the lens model to 1e-4 px over the whole image",
          "[geometry][camera]") {
  const CameraModel camera = wideLens();
  double worstPx = 0.0;
  for (int v = 0; v < camera.heightPx; v += 8) {
    for (int u = 0; u < camera.widthPx; u += 8) {
      const Eigen::Vector2d pixel(u, v);
      const auto normalized = camera.unproject(pixel);
      REQUIRE(normalized.has_value());
      const Eigen::Vector2d back = camera.normalizedToPixel(camera.distort(*normalized));
      worstPx = std::max(worstPx, (back - pixel).norm());
    }
  }
  CHECK(worstPx < 1e-4);
}

TEST_CASE("undistortion agrees with cv::undistortPoints where OpenCV converges",
          "[geometry][camera]") {
  const CameraModel camera = wideLens();
  std::vector<cv::Point2d> pixels;
  for (int v = 40; v < camera.heightPx; v += 64) {
    for (int u = 40; u < camera.widthPx; u += 64) pixels.emplace_back(u, v);
  }
  std::vector<cv::Point2d> expected;
  // Many iterations so that OpenCV's fixed-point iteration reaches its own limit.
  cv::undistortPoints(
      pixels, expected, intrinsics(camera), distortion(camera), cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 500, 1e-14));
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const auto normalized = camera.unproject({pixels[i].x, pixels[i].y});
    REQUIRE(normalized.has_value());
    // 1e-4 px expressed in normalised units.
    CHECK(normalized->x() == Approx(expected[i].x).margin(1e-4 / camera.fx));
    CHECK(normalized->y() == Approx(expected[i].y).margin(1e-4 / camera.fy));
  }
}

TEST_CASE("seeded undistortion converges to the same answer", "[geometry][camera]") {
  const CameraModel camera = wideLens();
  const Eigen::Vector2d pixel(1200.0, 700.0);
  const auto exact = camera.unproject(pixel);
  REQUIRE(exact);
  const auto seeded = camera.undistort(camera.pixelToNormalized(pixel), *exact * 1.01);
  REQUIRE(seeded);
  CHECK((*seeded - *exact).norm() < 1e-12);
}

TEST_CASE("undistortion refuses where the lens model folds back", "[geometry][camera]") {
  CameraModel camera = wideLens();
  camera.distortion = {-0.6, 0.0, 0.0, 0.0, 0.0};
  // distort(r) = r (1 - 0.6 r^2) peaks at r = 0.745 with value 0.497: nothing maps beyond it.
  CHECK_FALSE(camera.undistort({0.6, 0.0}).has_value());
  CHECK(camera.undistort({0.3, 0.0}).has_value());
}
