#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <catch2/catch.hpp>

#include "pipescan/common/input_error.h"
#include "pipescan/sim/pipe_model.h"

using namespace pipescan::sim;

namespace {

// Diameter through the axis at clock c: r(c) + r(c + 180).
double diameterAt(const PipeModel& pipe, double clockDeg, double axialMm, bool defects) {
  const double a =
      defects ? pipe.wallRadiusMm(clockDeg, axialMm) : pipe.referenceRadiusMm(clockDeg);
  const double b = defects ? pipe.wallRadiusMm(clockDeg + 180.0, axialMm)
                           : pipe.referenceRadiusMm(clockDeg + 180.0);
  return a + b;
}

}  // namespace

TEST_CASE("ovality gives the expected min and max diameter and ASTM ovality", "[sim][pipe]") {
  // 2 % ovality of a 300 mm pipe, wider than high: 306 mm across (3 o'clock), 294 mm tall.
  const PipeModel pipe(300.0, 2.0, 90.0, {});
  double largest = 0.0;
  double smallest = 1e9;
  double largestClock = 0.0;
  for (int i = 0; i < 3600; ++i) {
    const double clock = 0.1 * i;
    const double d = diameterAt(pipe, clock, 0.0, false);
    if (d > largest) {
      largest = d;
      largestClock = clock;
    }
    smallest = std::min(smallest, d);
  }
  CHECK(largest == Approx(306.0).margin(1e-9));
  CHECK(smallest == Approx(294.0).margin(1e-9));
  CHECK(std::fmod(largestClock, 180.0) == Approx(90.0).margin(0.05));
  const double mean = 0.5 * (largest + smallest);
  CHECK(100.0 * (largest - mean) / mean == Approx(2.0).margin(1e-9));
  // Mean over clock of the polar diameter: r = R (1 - e^2) (1 + e^2 - 2 e cos 2a)^(-1/2)
  // averages to R (1 - 3 e^2 / 4) + O(e^4): 299.91 mm (e^4 terms: ~1e-5 mm).
  CHECK(pipe.meanDiameterMm(0.0, false) == Approx(300.0 * (1.0 - 0.75 * 0.02 * 0.02)).margin(1e-3));
}

TEST_CASE("a defect has its peak deviation on its plateau and its stated extent", "[sim][pipe]") {
  const Defect protrusion{DefectShape::Patch, 400.0, 60.0, 40.0, 20.0, 4.0, -3.0};
  const Defect hole{DefectShape::Round, 500.0, 150.0, 20.0, 0.0, 2.0, 3.0};
  const Defect joint{DefectShape::Band, 600.0, 0.0, 8.0, 0.0, 3.0, 2.5};
  const PipeModel pipe(300.0, 0.0, 90.0, {protrusion, hole, joint});
  const double radius = 150.0;
  // Protrusion: plateau 380..420 mm x 50..70 deg, raised-cosine edges of 4 mm.
  CHECK(pipe.deviationMm(60.0, 400.0) == Approx(-3.0).margin(1e-12));
  CHECK(pipe.deviationMm(69.9, 419.9) == Approx(-3.0).margin(1e-12));
  CHECK(pipe.deviationMm(60.0, 422.0) == Approx(-1.5).margin(1e-12));  // half way down the edge
  CHECK(pipe.deviationMm(60.0, 424.0) == Approx(0.0).margin(1e-12));
  CHECK(pipe.wallRadiusMm(60.0, 400.0) == Approx(radius - 3.0).margin(1e-12));
  const DefectExtent e = pipe.extent(0);
  CHECK(e.startMm == Approx(376.0));
  CHECK(e.endMm == Approx(424.0));
  const double edgeDeg = 4.0 / radius * 180.0 / std::numbers::pi;
  CHECK(e.clockFromDeg == Approx(50.0 - edgeDeg));
  CHECK(e.clockToDeg == Approx(70.0 + edgeDeg));
  CHECK(pipe.deviationMm(e.clockFromDeg - 0.01, 400.0) == 0.0);
  CHECK(pipe.deviationMm(e.clockFromDeg + 0.2, 400.0) < 0.0);
  // Hole: +3 mm (cavity) on a 20 mm disc, 2 mm edge.
  const double degPerMm = 180.0 / std::numbers::pi / radius;
  CHECK(pipe.deviationMm(150.0, 500.0) == Approx(3.0).margin(1e-12));
  CHECK(pipe.deviationMm(150.0 + 9.9 * degPerMm, 500.0) == Approx(3.0).margin(1e-12));
  CHECK(pipe.deviationMm(150.0, 511.0) == Approx(1.5).margin(1e-12));
  CHECK(pipe.deviationMm(150.0, 512.0) == Approx(0.0).margin(1e-12));
  CHECK(std::string(pipe.defects()[1].kindName()) == "cavity");
  // Joint: all the way round.
  for (double clock : {0.0, 91.0, 233.0}) CHECK(pipe.deviationMm(clock, 600.0) == Approx(2.5));
  CHECK(pipe.extent(2).clockToDeg - pipe.extent(2).clockFromDeg == Approx(360.0));
  CHECK(pipe.maxProtrusionMm() == Approx(3.0));
  CHECK(pipe.maxCavityMm() == Approx(3.0));
  // Mean diameter with the joint: the whole circumference is 2.5 mm further out.
  CHECK(pipe.meanDiameterMm(600.0, true) == Approx(305.0).margin(1e-9));
  CHECK(pipe.meanDiameterMm(600.0, false) == Approx(300.0).margin(1e-9));
}

