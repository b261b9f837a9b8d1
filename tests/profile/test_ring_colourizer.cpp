#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "pipescan/common/frame_set.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/geometry/rigid_transform.h"
#include "pipescan/profile/ring_colourizer.h"
#include "pipescan/profile/ring_scan.h"
#include "pipescan/profile/scan_core.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"

using pipescan::geometry::CameraModel;
using pipescan::geometry::Rig;
using pipescan::profile::RingColourizer;
using pipescan::profile::RingScan;

namespace {

constexpr double kPipeRadiusMm = 150.0;
constexpr double kLaserPlaneZMm = 250.0;

// A colour camera beside the IR pair, tilted a little, with a strongly distorting lens.
Rig colourRig() {
  Rig rig;
  CameraModel& rgb = rig.rgb;
  rgb.widthPx = 640;
  rgb.heightPx = 400;
  rgb.fx = 420.0;
  rgb.fy = 418.0;
  rgb.cx = 322.5;
  rgb.cy = 198.0;
  rgb.distortion = {-0.25, 0.08, 0.001, -0.0005, -0.01};
  rig.rgbFromLeft.rotation = pipescan::geometry::rotationFromYawPitchRoll(2.0, -3.0, 1.0);
  rig.rgbFromLeft.translation = Eigen::Vector3d(-40.0, 15.0, 5.0);
  return rig;
}

// The texture truth: a smooth colour pattern on the wall of a pipe along the rig's z axis,
// as a function of clock angle and axial position. Values stay inside (0, 255).
cv::Vec3d wallColour(double clockRad, double zMm) {
  return {128.0 + 90.0 * std::sin(3.0 * clockRad + 0.02 * zMm),
          128.0 + 80.0 * std::cos(2.0 * clockRad - 0.05 * zMm),
          128.0 + 60.0 * std::sin(2.0 * std::numbers::pi * zMm / 80.0 + clockRad)};
}

// Renders the colour camera's raw image of the textured pipe: every pixel's ray, through the
// full lens model, meets the wall (cylinder of kPipeRadiusMm about the z axis).
cv::Mat renderTexturedPipe(const Rig& rig) {
  cv::Mat image(rig.rgb.heightPx, rig.rgb.widthPx, CV_8UC3);
  const pipescan::geometry::RigidTransform leftFromRgb = rig.rgbFromLeft.inverse();
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      const auto normalized = rig.rgb.unproject({u, v});
      REQUIRE(normalized);
      const Eigen::Vector3d origin = leftFromRgb.translation;
      const Eigen::Vector3d direction =
          leftFromRgb.rotation * Eigen::Vector3d(normalized->x(), normalized->y(), 1.0);
      // |origin.xy + t direction.xy| = R, the far root (the camera is inside the pipe).
      const double a = direction.x() * direction.x() + direction.y() * direction.y();
      const double b = 2.0 * (origin.x() * direction.x() + origin.y() * direction.y());
      const double c =
          origin.x() * origin.x() + origin.y() * origin.y() - kPipeRadiusMm * kPipeRadiusMm;
      const double t = (-b + std::sqrt(b * b - 4.0 * a * c)) / (2.0 * a);
      const Eigen::Vector3d hit = origin + t * direction;
      const cv::Vec3d colour = wallColour(std::atan2(hit.x(), -hit.y()), hit.z());
      image.at<cv::Vec3b>(v, u) =
          cv::Vec3b(cv::saturate_cast<uchar>(colour[0]), cv::saturate_cast<uchar>(colour[1]),
                    cv::saturate_cast<uchar>(colour[2]));
    }
  }
  return image;
}

RingScan wallRing(int points) {
  RingScan ring;
  ring.valid = true;
  ring.centerMm = {0.0, 0.0, kLaserPlaneZMm};
  ring.points.resize(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) {
    const double clock = 2.0 * std::numbers::pi * i / points;
    auto& point = ring.points[static_cast<std::size_t>(i)];
    point.positionMm = Eigen::Vector3f(static_cast<float>(kPipeRadiusMm * std::sin(clock)),
                                       static_cast<float>(-kPipeRadiusMm * std::cos(clock)),
                                       static_cast<float>(kLaserPlaneZMm));
    point.valid = true;
  }
  return ring;
}

