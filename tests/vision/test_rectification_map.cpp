// vision::RectificationMap: the lookup table that rectifies every stripe point of the stereo
// stage. Checked against OpenCV (cv::stereoRectify for the rectifying rotation and projection,
// cv::undistortPoints for the undistortion) on the simulator's two rigs, whose lenses are the
// crawler's: 1280x720 IR pairs, f = 560 px and f = 400 px, with strong barrel distortion.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "pipescan/geometry/camera_model.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/geometry/stereo_rectification.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/vision/rectification_map.h"

using pipescan::geometry::CameraModel;
using pipescan::geometry::Rig;
using pipescan::geometry::StereoRectification;
using pipescan::vision::RectificationMap;
using pipescan::vision::StereoSide;

namespace {

// What the rectification is for: at the wall (Z ~ 300 mm, B = 60 mm, f = 560 px) the disparity
// is f B / Z ~ 110 px, so a rectified column off by 0.01 px moves the stereo range by 1e-4 of
// itself, about 0.013 mm of radius: just below the per-point radial RMSE the accuracy tests
// measure on the 300 mm scenarios (0.016-0.019 mm, README). So 0.01 px is the most the table
// may add anywhere in the image.
constexpr double kRequiredAccuracyPx = 0.01;

// OpenCV's reference is iterated until it maps back onto its raw pixel to this (checked).
constexpr double kReferenceResidualPx = 1e-6;

// CameraModel::undistort converges to 1e-12 in normalised units: about 1e-9 px.
constexpr double kExactPx = 1e-8;

// One camera of a rig as OpenCV rectifies it.
struct Side {
  const CameraModel& camera;
  StereoSide side;
  cv::Mat rotation;    // R1 or R2 of cv::stereoRectify
  cv::Mat projection;  // P1 or P2
};

cv::Mat intrinsics(const CameraModel& camera) {
  return (cv::Mat_<double>(3, 3) << camera.fx, 0.0, camera.cx, 0.0, camera.fy, camera.cy, 0.0, 0.0,
          1.0);
}

cv::Mat distortion(const CameraModel& camera) {
  const auto& d = camera.distortion;
  return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
}

// `side` of `rig` as cv::stereoRectify defines it (zero disparity at infinity, alpha -1, the raw
// image size: what StereoRectification documents), computed here on its own.
Side opencvSide(const Rig& rig, StereoSide side) {
  cv::Mat rotation;
  cv::Mat translation;
  cv::eigen2cv(rig.rightFromLeft.rotation, rotation);
  cv::eigen2cv(Eigen::Vector3d(rig.rightFromLeft.translation), translation);
  cv::Mat r1, r2, p1, p2, q;
  cv::stereoRectify(intrinsics(rig.left), distortion(rig.left), intrinsics(rig.right),
                    distortion(rig.right), cv::Size(rig.left.widthPx, rig.left.heightPx), rotation,
                    translation, r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY, -1.0);
  if (side == StereoSide::Left) return {rig.left, side, r1, p1};
  return {rig.right, side, r2, p2};
}

// Raw pixels -> rectified pixels by OpenCV, iterated to convergence (its default of five
// fixed-point iterations is far from converged at these corners). Every result is mapped back
// to the raw image with cv::projectPoints, so the reference is known to be right.
std::vector<Eigen::Vector2d> opencvRectified(const Side& side,
                                             const std::vector<Eigen::Vector2d>& raw) {
  std::vector<cv::Point2d> source;
  source.reserve(raw.size());
  for (const Eigen::Vector2d& pixel : raw) source.emplace_back(pixel.x(), pixel.y());
  const cv::Mat camera = intrinsics(side.camera);
  const cv::Mat lens = distortion(side.camera);
  std::vector<cv::Point2d> rectified;
  cv::undistortPoints(
      source, rectified, camera, lens, side.rotation, side.projection,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 5000, 1e-9));
  // Back: rectified pixel -> ray in the rectified frame -> ray in the camera -> raw pixel.
  const cv::Mat cameraFromRect = side.rotation.t() * side.projection.colRange(0, 3).inv();
  std::vector<cv::Point3d> rays;
  rays.reserve(rectified.size());
  for (const cv::Point2d& point : rectified) {
    const cv::Mat ray = cameraFromRect * (cv::Mat_<double>(3, 1) << point.x, point.y, 1.0);
    rays.emplace_back(ray.at<double>(0), ray.at<double>(1), ray.at<double>(2));
  }
  std::vector<cv::Point2d> back;
  cv::projectPoints(rays, cv::Vec3d::all(0.0), cv::Vec3d::all(0.0), camera, lens, back);
  std::vector<Eigen::Vector2d> out;
  out.reserve(raw.size());
  double worstResidual = 0.0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    worstResidual =
        std::max(worstResidual, std::hypot(back[i].x - raw[i].x(), back[i].y - raw[i].y()));
    out.emplace_back(rectified[i].x, rectified[i].y);
  }
  INFO("OpenCV reference residual " << worstResidual << " px");
  REQUIRE(worstResidual < kReferenceResidualPx);
  return out;
}

