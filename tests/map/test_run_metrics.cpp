#include <cmath>
#include <numbers>

#include <catch2/catch.hpp>

#include "pipescan/map/run_metrics.h"

using pipescan::map::computeRingMetrics;
using pipescan::map::RunMetrics;
using pipescan::profile::RingScan;

namespace {

// A ring on the ellipse x = a sin t, y = -b cos t about its centre, `slots` equal-angle rays.
RingScan ellipseRing(double aMm, double bMm, int slots) {
  RingScan ring;
  ring.valid = true;
  ring.centerMm = {3.0, -2.0, 260.0};
  ring.points.resize(static_cast<std::size_t>(slots));
  for (int i = 0; i < slots; ++i) {
    const double t = 2.0 * std::numbers::pi * i / slots;
    auto& p = ring.points[static_cast<std::size_t>(i)];
    p.positionMm =
        (ring.centerMm + Eigen::Vector3d(aMm * std::sin(t), -bMm * std::cos(t), 0.0)).cast<float>();
    p.valid = true;
  }
  return ring;
}

}  // namespace

TEST_CASE("cross-section area and capacity loss of an ellipse", "[map][metrics]") {
  constexpr double a = 153.0;
  constexpr double b = 147.0;
  constexpr int slots = 720;
  const RingScan ring = ellipseRing(a, b, slots);
  const auto metrics = computeRingMetrics(ring, 300.0);
  REQUIRE(metrics.areaMm2);
  // An inscribed polygon of n vertices misses about 2 pi^2 / (3 n^2) of the area (1.3e-5 here);
  // float positions add ~1e-7.
  const double area = std::numbers::pi * a * b;
  CHECK(*metrics.areaMm2 == Approx(area).epsilon(5e-5));
  REQUIRE(metrics.capacityLossPct);
  CHECK(*metrics.capacityLossPct == Approx(100.0 * (1.0 - a * b / (150.0 * 150.0))).margin(0.01));
  CHECK_FALSE(computeRingMetrics(ring, std::nullopt).capacityLossPct);
}

TEST_CASE("no area across a gap wider than 30 degrees", "[map][metrics]") {
  RingScan ring = ellipseRing(150.0, 150.0, 360);
  for (int i = 100; i < 125; ++i) ring.points[static_cast<std::size_t>(i)].valid = false;  // 26 deg
  const auto narrow = computeRingMetrics(ring, 300.0);
  REQUIRE(narrow.areaMm2);
  // The chord over the gap cuts off R^2 (g - sin g) / 2, g = 26 deg.
  const double g = 26.0 * std::numbers::pi / 180.0;
  CHECK(*narrow.areaMm2 ==
        Approx(std::numbers::pi * 150.0 * 150.0 - 0.5 * 150.0 * 150.0 * (g - std::sin(g)))
            .epsilon(1e-3));
  for (int i = 125; i < 135; ++i) ring.points[static_cast<std::size_t>(i)].valid = false;  // 36 deg
  CHECK_FALSE(computeRingMetrics(ring, 300.0).areaMm2);
  // The gap that closes the polygon (around the last slot back to the first) counts too.
  RingScan wrap = ellipseRing(150.0, 150.0, 360);
  for (int i = 0; i < 20; ++i) wrap.points[static_cast<std::size_t>(i)].valid = false;
  for (int i = 340; i < 360; ++i) wrap.points[static_cast<std::size_t>(i)].valid = false;
  CHECK_FALSE(computeRingMetrics(wrap, 300.0).areaMm2);
}

TEST_CASE("per-run figures aggregate the rings' diameters and ovality", "[map][metrics]") {
  RunMetrics run;
  CHECK_FALSE(run.meanDiameterMm());
  const double ovalities[] = {0.5, 1.2, 0.8};
  const double diameters[] = {300.0, 299.0, 301.0};
  for (int i = 0; i < 3; ++i) {
    RingScan ring = ellipseRing(150.0, 150.0, 64);
    ring.distanceMm = 10.0 * i;
    ring.diameterMm = diameters[i];
    ring.minDiameterMm = diameters[i] - 2.0;
    ring.maxDiameterMm = diameters[i] + 3.0;
    ring.ovalityPct = ovalities[i];
    ring.coveragePct = 90.0;
    run.addRing(ring, computeRingMetrics(ring, 300.0));
  }
  RingScan lost;
  lost.valid = false;
  lost.distanceMm = 40.0;
  lost.coveragePct = 10.0;
  lost.diameterMm = 1000.0;  // garbage in an invalid ring must not count
  run.addRing(lost, computeRingMetrics(lost, 300.0));
  CHECK(run.rings() == 4);
  CHECK(run.validRings() == 3);
  CHECK(*run.meanDiameterMm() == Approx(300.0));
  CHECK(*run.minDiameterMm() == Approx(297.0));
  CHECK(*run.maxDiameterMm() == Approx(304.0));
  CHECK(*run.maxOvalityPct() == Approx(1.2));
  CHECK(*run.meanOvalityPct() == Approx(2.5 / 3.0));
  CHECK(*run.meanCoveragePct() == Approx((3 * 90.0 + 10.0) / 4.0));
  CHECK(*run.minDistanceMm() == Approx(0.0));
  CHECK(*run.maxDistanceMm() == Approx(20.0));
  REQUIRE(run.maxCapacityLossPct());
  CHECK(std::abs(*run.maxCapacityLossPct()) < 0.2);  // a 64-gon of radius 150 vs nominal 300
}