// Where OpenCV's own projection puts a rig-frame point in the colour image.
cv::Point2d opencvProjection(const Rig& rig, const Eigen::Vector3f& point) {
  cv::Mat rotation(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rotation.at<double>(r, c) = rig.rgbFromLeft.rotation(r, c);
  }
  cv::Mat rvec;
  cv::Rodrigues(rotation, rvec);
  const cv::Mat tvec = (cv::Mat_<double>(3, 1) << rig.rgbFromLeft.translation.x(),
                        rig.rgbFromLeft.translation.y(), rig.rgbFromLeft.translation.z());
  const cv::Mat k =
      (cv::Mat_<double>(3, 3) << rig.rgb.fx, 0, rig.rgb.cx, 0, rig.rgb.fy, rig.rgb.cy, 0, 0, 1);
  const auto& d = rig.rgb.distortion;
  const cv::Mat dist = (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
  std::vector<cv::Point2d> projected;
  cv::projectPoints(std::vector<cv::Point3d>{{point.x(), point.y(), point.z()}}, rvec, tvec, k,
                    dist, projected);
  return projected[0];
}

}  // namespace

TEST_CASE("sampled ring colours match the texture truth within quantisation and interpolation",
          "[profile][colour]") {
  const Rig rig = colourRig();
  const cv::Mat image = renderTexturedPipe(rig);
  RingScan ring = wallRing(1440);
  const RingColourizer colourizer(rig);
  const std::size_t coloured = colourizer.colour(ring, image);

  // Error budget per channel: the image holds the truth rounded (0.5), bilinear interpolation
  // of a smooth field errs by at most (|f_uu| + |f_vv|) / 8 per pixel, and the sample is
  // rounded again (0.5). Each channel is a sinusoid A sin(k.x) on the wall, whose second
  // derivative along any direction is at most A |k|^2 <= A (k_arc + k_axial)^2 per mm^2; a pixel
  // covers at most `footprint` mm of wall (measured below from the camera geometry), so to
  // first order |f_uu| + |f_vv| <= 2 A |k|^2 footprint^2.
  const double f1 = 3.0 / kPipeRadiusMm + 0.02;
  const double f2 = 2.0 / kPipeRadiusMm + 0.05;
  const double f3 = 2.0 * std::numbers::pi / 80.0 + 1.0 / kPipeRadiusMm;
  const double curvature = std::max({90.0 * f1 * f1, 80.0 * f2 * f2, 60.0 * f3 * f3});
  double footprintMm = 0.0;
  for (const auto& point : ring.points) {
    Eigen::Vector2d pixel;
    if (!colourizer.projectToColourImage(point.positionMm.cast<double>(), pixel)) continue;
    if (!rig.rgb.contains(pixel)) continue;
    // Wall distance between this point and its neighbours one pixel away, along the ring
    // (clock) and across it (axial; the wall's z at the same clock).
    const double pixelsPerRadian = [&] {
      const Eigen::Vector3f next(
          point.positionMm.x() * std::cos(0.001f) - point.positionMm.y() * std::sin(0.001f),
          point.positionMm.x() * std::sin(0.001f) + point.positionMm.y() * std::cos(0.001f),
          point.positionMm.z());
      Eigen::Vector2d other;
      REQUIRE(colourizer.projectToColourImage(next.cast<double>(), other));
      return (other - pixel).norm() / 0.001;
    }();
    const double pixelsPerMmAxial = [&] {
      Eigen::Vector3f next = point.positionMm;
      next.z() += 0.1f;
      Eigen::Vector2d other;
      REQUIRE(colourizer.projectToColourImage(next.cast<double>(), other));
      return (other - pixel).norm() / 0.1;
    }();
    footprintMm = std::max({footprintMm, kPipeRadiusMm / pixelsPerRadian, 1.0 / pixelsPerMmAxial});
  }
  const double interpolation = 2.0 * curvature * footprintMm * footprintMm / 8.0;
  REQUIRE(interpolation < 0.5);  // the budget below is dominated by quantisation
  const double tolerance = 0.5 + interpolation + 0.5;

  std::size_t inside = 0;
  double worst = 0.0;
  for (const auto& point : ring.points) {
    const cv::Point2d expectedPixel = opencvProjection(rig, point.positionMm);
    const bool inImage = expectedPixel.x >= 0.0 && expectedPixel.y >= 0.0 &&
                         expectedPixel.x <= rig.rgb.widthPx - 1.0 &&
                         expectedPixel.y <= rig.rgb.heightPx - 1.0;
    CHECK(point.hasColour == inImage);
    if (!inImage || !point.hasColour) continue;
    ++inside;
    const double clock = std::atan2(static_cast<double>(point.positionMm.x()),
                                    -static_cast<double>(point.positionMm.y()));
    const cv::Vec3d truth = wallColour(clock, point.positionMm.z());
    worst = std::max({worst, std::abs(point.blue - truth[0]), std::abs(point.green - truth[1]),
                      std::abs(point.red - truth[2])});
  }
  CHECK(coloured == inside);
  // Part of the ring is outside the 400 px high image (top and bottom): both cases occur.
  CHECK(inside > ring.points.size() / 2);
  CHECK(inside < ring.points.size());
  INFO("worst colour error " << worst << " levels, tolerance " << tolerance);
  CHECK(worst <= tolerance);

  // The same points coloured through a pinhole model that ignores the lens distortion land
  // several pixels off: the comparison above would catch an affine or undistorted shortcut.
  Rig pinhole = rig;
  pinhole.rgb.distortion = {};
  RingScan shortcut = wallRing(1440);
  RingColourizer(pinhole).colour(shortcut, image);
  double shortcutWorst = 0.0;
  for (const auto& point : shortcut.points) {
    if (!point.hasColour) continue;
    const double clock = std::atan2(static_cast<double>(point.positionMm.x()),
                                    -static_cast<double>(point.positionMm.y()));
    const cv::Vec3d truth = wallColour(clock, point.positionMm.z());
    shortcutWorst = std::max(shortcutWorst, std::abs(point.blue - truth[0]));
  }
  CHECK(shortcutWorst > 5.0 * tolerance);
}