// Bilinear interpolation on a grid of step h errs by at most h^2/8 (|f_xx| + |f_yy|) in a cell
// (it reproduces the mixed term exactly). The second derivatives are measured as second
// differences of OpenCV's mapping on a 2-px grid over the image and a node beyond it; the
// largest over the image bounds every cell.
double interpolationBoundPx(const Side& side, int stepPx) {
  constexpr int kProbe = 2;
  const int columns = (side.camera.widthPx - 1) / kProbe + 4;
  const int rows = (side.camera.heightPx - 1) / kProbe + 4;
  std::vector<Eigen::Vector2d> nodes;
  for (int row = 0; row < rows; ++row) {
    for (int column = 0; column < columns; ++column) {
      nodes.emplace_back((column - 1) * kProbe, (row - 1) * kProbe);
    }
  }
  const std::vector<Eigen::Vector2d> mapped = opencvRectified(side, nodes);
  auto at = [&](int column, int row) {
    return mapped[static_cast<std::size_t>(row * columns + column)];
  };
  double largest = 0.0;  // max of |f_xx| + |f_yy|, 1/px
  for (int row = 1; row + 1 < rows; ++row) {
    for (int column = 1; column + 1 < columns; ++column) {
      const Eigen::Vector2d twice = 2.0 * at(column, row);
      const double d2x = (at(column + 1, row) - twice + at(column - 1, row)).norm();
      const double d2y = (at(column, row + 1) - twice + at(column, row - 1)).norm();
      largest = std::max(largest, (d2x + d2y) / (kProbe * kProbe));
    }
  }
  return stepPx * stepPx * largest / 8.0;
}

// The table holds rectified - raw in float and interpolates in float: a few roundings of the
// largest offset. Finding the cell (x times the float 1/step) is exact for power-of-two steps;
// otherwise it moves the looked-up position by up to x * epsilon, which moves the offset by
// that times its slope |J - I| <= |J| + 1. The raw coordinate is a float in and out: exact.
double floatRoundingPx(int stepPx, const CameraModel& camera,
                       const std::vector<Eigen::Vector2d>& raw,
                       const std::vector<Eigen::Vector2d>& rectified, double largestSlope) {
  double largestOffset = 0.0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    largestOffset = std::max(largestOffset, (rectified[i] - raw[i]).norm());
  }
  const double epsilon = static_cast<double>(std::numeric_limits<float>::epsilon());
  const bool exactCells = (stepPx & (stepPx - 1)) == 0;
  const double cellShift =
      exactCells ? 0.0 : std::max(camera.widthPx, camera.heightPx) * epsilon * (largestSlope + 1.0);
  return 4.0 * largestOffset * epsilon + cellShift;
}

// d(rectified)/d(raw) at `pixel`, by central differences of the exact mapping.
Eigen::Matrix2d jacobianAt(const RectificationMap& map, const Eigen::Vector2d& pixel) {
  constexpr double kDelta = 0.5;
  Eigen::Matrix2d jacobian;
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::Vector2d delta = Eigen::Vector2d::Unit(axis) * kDelta;
    Eigen::Vector2d plus;
    Eigen::Vector2d minus;
    REQUIRE(map.rectifyExact(pixel + delta, plus));
    REQUIRE(map.rectifyExact(pixel - delta, minus));
    jacobian.col(axis) = (plus - minus) / (2.0 * kDelta);
  }
  return jacobian;
}

