// Reflections against the mirror geometry: the wet wall's and the water's specular reflection of
// the laser sheet lands where a ray traced by hand puts it, as faint as Fresnel says; glare
// patches light only where the truth lists them, as bright as their lobe.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "../../src/sim/mirror_sheet.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"
#include "sim_test_support.h"

using namespace pipescan;
using namespace pipescan::sim;
using pipescan::sim::testing::cutAcross;
using pipescan::sim::testing::laserDifference;
using pipescan::sim::testing::noiseFree;

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

// Far root of origin + t dir with the circle x^2 + y^2 = r^2 (origin inside).
double circleHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double r) {
  const double a = dir.x() * dir.x() + dir.y() * dir.y();
  const double b = 2.0 * (origin.x() * dir.x() + origin.y() * dir.y());
  const double c = origin.x() * origin.x() + origin.y() * origin.y() - r * r;
  return (-b + std::sqrt(b * b - 4.0 * a * c)) / (2.0 * a);
}

// The mirror ring of a round, dry pipe of radius r whose wall is wet all round, traced by
// hand: a ray of the sheet from the emitter to the wall, mirrored about the wall's normal, to
// the wall again. Pipe frame.
struct HandTraced {
  Eigen::Vector3d lands;
  double cosIncidence;
};

std::vector<HandTraced> traceMirror(const Simulator& simulator, std::int64_t frame, double r,
                                    int rays) {
  const geometry::RigidTransform pose = simulator.truth(frame).pipeFromRig;
  const Eigen::Vector3d emitter = pose * simulator.params().laser.emitterInRigMm;
  const Eigen::Vector3d n = pose.rotation * simulator.truePlaneInRig().normal;
  // Any basis of the sheet will do: the test samples rays, it does not need the clock.
  const Eigen::Vector3d a = n.cross(Eigen::Vector3d::UnitX()).normalized();
  const Eigen::Vector3d b = n.cross(a).normalized();
  std::vector<HandTraced> traced;
  for (int k = 0; k < rays; ++k) {
    const double phi = 2.0 * std::numbers::pi * k / rays;
    const Eigen::Vector3d d = std::cos(phi) * a + std::sin(phi) * b;
    const Eigen::Vector3d p1 = emitter + circleHit(emitter, d, r) * d;
    const Eigen::Vector3d normal = -Eigen::Vector3d(p1.x(), p1.y(), 0.0).normalized();
    const double cosIncidence = -d.dot(normal);
    const Eigen::Vector3d reflected = d + 2.0 * cosIncidence * normal;
    traced.push_back({p1 + circleHit(p1, reflected, r) * reflected, cosIncidence});
  }
  return traced;
}

// Radius of the circle through three image points, px (infinite when they are collinear).
double curvatureRadiusPx(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                         const Eigen::Vector2d& c) {
  const double ab = (b - a).norm();
  const double bc = (c - b).norm();
  const double ca = (a - c).norm();
  const double cross = std::abs((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
  return cross > 1e-12 ? ab * bc * ca / (2.0 * cross) : 1e30;
}

// The largest value of `light` farther than `bandPx` from every point of `curve`.
double largestAwayFrom(const cv::Mat& light, const std::vector<Eigen::Vector2d>& curve,
                       double bandPx) {
  cv::Mat near = cv::Mat::zeros(light.size(), CV_8U);
  for (const Eigen::Vector2d& p : curve) {
    cv::circle(
        near, cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))),
        static_cast<int>(std::ceil(bandPx)), cv::Scalar(255), -1);
  }
  double lowest = 0.0;
  double highest = 0.0;
  cv::minMaxLoc(light, &lowest, &highest, nullptr, nullptr, ~near);
  return highest;
}

}  // namespace

