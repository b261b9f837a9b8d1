// The invert against its ground truth: the sheet on standing water is a straight chord at the
// surface's depth, as bright as the water's laser albedo; debris hides what lies behind it and
// carries the sheet's curve over its surface.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"
#include "sim_test_support.h"

using namespace pipescan;
using namespace pipescan::sim;
using pipescan::sim::testing::cutAcross;
using pipescan::sim::testing::laserDifference;
using pipescan::sim::testing::noiseFree;

namespace {

// Laser on at frame 3, off at 4, the crawler nearly still: their difference is the laser light.
ScenarioParams onOff(ScenarioParams params) {
  params.imaging.renderRgb = false;
  params.imaging.laserPeakMinDn = 100.0;  // nothing clips: the difference is the light
  params.imaging.laserPeakMaxDn = 150.0;
  params.motion.speedMmPerS = 1e-3;
  params.harsh.laserOffFrames = {4};
  return params;
}

cv::Mat laserLight(Simulator& simulator) {
  FrameSet on, off;
  simulator.render(3, on);
  simulator.render(4, off);
  return laserDifference(on.left, off.left);
}

// Where the left camera's ray through `pixel` meets the true laser plane, pipe frame.
std::optional<Eigen::Vector3d> onSheet(const Simulator& simulator, const Eigen::Vector2d& pixel,
                                       const geometry::RigidTransform& pipeFromRig) {
  const std::optional<Eigen::Vector2d> normalized = simulator.rig().left.unproject(pixel);
  if (!normalized) return std::nullopt;
  const Eigen::Vector3d dir = Eigen::Vector3d(normalized->x(), normalized->y(), 1.0).normalized();
  const std::optional<double> t =
      simulator.truePlaneInRig().intersectRay(Eigen::Vector3d::Zero(), dir);
  if (!t) return std::nullopt;
  return pipeFromRig * (*t * dir);
}

}  // namespace

TEST_CASE("on standing water the sheet draws a straight chord at the truth's depth",
          "[sim][water]") {
  struct Case {
    double depthMm, yawDeg, pitchDeg, rightMm;
  };
  for (const Case c :
       {Case{20.0, 0.0, 0.0, 0.0}, Case{40.0, 2.0, -1.5, 6.0}, Case{70.0, -1.0, 1.0, -8.0}}) {
    INFO("water " << c.depthMm << " mm, yaw " << c.yawDeg << " pitch " << c.pitchDeg);
    ScenarioParams params = onOff(noiseFree("clean_300"));
    params.harsh.waterDepthMm = c.depthMm;
    params.motion.yawDeg = c.yawDeg;
    params.motion.pitchDeg = c.pitchDeg;
    params.motion.offsetRightMm = c.rightMm;
    Simulator simulator(params);
    const cv::Mat light = laserLight(simulator);
    const std::optional<WaterLine> line = simulator.waterLine(3);
    REQUIRE(line);
    CHECK(line->surfaceYMm == Approx(150.0 - c.depthMm));
    CHECK(std::hypot(line->fromPipeMm.x(), line->fromPipeMm.y()) == Approx(150.0).margin(1e-6));
    CHECK(std::hypot(line->toPipeMm.x(), line->toPipeMm.y()) == Approx(150.0).margin(1e-6));
    const geometry::RigidTransform pose = simulator.truth(3).pipeFromRig;
    const geometry::RigidTransform rigFromPipe = pose.inverse();
    const Eigen::Vector3d along = line->toPipeMm - line->fromPipeMm;
    const double length = along.norm();
    // The measured stripe centre along the chord, 8 mm clear of the wall at either end.
    std::vector<Eigen::Vector3d> measured;
    double centroidSum = 0.0;
    const int samples = 200;
    for (int k = 0; k < samples; ++k) {
      const double s = 8.0 + (length - 16.0) * k / (samples - 1);
      const Eigen::Vector3d p = line->fromPipeMm + s / length * along;
      const Eigen::Vector3d q = line->fromPipeMm + (s + 0.5) / length * along;
      const Eigen::Vector2d pixel = simulator.rig().left.project(rigFromPipe * p);
      const Eigen::Vector2d next = simulator.rig().left.project(rigFromPipe * q);
      const Eigen::Vector2d tangent = (next - pixel).normalized();
      const Eigen::Vector2d normal(-tangent.y(), tangent.x());
      const testing::StripeCut cut = cutAcross(light, pixel, normal);
      REQUIRE(cut.peak > 20.0);
      centroidSum += std::abs(cut.centroidPx);
      const std::optional<Eigen::Vector3d> point =
          onSheet(simulator, pixel + cut.centroidPx * normal, pose);
      REQUIRE(point);
      measured.push_back(*point);
    }
    // On the truth's chord in the image...
    CHECK(centroidSum / samples < 0.05);
    // ... so on the water surface, and on one straight line: the rms distance from the line
    // through the chord's ends, and the depth, within 0.05 px at ~330 mm (0.03 mm).
    double depthSum = 0.0;
    double offLineSq = 0.0;
    for (const Eigen::Vector3d& p : measured) {
      depthSum += std::abs(p.y() - line->surfaceYMm);
      const Eigen::Vector3d fromEnd = p - line->fromPipeMm;
      offLineSq += (fromEnd - fromEnd.dot(along) / (length * length) * along).squaredNorm();
    }
    CHECK(depthSum / samples < 0.05);
    CHECK(std::sqrt(offLineSq / samples) < 0.06);
  }
}