// Smallest and largest singular value of a 2x2 matrix.
std::pair<double, double> singularValues(const Eigen::Matrix2d& matrix) {
  const Eigen::Vector2d squared =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(matrix.transpose() * matrix).eigenvalues();
  return {std::sqrt(std::max(squared.minCoeff(), 0.0)), std::sqrt(squared.maxCoeff())};
}

// The largest singular value of the mapping's Jacobian over `pixels` (its largest stretch).
double largestSlopeOver(const RectificationMap& map, const std::vector<Eigen::Vector2d>& pixels) {
  double largest = 0.0;
  for (const Eigen::Vector2d& pixel : pixels) {
    largest = std::max(largest, singularValues(jacobianAt(map, pixel)).second);
  }
  return largest;
}

// Raw pixels covering the image at fractional positions that fall anywhere in the table's
// cells, plus the four corners and the last column and row exactly. Floats, as the stereo stage
// passes them.
std::vector<Eigen::Vector2d> imagePixels(const CameraModel& camera) {
  const float right = static_cast<float>(camera.widthPx - 1);
  const float bottom = static_cast<float>(camera.heightPx - 1);
  std::vector<Eigen::Vector2d> pixels;
  for (float y = 0.0f; y <= bottom; y += 3.37f) {
    for (float x = 0.0f; x <= right; x += 4.71f) pixels.emplace_back(x, y);
    pixels.emplace_back(right, y);
  }
  for (float x = 0.0f; x <= right; x += 4.71f) pixels.emplace_back(x, bottom);
  pixels.emplace_back(right, bottom);
  return pixels;
}

const char* sideName(StereoSide side) {
  return side == StereoSide::Left ? "left" : "right";
}

}  // namespace

TEST_CASE(
    "the rectification table agrees with OpenCV's undistortion and stereoRectify over the "
    "whole image, corners included",
    "[vision][rectification]") {
  const std::string rigName = GENERATE(as<std::string>{}, "standard_300", "wide_600");
  const StereoSide sideKind = GENERATE(StereoSide::Left, StereoSide::Right);
  const int step = GENERATE(1, 2, 3, 4);
  INFO(rigName << " " << sideName(sideKind) << ", grid step " << step << " px");
  const Rig rig = pipescan::sim::makeRig(rigName);
  const Side side = opencvSide(rig, sideKind);
  const RectificationMap map(side.camera, StereoRectification(rig), sideKind, step);
  const std::vector<Eigen::Vector2d> raw = imagePixels(side.camera);
  const std::vector<Eigen::Vector2d> reference = opencvRectified(side, raw);

  const double largestSlope = largestSlopeOver(map, raw);
  const double bound = interpolationBoundPx(side, step);
  const double tolerance = bound +
                           floatRoundingPx(step, side.camera, raw, reference, largestSlope) +
                           largestSlope * kReferenceResidualPx;
  INFO("derived bound " << bound << " px, tolerance " << tolerance << " px");
  // The scan core's 2-px grid, and the finer one, are within what stereo needs (measured worst:
  // 0.0089 px, standard_300's right camera at its right corners, bound 0.0093 px). Coarser
  // grids are held to their own bound only: 3 px already reaches 0.018 px there.
  if (step <= 2) CHECK(tolerance < kRequiredAccuracyPx);
  double worst = 0.0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    Eigen::Vector2d rectified;
    REQUIRE(map.rectify(static_cast<float>(raw[i].x()), static_cast<float>(raw[i].y()), rectified));
    worst = std::max(worst, (rectified - reference[i]).norm());
  }
  INFO("worst difference " << worst << " px");
  CHECK(worst <= tolerance);
}