TEST_CASE("points behind the camera, beyond the lens model or without an image get no colour",
          "[profile][colour]") {
  Rig rig = colourRig();
  rig.rgbFromLeft = {};
  rig.rgb.distortion = {-0.6, 0.0, 0.0, 0.0, 0.0};
  const cv::Mat image(rig.rgb.heightPx, rig.rgb.widthPx, CV_8UC3, cv::Scalar(10, 20, 30));
  RingScan ring;
  ring.valid = true;
  ring.points.resize(4);
  for (auto& point : ring.points) point.valid = true;
  ring.points[0].positionMm = {10.0f, 5.0f, 200.0f};   // in view
  ring.points[1].positionMm = {10.0f, 5.0f, -200.0f};  // behind the camera
  // Normalised radius 1.5: far outside the field of view, but r (1 - 0.6 r^2) = -0.525 maps
  // back into the image (u = 322.5 - 220 px): only the fold-back guard keeps it out.
  ring.points[2].positionMm = {300.0f, 0.0f, 200.0f};
  ring.points[3].positionMm = {10.0f, 5.0f, 200.0f};
  ring.points[3].valid = false;  // no point measured
  {
    const Eigen::Vector2d folded = rig.rgb.project({300.0, 0.0, 200.0});
    REQUIRE(rig.rgb.contains(folded));  // the trap is real
  }
  const RingColourizer colourizer(rig);
  CHECK(colourizer.colour(ring, image) == 1);
  CHECK(ring.points[0].hasColour);
  CHECK(ring.points[0].blue == 10);
  CHECK(ring.points[0].green == 20);
  CHECK(ring.points[0].red == 30);
  CHECK_FALSE(ring.points[1].hasColour);
  CHECK_FALSE(ring.points[2].hasColour);
  CHECK_FALSE(ring.points[3].hasColour);

  // An absent colour frame, or one of the wrong size, colours nothing and clears old colour.
  CHECK(colourizer.colour(ring, cv::Mat()) == 0);
  CHECK_FALSE(ring.points[0].hasColour);
  const cv::Mat wrongSize(100, 100, CV_8UC3, cv::Scalar::all(0));
  CHECK(pipescan::profile::colourRing(ring, wrongSize, rig) == 0);
}

TEST_CASE("the scan core colours its ring from the frame's colour image, as the colouriser does",
          "[profile][colour]") {
  // Colouring is the scan core's last step, so that the daemon, pipescan process and the tests
  // all get it from the one call: the colours must be exactly the colouriser's on the same ring.
  pipescan::sim::Simulator simulator(pipescan::sim::makeScenario("defects_300"));
  pipescan::profile::ScanCoreOptions options;
  options.rayCount = 1000;
  pipescan::profile::ScanCore core(simulator.rig(), options);
  const RingColourizer colourizer(simulator.rig());
  pipescan::FrameSet frame;
  RingScan ring;
  for (std::int64_t index = 0; index < 3; ++index) {
    simulator.render(index, frame);
    REQUIRE_FALSE(frame.rgb.empty());
    core.process(frame, ring);
    REQUIRE(ring.valid);
    RingScan recoloured = ring;
    const std::size_t coloured = colourizer.colour(recoloured, frame.rgb);
    // defects_300's colour camera sees the whole ring: every measured point gets a colour.
    const auto measured = std::count_if(ring.points.begin(), ring.points.end(),
                                        [](const auto& point) { return point.valid; });
    CHECK(coloured == static_cast<std::size_t>(measured));
    CHECK(static_cast<std::size_t>(core.lastStats().colouredPoints) == coloured);
    for (std::size_t i = 0; i < ring.points.size(); ++i) {
      const auto& point = ring.points[i];
      const auto& expected = recoloured.points[i];
      INFO("frame " << index << ", ray " << i);
      REQUIRE(point.hasColour == expected.hasColour);
      REQUIRE(point.red == expected.red);
      REQUIRE(point.green == expected.green);
      REQUIRE(point.blue == expected.blue);
    }
  }
  // A frame set without a colour image is coloured from the previous set's (33 ms old)...
  simulator.render(3, frame);
  frame.rgb.release();
  core.process(frame, ring);
  CHECK(ring.valid);
  CHECK(core.lastStats().colouredPoints > 0);
  // ... but not from one older than maxColourAgeMs: the reused ring's colours are cleared.
  simulator.render(20, frame);
  frame.rgb.release();
  core.process(frame, ring);
  CHECK(ring.valid);
  CHECK(core.lastStats().colouredPoints == 0);
  CHECK(std::none_of(ring.points.begin(), ring.points.end(),
                     [](const auto& point) { return point.hasColour; }));
}