TEST_CASE("the water's laser albedo scales the chord's brightness", "[sim][water]") {
  double integrals[2] = {0.0, 0.0};
  const double albedos[2] = {0.3, 0.9};
  for (int a = 0; a < 2; ++a) {
    ScenarioParams params = onOff(noiseFree("clean_300"));
    params.harsh.waterDepthMm = 40.0;
    params.invert.waterLaserAlbedo = albedos[a];
    Simulator simulator(params);
    const cv::Mat light = laserLight(simulator);
    const std::optional<WaterLine> line = simulator.waterLine(3);
    REQUIRE(line);
    const geometry::RigidTransform rigFromPipe = simulator.truth(3).pipeFromRig.inverse();
    for (int k = 0; k < 100; ++k) {
      const Eigen::Vector3d p =
          line->fromPipeMm + (0.1 + 0.8 * k / 99.0) * (line->toPipeMm - line->fromPipeMm);
      const Eigen::Vector2d pixel = simulator.rig().left.project(rigFromPipe * p);
      integrals[a] += cutAcross(light, pixel, Eigen::Vector2d(0.0, 1.0)).integral;
    }
  }
  // 8-bit rounding of a ~50 DN stripe: the ratio within 2 %.
  CHECK(integrals[1] / integrals[0] == Approx(3.0).epsilon(0.02));
}