TEST_CASE("the exact mapping is OpenCV's to the reference's own precision",
          "[vision][rectification]") {
  const std::string rigName = GENERATE(as<std::string>{}, "standard_300", "wide_600");
  const StereoSide sideKind = GENERATE(StereoSide::Left, StereoSide::Right);
  INFO(rigName << " " << sideName(sideKind));
  const Rig rig = pipescan::sim::makeRig(rigName);
  const Side side = opencvSide(rig, sideKind);
  const RectificationMap map(side.camera, StereoRectification(rig), sideKind);
  const std::vector<Eigen::Vector2d> raw = imagePixels(side.camera);
  const std::vector<Eigen::Vector2d> reference = opencvRectified(side, raw);
  double worstRatio = 0.0;  // difference / what the reference's residual allows there
  for (std::size_t i = 0; i < raw.size(); ++i) {
    Eigen::Vector2d rectified;
    REQUIRE(map.rectifyExact(raw[i], rectified));
    const double allowed =
        singularValues(jacobianAt(map, raw[i])).second * kReferenceResidualPx + kExactPx;
    worstRatio = std::max(worstRatio, (rectified - reference[i]).norm() / allowed);
  }
  CHECK(worstRatio <= 1.0);
}

TEST_CASE("a rectified stripe point unrectifies onto the ray of its raw pixel",
          "[vision][rectification]") {
  // What the stereo stage does with every left point: rectify by the table, then
  // unrectifyLeft() to the ray that is triangulated or intersected with the laser plane.
  // Projected back into the raw image through the lens model, that ray must hit the pixel it
  // came from: exactly for rectifyExact(), and for the table within its rectified error carried
  // back through the mapping's local Jacobian (divided by its smallest singular value).
  const std::string rigName = GENERATE(as<std::string>{}, "standard_300", "wide_600");
  const StereoSide sideKind = GENERATE(StereoSide::Left, StereoSide::Right);
  INFO(rigName << " " << sideName(sideKind));
  const Rig rig = pipescan::sim::makeRig(rigName);
  const Side side = opencvSide(rig, sideKind);
  const StereoRectification rectification(rig);
  const RectificationMap map(side.camera, rectification, sideKind);
  auto unrectify = [&](const Eigen::Vector2d& rectified) {
    const Eigen::Vector2d normalized = sideKind == StereoSide::Left
                                           ? rectification.unrectifyLeft(rectified)
                                           : rectification.unrectifyRight(rectified);
    return side.camera.normalizedToPixel(side.camera.distort(normalized));
  };
  const std::vector<Eigen::Vector2d> raw = imagePixels(side.camera);
  const std::vector<Eigen::Vector2d> reference = opencvRectified(side, raw);
  const double tableTolerance =
      interpolationBoundPx(side, 2) +
      floatRoundingPx(2, side.camera, raw, reference, largestSlopeOver(map, raw));
  double worstExact = 0.0;
  double worstTableRatio = 0.0;  // raw-image error / what the table's error allows there
  for (const Eigen::Vector2d& pixel : raw) {
    Eigen::Vector2d exact;
    REQUIRE(map.rectifyExact(pixel, exact));
    worstExact = std::max(worstExact, (unrectify(exact) - pixel).norm());
    Eigen::Vector2d tabled;
    REQUIRE(map.rectify(static_cast<float>(pixel.x()), static_cast<float>(pixel.y()), tabled));
    const double allowed = tableTolerance / singularValues(jacobianAt(map, pixel)).first + kExactPx;
    worstTableRatio = std::max(worstTableRatio, (unrectify(tabled) - pixel).norm() / allowed);
  }
  CHECK(worstExact < kExactPx);
  CHECK(worstTableRatio <= 1.0);
}