TEST_CASE("a wet wall's mirror ring lands where the mirror geometry puts it", "[sim][mirror]") {
  struct Case {
    double yawDeg, pitchDeg, rightMm, downMm;
    std::uint64_t seed;
  };
  for (const Case c : {Case{3.0, 0.0, 0.0, 0.0, 1}, Case{0.0, -2.0, 8.0, -5.0, 4},
                       Case{-2.0, 1.5, -10.0, 6.0, 9}}) {
    INFO("yaw " << c.yawDeg << " pitch " << c.pitchDeg << " offset " << c.rightMm << ", "
                << c.downMm);
    ScenarioParams dry = noiseFree("clean_300");
    dry.seed = c.seed;
    dry.imaging.renderRgb = false;
    dry.imaging.laserPeakMinDn = 100.0;
    dry.imaging.laserPeakMaxDn = 140.0;
    dry.motion.yawDeg = c.yawDeg;
    dry.motion.pitchDeg = c.pitchDeg;
    dry.motion.offsetRightMm = c.rightMm;
    dry.motion.offsetDownMm = c.downMm;
    ScenarioParams wet = dry;
    wet.reflection.wallReflectance = 0.1;  // Fresnel / 0.1: a mirror ring of ~20 % of the ring
    wet.reflection.wetClockFromDeg = 0.0;
    wet.reflection.wetClockToDeg = 360.0;
    Simulator plain(dry);
    Simulator mirrored(wet);
    FrameSet a, b;
    plain.render(4, a);
    mirrored.render(4, b);
    // The mirror light alone (it adds to the image; the crossings with the ring are left out).
    const cv::Mat mirrorLight = laserDifference(b.left, a.left);
    const geometry::RigidTransform rigFromPipe = mirrored.truth(4).pipeFromRig.inverse();
    const geometry::CameraModel& camera = mirrored.rig().left;
    const std::vector<HandTraced> traced = traceMirror(mirrored, 4, 150.0, 1440);
    std::vector<TrueRingPoint> ring = mirrored.trueRingPoints(4, 1440);
    std::vector<Eigen::Vector2d> pixels;
    for (const HandTraced& t : traced) pixels.push_back(camera.project(rigFromPipe * t.lands));
    double sum = 0.0;
    double worst = 0.0;
    int n = 0;
    int flagged = 0;
    for (std::size_t k = 0; k < traced.size(); ++k) {
      if (!camera.contains(pixels[k], 20.0)) continue;
      // Away from the true ring (the crossings) by more than the stripe's reach.
      double nearestRing = 1e9;
      for (const TrueRingPoint& p : ring) {
        nearestRing = std::min(nearestRing, (p.leftPixel - pixels[k]).norm());
      }
      if (nearestRing < 10.0) continue;
      const Eigen::Vector2d before = pixels[(k + pixels.size() - 1) % pixels.size()];
      const Eigen::Vector2d after = pixels[(k + 1) % pixels.size()];
      const Eigen::Vector2d tangent = after - before;
      // Near a caustic (the curve's points bunch, or it folds) the band about the landing curve
      // is only a first-order model: compare where the fan spreads at most ~2x.
      if (tangent.norm() > 6.0 || tangent.norm() < 1.0) continue;
      // Sampling a curved stripe along its normal shifts the centroid by ~sigma^2 / (2 radius
      // of curvature): keep to where that is below 0.02 px (radius > 150 px).
      if (curvatureRadiusPx(before, pixels[k], after) < 150.0) continue;
      const Eigen::Vector2d normal = Eigen::Vector2d(-tangent.y(), tangent.x()).normalized();
      const testing::StripeCut cut = cutAcross(mirrorLight, pixels[k], normal, 5.0, 0.05);
      // Bright enough that 8-bit rounding moves the centroid < 0.02 px, and nowhere clipped.
      if (!(cut.peak > 15.0) || cut.peak + 40.0 > 255.0) continue;
      const double error = std::abs(cut.centroidPx);
      sum += error;
      worst = std::max(worst, error);
      ++n;
    }
    for (const TrueRingPoint& p : ring) flagged += p.reflected ? 1 : 0;
    std::printf(
        "mirror ring yaw %.1f pitch %.1f: %d points, mean %.3f px, worst %.3f px, %d ring "
        "points flagged\n",
        c.yawDeg, c.pitchDeg, n, sum / std::max(n, 1), worst, flagged);
    REQUIRE(n > 300);
    CHECK(sum / n < 0.05);
    CHECK(worst < 0.3);
    // And the mirror light is nowhere else (a band of 8 px: the stripe's Gaussian and blur).
    CHECK(largestAwayFrom(mirrorLight, pixels, 8.0) <= 1.0);
    // The ring points where the mirror ring crosses are flagged, not all of them.
    CHECK(flagged > 0);
    CHECK(flagged < 1440 / 2);
    // The share mirrored is the water film's Fresnel reflectance at the sheet's incidence.
    const std::vector<MirrorRingPoint> truth = mirrored.mirrorRing(4);
    REQUIRE(truth.size() > 1000);
    for (std::size_t k = 0; k < truth.size(); k += 97) {
      const Eigen::Vector3d& p1 = truth[k].reflectedAtMm;
      const Eigen::Vector3d emitter =
          mirrored.truth(4).pipeFromRig * mirrored.params().laser.emitterInRigMm;
      const Eigen::Vector3d d = (p1 - emitter).normalized();
      const double cosIncidence = d.dot(Eigen::Vector3d(p1.x(), p1.y(), 0.0).normalized());
      CHECK(truth[k].fresnel == Approx(detail::waterFresnel(cosIncidence)).epsilon(1e-6));
      CHECK(std::hypot(truth[k].landsAtMm.x(), truth[k].landsAtMm.y()) ==
            Approx(150.0).margin(1e-3));
    }
  }
  // Fresnel of water: 2 % at normal incidence, rising to 1 at grazing.
  CHECK(detail::waterFresnel(1.0) == Approx(0.0204).margin(2e-4));
  CHECK(detail::waterFresnel(std::cos(60.0 * kRadPerDeg)) == Approx(0.0596).margin(2e-3));
  CHECK(detail::waterFresnel(0.0) == Approx(1.0));
}