TEST_CASE("debris hides what lies behind it and carries the sheet over its surface",
          "[sim][debris]") {
  for (const std::uint64_t seed : {4u, 21u}) {
    INFO("seed " << seed);
    ScenarioParams dry = onOff(noiseFree("clean_300"));
    dry.seed = seed;
    ScenarioParams littered = dry;
    littered.invert.debrisCount = 14;
    littered.invert.debrisAxialFromMm = 285.0;  // around the ring (pipe z ~300)
    littered.invert.debrisAxialToMm = 320.0;
    littered.invert.debrisRadiusMinMm = 5.0;
    littered.invert.debrisRadiusMaxMm = 12.0;
    littered.invert.debrisSpreadDeg = 40.0;
    Simulator plain(dry);
    Simulator simulator(littered);
    const std::vector<DebrisStone>& stones = simulator.debris();
    REQUIRE(stones.size() >= 8);
    const geometry::RigidTransform pose = simulator.truth(3).pipeFromRig;
    const geometry::RigidTransform rigFromPipe = pose.inverse();
    const geometry::CameraModel& camera = simulator.rig().left;
    const Eigen::Vector3d cameraAt = pose.translation;
    const Eigen::Vector3d emitter = pose * littered.laser.emitterInRigMm;
    const Eigen::Vector3d n = pose.rotation * simulator.truePlaneInRig().normal;
    const double d = simulator.truePlaneInRig().offset - n.dot(pose.translation);
    const auto blockedBy = [&](const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                               std::size_t except) {
      const Eigen::Vector3d dir = (to - from).normalized();
      const double length = (to - from).norm();
      for (std::size_t j = 0; j < stones.size(); ++j) {
        if (j == except) continue;
        const Eigen::Vector3d c = stones[j].centreMm - from;
        const double along = c.dot(dir);
        if (along > 0.0 && along < length &&
            c.squaredNorm() - along * along < stones[j].radiusMm * stones[j].radiusMm) {
          return true;
        }
      }
      return false;
    };

    // 1. The sheet over each stone it cuts: on the circle plane x sphere, where that is lit,
    // above the wall and the water and seen by the camera.
    const cv::Mat light = laserLight(simulator);
    int checked = 0;
    int near = 0;
    double peakSum = 0.0;
    int stonesCut = 0;
    for (std::size_t k = 0; k < stones.size(); ++k) {
      const DebrisStone& stone = stones[k];
      const double delta = n.dot(stone.centreMm) + d;
      if (std::abs(delta) >= 0.8 * stone.radiusMm) continue;
      ++stonesCut;
      const Eigen::Vector3d centre = stone.centreMm - delta * n;
      const double radius = std::sqrt(stone.radiusMm * stone.radiusMm - delta * delta);
      const Eigen::Vector3d e1 = n.cross(Eigen::Vector3d::UnitX()).normalized();
      const Eigen::Vector3d e2 = n.cross(e1);
      for (int j = 0; j < 90; ++j) {
        const double a = 2.0 * std::numbers::pi * j / 90;
        const Eigen::Vector3d p = centre + radius * (std::cos(a) * e1 + std::sin(a) * e2);
        const Eigen::Vector3d outward = (p - stone.centreMm) / stone.radiusMm;
        if (std::hypot(p.x(), p.y()) > 149.0) continue;                // in the wall
        if ((emitter - p).normalized().dot(outward) < 0.3) continue;   // faces away: unlit
        if ((cameraAt - p).normalized().dot(outward) < 0.3) continue;  // seen edge-on or not
        if (blockedBy(emitter, p, k) || blockedBy(cameraAt, p, k)) continue;
        const Eigen::Vector2d pixel = camera.project(rigFromPipe * p);
        const Eigen::Vector2d next = camera.project(
            rigFromPipe * (centre + radius * (std::cos(a + 0.02) * e1 + std::sin(a + 0.02) * e2)));
        const Eigen::Vector2d tangent = (next - pixel).normalized();
        const testing::StripeCut cut =
            cutAcross(light, pixel, Eigen::Vector2d(-tangent.y(), tangent.x()), 4.0, 0.05);
        ++checked;
        peakSum += cut.peak;
        // The band on a sphere of a few mm is not symmetric about its centre line once imaged
        // (its sides foreshorten differently): within a pixel, not the 0.05 px of the wall.
        if (std::abs(cut.centroidPx) < 1.0) ++near;
      }
    }
    std::printf(
        "debris seed %llu: %d stones cut by the sheet, %d stripe points, %d within 1 px, "
        "mean peak %.0f DN\n",
        static_cast<unsigned long long>(seed), stonesCut, checked, near,
        peakSum / std::max(checked, 1));
    REQUIRE(checked > 30);
    CHECK(near >= 0.9 * checked);
    CHECK(peakSum / checked > 40.0);

    // 2. Everything the stones change in the image lies on their silhouettes (and the wall they
    // shadow from the sheet, which is right beside them).
    FrameSet a, b;
    plain.render(3, a);
    simulator.render(3, b);
    cv::Mat silhouettes = cv::Mat::zeros(a.left.size(), CV_8U);
    for (const DebrisStone& stone : stones) {
      std::vector<cv::Point> outline;
      const Eigen::Vector3d view = (stone.centreMm - cameraAt).normalized();
      const Eigen::Vector3d u1 = view.cross(Eigen::Vector3d::UnitY()).normalized();
      const Eigen::Vector3d u2 = view.cross(u1);
      for (int j = 0; j < 72; ++j) {
        const double angle = 2.0 * std::numbers::pi * j / 72;
        // The shadow reaches the wall a few mm past the stone: 1.6 x its radius.
        const Eigen::Vector3d p =
            stone.centreMm + 1.6 * stone.radiusMm * (std::cos(angle) * u1 + std::sin(angle) * u2);
        const Eigen::Vector3d inRig = rigFromPipe * p;
        if (inRig.z() <= 1.0) continue;
        const Eigen::Vector2d px = camera.project(inRig);
        outline.emplace_back(static_cast<int>(std::lround(px.x())),
                             static_cast<int>(std::lround(px.y())));
      }
      if (outline.size() >= 3) {
        std::vector<cv::Point> hull;
        cv::convexHull(outline, hull);
        cv::fillConvexPoly(silhouettes, hull, cv::Scalar(255));
      }
    }
    cv::dilate(silhouettes, silhouettes, cv::Mat(), cv::Point(-1, -1), 3);
    const cv::Mat changed = a.left != b.left;
    CHECK(cv::countNonZero(changed) > 500);
    CHECK(cv::countNonZero(changed & ~silhouettes) == 0);

    // 3. The ring's true points within a stone's reach are hidden or unlit; the others are not.
    int hidden = 0;
    for (const TrueRingPoint& p : simulator.trueRingPoints(3, 1440)) {
      bool underStone = false;
      for (const DebrisStone& stone : stones) {
        underStone = underStone || (p.inPipeMm - stone.centreMm).norm() < stone.radiusMm;
      }
      if (underStone) {
        CHECK_FALSE(p.visibleLeft);
        ++hidden;
      }
    }
    CHECK(hidden > 0);
    int visibleWithout = 0;
    int visibleWith = 0;
    for (const TrueRingPoint& p : plain.trueRingPoints(3, 1440)) visibleWithout += p.visibleLeft;
    for (const TrueRingPoint& p : simulator.trueRingPoints(3, 1440)) visibleWith += p.visibleLeft;
    CHECK(visibleWith < visibleWithout);
    CHECK(visibleWith > visibleWithout - 300);  // stones of 5-12 mm hide little of the ring
  }
}