namespace {

struct ColourDifference {
  double freshSets = 0.0;  ///< Sets carrying their own colour image (exposed near the ring).
  double keptSets = 0.0;   ///< Sets coloured from the previous set's image.
};

// Mean |colour difference| (levels, over the three channels) between the rings of
// defects_300 with the colour camera at `rgbFps` on its own clock and the same run with a
// colour frame at every set's instant, over the points coloured in both; every set processed
// (as on the robot). The images' own noise differs between the runs: the fresh sets' figure
// is that floor.
ColourDifference colourErrorVsSynchronous(std::uint64_t seed, double rgbFps, double rgbOffsetMs,
                                          bool compensate) {
  pipescan::sim::ScenarioParams params = pipescan::sim::makeScenario("defects_300");
  params.seed = seed;
  pipescan::sim::ScenarioParams slow = params;
  slow.timing.rgbFps = rgbFps;
  slow.timing.rgbOffsetMs = rgbOffsetMs;
  pipescan::sim::Simulator synchronous(params);
  pipescan::sim::Simulator unsynchronised(slow);
  pipescan::profile::ScanCoreOptions options;
  options.rayCount = 1000;
  pipescan::profile::ScanCore reference(synchronous.rig(), options);
  options.compensateColourMotion = compensate;
  pipescan::profile::ScanCore core(unsynchronised.rig(), options);
  pipescan::FrameSet frame;
  RingScan referenceRing;
  RingScan ring;
  double sum[2] = {0.0, 0.0};
  long count[2] = {0, 0};
  for (std::int64_t index = 0; index < 24; ++index) {
    synchronous.render(index, frame);
    reference.process(frame, referenceRing);
    unsynchronised.render(index, frame);
    const int kept = frame.rgb.empty() ? 1 : 0;
    core.process(frame, ring);
    for (std::size_t i = 0; i < ring.points.size(); ++i) {
      const auto& a = ring.points[i];
      const auto& b = referenceRing.points[i];
      if (!a.hasColour || !b.hasColour) continue;
      sum[kept] +=
          (std::abs(a.red - b.red) + std::abs(a.green - b.green) + std::abs(a.blue - b.blue)) / 3.0;
      ++count[kept];
    }
  }
  REQUIRE(count[0] > 5000);
  REQUIRE(count[1] > 5000);
  return {sum[0] / static_cast<double>(count[0]), sum[1] / static_cast<double>(count[1])};
}

}  // namespace

TEST_CASE("a slower unsynchronised colour camera colours every ring, moved by the rig's motion",
          "[profile][colour]") {
  // 15 fps against 30: every other set has no colour image and is coloured from the previous
  // one, up to 33 ms + the offset away; the crawler moves ~1 mm in that time (~1.5 colour px).
  for (const auto& [seed, offsetMs] : {std::pair<std::uint64_t, double>{1, 23.0}, {2, 10.0}}) {
    const ColourDifference compensated = colourErrorVsSynchronous(seed, 15.0, offsetMs, true);
    const ColourDifference uncompensated = colourErrorVsSynchronous(seed, 15.0, offsetMs, false);
    INFO("seed " << seed << ", offset " << offsetMs << " ms, levels from the synchronous run: "
                 << "fresh sets " << compensated.freshSets << " / " << uncompensated.freshSets
                 << ", kept " << compensated.keptSets << " / " << uncompensated.keptSets
                 << " (compensated / not)");
    // Measured (seeds 1, 2): fresh 1.31 / 1.37, kept 1.41 / 1.47 compensated, 1.81 / 2.09 not.
    CHECK(compensated.keptSets < 1.2 * compensated.freshSets);
    CHECK(uncompensated.keptSets > 1.2 * compensated.freshSets);
  }
}