TEST_CASE("the slopes the renderer uses match the height field's finite differences",
          "[sim][pipe]") {
  const Defect pit{DefectShape::Round, 300.0, 200.0, 0.0, 0.0, 12.0, 4.0};
  const PipeModel pipe(600.0, 0.8, 80.0, {pit});
  const double radius = 300.0;
  for (const auto& [clockDeg, axial] : {std::pair{200.5, 303.0}, std::pair{199.0, 296.0}}) {
    double arc = 0.0;
    double axialSlope = 0.0;
    int dominant = -1;
    const double clock = clockDeg * std::numbers::pi / 180.0;
    pipe.deviationWithSlopes(clock, axial, arc, axialSlope, dominant);
    const double h = 1e-4;
    const double dz =
        (pipe.deviationMm(clockDeg, axial + h) - pipe.deviationMm(clockDeg, axial - h)) / (2 * h);
    const double dDeg = h / radius * 180.0 / std::numbers::pi;
    const double ds =
        (pipe.deviationMm(clockDeg + dDeg, axial) - pipe.deviationMm(clockDeg - dDeg, axial)) /
        (2 * h);
    CHECK(dominant == 0);
    CHECK(axialSlope == Approx(dz).margin(1e-6));
    CHECK(arc == Approx(ds).margin(1e-6));
  }
}

TEST_CASE("standing water lies at its depth above the invert", "[sim][pipe]") {
  const PipeModel dry(300.0, 0.0, 90.0, {});
  CHECK_FALSE(dry.waterSurfaceYMm().has_value());
  const PipeModel wet(300.0, 2.0, 90.0, {}, 30.0);
  // Invert of the oval: the minor semi-axis, 147 mm below the axis.
  REQUIRE(wet.waterSurfaceYMm().has_value());
  CHECK(*wet.waterSurfaceYMm() == Approx(147.0 - 30.0).margin(1e-9));
}

TEST_CASE("an unusable pipe or defect is refused with the key named", "[sim][pipe]") {
  CHECK_THROWS_WITH(PipeModel(-1.0, 0.0, 0.0, {}), Catch::Contains("nominal_diameter_mm"));
  CHECK_THROWS_WITH(PipeModel(300.0, 25.0, 0.0, {}), Catch::Contains("ovality_pct"));
  const Defect noEdge{DefectShape::Patch, 100.0, 0.0, 10.0, 10.0, 0.0, -2.0};
  CHECK_THROWS_AS(PipeModel(300.0, 0.0, 0.0, {noEdge}), pipescan::InputError);
  CHECK_THROWS_WITH(PipeModel(300.0, 0.0, 0.0, {noEdge}), Catch::Contains("edge_mm"));
}