TEST_CASE("standing water mirrors the sheet's chord onto the crown", "[sim][mirror]") {
  for (const double depthMm : {25.0, 45.0}) {
    INFO("water " << depthMm << " mm");
    ScenarioParams calm = noiseFree("clean_300");
    calm.imaging.renderRgb = false;
    calm.imaging.laserPeakMinDn = 100.0;  // ring + mirror light stay below 255: the difference
    calm.imaging.laserPeakMaxDn = 140.0;  // of the two images is the mirror light exactly
    calm.harsh.waterDepthMm = depthMm;
    ScenarioParams mirrorWater = calm;
    mirrorWater.reflection.waterMirror = true;
    mirrorWater.reflection.wallReflectance = 0.05;
    Simulator plain(calm);
    Simulator mirrored(mirrorWater);
    FrameSet a, b;
    plain.render(2, a);
    mirrored.render(2, b);
    const cv::Mat light = laserDifference(b.left, a.left);
    // By hand: each ray of the sheet that reaches the water before the wall reflects off the
    // surface (its vertical component flips) and lands on the upper wall.
    const geometry::RigidTransform pose = mirrored.truth(2).pipeFromRig;
    const Eigen::Vector3d emitter = pose * mirrored.params().laser.emitterInRigMm;
    const Eigen::Vector3d n = pose.rotation * mirrored.truePlaneInRig().normal;
    const Eigen::Vector3d ax = n.cross(Eigen::Vector3d::UnitX()).normalized();
    const Eigen::Vector3d ay = n.cross(ax).normalized();
    const double surfaceY = 150.0 - depthMm;
    int checked = 0;
    double sum = 0.0;
    std::vector<Eigen::Vector2d> pixels;
    for (int k = 0; k < 2880; ++k) {
      const double phi = 2.0 * std::numbers::pi * k / 2880;
      const Eigen::Vector3d d = std::cos(phi) * ax + std::sin(phi) * ay;
      if (!(d.y() > 0.0)) continue;
      const double tWater = (surfaceY - emitter.y()) / d.y();
      if (!(tWater < circleHit(emitter, d, 150.0))) continue;
      const Eigen::Vector3d p1 = emitter + tWater * d;
      const Eigen::Vector3d up(d.x(), -d.y(), d.z());
      const Eigen::Vector3d p2 = p1 + circleHit(p1, up, 150.0) * up;
      pixels.push_back(mirrored.rig().left.project(pose.inverse() * p2));
    }
    REQUIRE(pixels.size() > 100);
    for (std::size_t k = 1; k + 1 < pixels.size(); ++k) {
      const Eigen::Vector2d tangent = pixels[k + 1] - pixels[k - 1];
      if (tangent.norm() > 6.0 || tangent.norm() < 1e-6) continue;
      if (curvatureRadiusPx(pixels[k - 1], pixels[k], pixels[k + 1]) < 150.0) continue;
      const Eigen::Vector2d normal = Eigen::Vector2d(-tangent.y(), tangent.x()).normalized();
      const testing::StripeCut cut = cutAcross(light, pixels[k], normal, 5.0, 0.05);
      if (!(cut.peak > 3.0)) continue;
      sum += std::abs(cut.centroidPx);
      ++checked;
    }
    std::printf("water mirror %.0f mm: %d points, mean %.3f px\n", depthMm, checked,
                sum / std::max(checked, 1));
    REQUIRE(checked > 50);
    CHECK(sum / checked < 0.05);
    // Nothing lights the image where no mirrored ray lands.
    CHECK(largestAwayFrom(light, pixels, 8.0) <= 1.0);
  }
}