TEST_CASE("pixels left of or above the image, far beyond it, or not numbers are refused",
          "[vision][rectification]") {
  const int step = GENERATE(1, 2, 3, 4, 16);
  INFO("grid step " << step << " px");
  const Rig rig = pipescan::sim::makeRig("standard_300");
  const RectificationMap map(rig.left, StereoRectification(rig), StereoSide::Left, step);
  const float width = static_cast<float>(rig.left.widthPx);
  const float height = static_cast<float>(rig.left.heightPx);
  const float beyond = static_cast<float>(step);  // past the node beyond the last pixel
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float infinity = std::numeric_limits<float>::infinity();
  const Eigen::Vector2d untouched(-7.0, -7.0);
  Eigen::Vector2d rectified = untouched;
  for (const auto& [x, y] : std::vector<std::pair<float, float>>{{-1e-3f, 100.0f},
                                                                 {100.0f, -1e-3f},
                                                                 {-0.5f, -0.5f},
                                                                 {-200.0f, 300.0f},
                                                                 {width + beyond, 300.0f},
                                                                 {600.0f, height + beyond},
                                                                 {4.0f * width, 4.0f * height},
                                                                 {nan, 300.0f},
                                                                 {600.0f, nan},
                                                                 {infinity, 300.0f},
                                                                 {600.0f, -infinity}}) {
    INFO("pixel (" << x << ", " << y << ")");
    CHECK_FALSE(map.rectify(x, y, rectified));
  }
  // A refused pixel leaves the output as it was: nothing undefined is passed on.
  CHECK(rectified == untouched);
}

TEST_CASE("no pixel that the table accepts is extrapolated, even past the last column or row",
          "[vision][rectification]") {
  // The table keeps one node beyond the last pixel so that every pixel has four neighbours;
  // whatever it accepts out there must still be the exact mapping interpolated, not a guess.
  const int step = GENERATE(2, 3, 6);
  INFO("grid step " << step << " px");
  const Rig rig = pipescan::sim::makeRig("wide_600");
  const Side side = opencvSide(rig, StereoSide::Left);
  const RectificationMap map(rig.left, StereoRectification(rig), StereoSide::Left, step);
  const float right = static_cast<float>(rig.left.widthPx - 1);
  const float bottom = static_cast<float>(rig.left.heightPx - 1);
  std::vector<Eigen::Vector2d> probes;
  for (float offset = 0.0f; offset < static_cast<float>(step) + 1.0f; offset += 0.125f) {
    probes.emplace_back(right + offset, 37.25);
    probes.emplace_back(611.0, bottom + offset);
    probes.emplace_back(right + offset, bottom + offset);
  }
  const std::vector<Eigen::Vector2d> reference = opencvRectified(side, probes);
  const double largestSlope = largestSlopeOver(map, probes);
  const double tolerance = interpolationBoundPx(side, step) +
                           floatRoundingPx(step, rig.left, probes, reference, largestSlope) +
                           largestSlope * kReferenceResidualPx;
  int accepted = 0;
  for (std::size_t i = 0; i < probes.size(); ++i) {
    Eigen::Vector2d rectified;
    if (!map.rectify(static_cast<float>(probes[i].x()), static_cast<float>(probes[i].y()),
                     rectified)) {
      continue;
    }
    ++accepted;
    INFO("pixel (" << probes[i].x() << ", " << probes[i].y() << ")");
    CHECK((rectified - reference[i]).norm() <= tolerance);
  }
  CHECK(accepted >= 3);  // at least the last column, the last row and the corner pixel
}

TEST_CASE("a pixel just past the last column or row is refused, as CameraModel::contains says",
          "[vision][rectification]") {
  // The header promises false outside the image, and CameraModel::contains (pixel centres at
  // integers) ends the image at x = width - 1, y = height - 1. The table's last node lies beyond
  // that (x = width with the 2-px grid, up to step - 1 px further with steps that do not divide
  // width - 1: x = 1281 at step 3), which rectify() must not take for the image's edge.
  const Rig rig = pipescan::sim::makeRig("standard_300");
  const StereoRectification rectification(rig);
  const RectificationMap map(rig.left, rectification, StereoSide::Left);
  const RectificationMap coarse(rig.left, rectification, StereoSide::Left, 3);
  const float right = static_cast<float>(rig.left.widthPx - 1);
  const float bottom = static_cast<float>(rig.left.heightPx - 1);
  Eigen::Vector2d rectified;
  CHECK(map.rectify(right, bottom, rectified));
  CHECK_FALSE(map.rectify(right + 0.5f, 300.0f, rectified));
  CHECK_FALSE(map.rectify(600.0f, bottom + 0.5f, rectified));
  CHECK_FALSE(coarse.rectify(right + 1.5f, 300.0f, rectified));
}