TEST_CASE("glare patches glow as bright as their lobe, where the truth lists them only",
          "[sim][glare]") {
  struct Case {
    double film, roughnessDeg, wallReflectance;
    std::uint64_t seed;
  };
  for (const Case c : {Case{0.1, 40.0, 0.1, 3}, Case{0.05, 30.0, 0.05, 12}}) {
    INFO("F0 " << c.film << " roughness " << c.roughnessDeg << " rho " << c.wallReflectance);
    ScenarioParams dry = noiseFree("clean_300");
    dry.seed = c.seed;
    dry.imaging.renderRgb = false;
    dry.imaging.textureContrast = 0.0;  // albedo 1: the glare-free image is the light itself
    dry.imaging.ambientDn = 60.0;
    dry.harsh.laserOffFrames = {1};
    ScenarioParams wet = dry;
    wet.reflection.glarePatchCount = 25;
    wet.reflection.glareAxialFromMm = -100.0;
    wet.reflection.glareAxialToMm = 400.0;
    wet.reflection.glareRadiusMinMm = 40.0;
    wet.reflection.glareRadiusMaxMm = 80.0;
    wet.reflection.glareFilmReflectance = c.film;
    wet.reflection.glareRoughnessDeg = c.roughnessDeg;
    wet.reflection.wallReflectance = c.wallReflectance;
    Simulator plain(dry);
    Simulator glaring(wet);
    FrameSet a, b;
    plain.render(1, a);
    glaring.render(1, b);
    const std::vector<GlarePatch>& patches = glaring.glarePatches();
    REQUIRE(patches.size() == 25);
    const geometry::RigidTransform pose = glaring.truth(1).pipeFromRig;  // on the axis, level
    const geometry::CameraModel& camera = glaring.rig().left;
    const double m2 = std::pow(std::tan(c.roughnessDeg * kRadPerDeg), 2.0);
    int inside = 0;
    int outside = 0;
    int matched = 0;
    for (int v = 2; v < camera.heightPx; v += 7) {
      for (int u = 2; u < camera.widthPx; u += 7) {
        const std::optional<Eigen::Vector2d> normalized = camera.unproject({u, v});
        REQUIRE(normalized);
        const Eigen::Vector3d dir =
            pose.rotation * Eigen::Vector3d(normalized->x(), normalized->y(), 1.0).normalized();
        const Eigen::Vector3d hit =
            pose.translation + circleHit(pose.translation, dir, 150.0) * dir;
        const double clockDeg = std::atan2(hit.x(), -hit.y()) / kRadPerDeg;
        double wetness = 0.0;  // the truth's patches: 1 within half the radius, 0 beyond it
        bool near = false;
        for (const GlarePatch& patch : patches) {
          double dClock = std::fmod(std::abs(clockDeg - patch.clockDeg), 360.0);
          dClock = std::min(dClock, 360.0 - dClock);
          const double distance = std::hypot(150.0 * dClock * kRadPerDeg, hit.z() - patch.axialMm);
          if (distance < patch.radiusMm + 3.0) near = true;
          if (distance < 0.4 * patch.radiusMm) wetness = 1.0;
        }
        const double glare =
            static_cast<double>(b.left.at<std::uint8_t>(v, u)) - a.left.at<std::uint8_t>(v, u);
        if (!near) {
          ++outside;
          CHECK(glare == 0.0);
          continue;
        }
        if (wetness < 1.0) continue;
        ++inside;
        // The glare-free image is black + the light's diffuse radiance cos(theta) (albedo 1).
        const double cosTheta = -dir.dot(-Eigen::Vector3d(hit.x(), hit.y(), 0.0).normalized());
        const double diffuse = a.left.at<std::uint8_t>(v, u) - dry.imaging.blackLevelDn;
        if (diffuse < 15.0 || b.left.at<std::uint8_t>(v, u) >= 250) continue;
        const double tan2 = (1.0 - cosTheta * cosTheta) / (cosTheta * cosTheta);
        const double lobe = c.film * std::exp(-tan2 / m2) /
                            (4.0 * c.wallReflectance * m2 * std::pow(cosTheta, 5.0));
        const double expected = diffuse / cosTheta * lobe;
        if (expected < 5.0) continue;
        ++matched;
        // 8-bit rounding of three images: +-1.5 DN, and 1/diffuse of it in the light's scale.
        CHECK(glare == Approx(expected).margin(1.5 + 0.6 * expected / diffuse));
      }
    }
    std::printf("glare F0 %.2f m %.0f deg: %d samples outside, %d inside, %d compared\n", c.film,
                c.roughnessDeg, outside, inside, matched);
    CHECK(outside > 1000);
    CHECK(matched > 30);
  }
}
