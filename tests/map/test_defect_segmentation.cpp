#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "map/synthetic_pipe.h"
#include "pipescan/common/input_error.h"
#include "pipescan/map/defect_segmenter.h"
#include "pipescan/map/deviation_map.h"

using pipescan::map::Defect;
using pipescan::map::DefectKind;
using pipescan::map::DefectOptions;
using pipescan::map::DefectSegmenter;
using pipescan::map::DeviationMap;
using pipescan::map::DeviationMapOptions;
using pipescan::testing::RingSampling;
using pipescan::testing::SyntheticDefect;
using pipescan::testing::SyntheticPipe;

namespace {

// Acceptance figures of the issue (the paper's +-1 mm, tightened): peak depth within 0.5 mm,
// axial and clock extents within 5 mm of the truth.
constexpr double kPeakToleranceMm = 0.5;
constexpr double kExtentToleranceMm = 5.0;

std::vector<Defect> scan(const SyntheticPipe& pipe, double fromMm, double toMm, double stepMm,
                         const RingSampling& sampling, unsigned seed,
                         const DeviationMapOptions& options = {}) {
  DeviationMap map(options);
  std::mt19937 random(seed);
  std::int64_t frame = 0;
  for (double d = fromMm; d <= toMm; d += stepMm) {
    map.addRing(pipescan::testing::sampleRing(pipe, d, sampling, random, frame++));
  }
  map.finish();
  return map.defects();
}

// Signed arc (mm, at radius r) from clock a to clock b, the short way.
double arcMm(double aDeg, double bDeg, double radiusMm) {
  double d = std::fmod(bDeg - aDeg + 540.0, 360.0) - 180.0;
  return d * std::numbers::pi / 180.0 * radiusMm;
}

bool overlaps(const Defect& found, const SyntheticDefect& truth) {
  const bool axial = found.startMm < truth.endMm && found.endMm > truth.startMm;
  const double truthCentre = truth.clockFromDeg + 0.5 * pipescan::testing::clockwiseDeg(
                                                            truth.clockFromDeg, truth.clockToDeg);
  const double into = pipescan::testing::clockwiseDeg(found.clockFromDeg, truthCentre);
  return axial && into <= found.clockExtentDeg();
}

void checkFoundAccurately(const std::vector<Defect>& found, const SyntheticPipe& pipe) {
  REQUIRE(found.size() == pipe.defects.size());
  for (const SyntheticDefect& truth : pipe.defects) {
    const auto match = std::find_if(found.begin(), found.end(),
                                    [&](const Defect& d) { return overlaps(d, truth); });
    REQUIRE(match != found.end());
    INFO("truth at " << truth.startMm << " mm, depth " << truth.depthMm << " mm; found peak "
                     << match->peakMm << ", " << match->startMm << ".." << match->endMm << " mm, "
                     << match->clockFromDeg << ".." << match->clockToDeg << " deg");
    CHECK(match->kind == (truth.depthMm > 0.0 ? DefectKind::Cavity : DefectKind::Protrusion));
    CHECK(std::abs(match->peakMm - truth.depthMm) <= kPeakToleranceMm);
    CHECK(std::abs(match->startMm - truth.startMm) <= kExtentToleranceMm);
    CHECK(std::abs(match->endMm - truth.endMm) <= kExtentToleranceMm);
    CHECK(std::abs(arcMm(truth.clockFromDeg, match->clockFromDeg, pipe.radiusMm)) <=
          kExtentToleranceMm);
    CHECK(std::abs(arcMm(truth.clockToDeg, match->clockToDeg, pipe.radiusMm)) <=
          kExtentToleranceMm);
  }
  // defects.csv order: by distance, numbered from 1.
  for (std::size_t i = 0; i < found.size(); ++i) {
    CHECK(found[i].id == static_cast<int>(i + 1));
    if (i > 0) CHECK(found[i - 1].startMm <= found[i].startMm);
  }
}

// The paper's artificial defects on its 300 mm PVC pipe.
SyntheticPipe paperDefects() {
  SyntheticPipe pipe;
  pipe.radiusMm = 150.0;
  const double r = pipe.radiusMm;
  pipe.defects = {pipescan::testing::plate(100.0, 40.0, 45.0, 40.0, -3.0, r),
                  pipescan::testing::plate(200.0, 50.0, 200.0, 50.0, -10.0, r),
                  pipescan::testing::plate(320.0, 30.0, 300.0, 30.0, 3.0, r)};
  return pipe;
}

}  // namespace

TEST_CASE("the paper's artificial defects are found with their depth and extent",
          "[map][defects]") {
  const SyntheticPipe pipe = paperDefects();
  RingSampling sampling;
  sampling.noiseMm = 0.2;
  sampling.outlierFraction = 0.005;
  SECTION("robot centred and straight, a ring per mm") {
    checkFoundAccurately(scan(pipe, 0.0, 420.0, 1.0, sampling, 1), pipe);
  }
  SECTION("robot yawed and pitched in the pipe, noisier points, some rays lost") {
    sampling.yawDeg = 3.0;
    sampling.pitchDeg = -2.0;
    sampling.noiseMm = 0.3;
    sampling.invalidFraction = 0.05;
    checkFoundAccurately(scan(pipe, 0.0, 420.0, 1.0, sampling, 2), pipe);
  }
  SECTION("rings 1.7 mm apart (faster robot): gaps between rows are filled") {
    checkFoundAccurately(scan(pipe, 0.0, 420.0, 1.7, sampling, 3), pipe);
  }
  SECTION("fewer rays (360) than clock columns (720): gaps between columns are filled") {
    sampling.points = 360;
    checkFoundAccurately(scan(pipe, 0.0, 420.0, 1.0, sampling, 4), pipe);
  }
}

TEST_CASE("corrosion pits 2 mm deep and 5 to 10 mm wide are found", "[map][defects]") {
  for (const double radiusMm : {150.0, 300.0}) {  // the paper's 300 mm and 600 mm pipes
    DYNAMIC_SECTION("pipe diameter " << 2.0 * radiusMm << " mm") {
      SyntheticPipe pipe;
      pipe.radiusMm = radiusMm;
      pipe.defects = {pipescan::testing::pit(40.0, 30.0, 5.0, 2.0, radiusMm),
                      pipescan::testing::pit(80.0, 120.0, 8.0, 2.0, radiusMm),
                      pipescan::testing::pit(120.0, 250.0, 10.0, 2.5, radiusMm),
                      pipescan::testing::pit(160.0, 345.0, 6.0, 3.0, radiusMm)};
      RingSampling sampling;
      sampling.points = radiusMm > 200.0 ? 3000 : 1500;  // ~0.6 mm between points
      sampling.noiseMm = 0.2;
      sampling.outlierFraction = 0.003;
      const std::vector<Defect> found = scan(pipe, 0.0, 200.0, 1.0, sampling, 11);
      CHECK(found.size() == pipe.defects.size());
      for (const SyntheticDefect& truth : pipe.defects) {
        const auto match = std::find_if(found.begin(), found.end(),
                                        [&](const Defect& d) { return overlaps(d, truth); });
        INFO("pit at " << 0.5 * (truth.startMm + truth.endMm) << " mm, depth " << truth.depthMm);
        REQUIRE(match != found.end());
        CHECK(match->kind == DefectKind::Cavity);
        // The peak is a mean over cells (a 0.5 deg column is 1.3 mm of wall at this radius and
        // 2.6 mm at twice it) and over the ~3 x 3 mm peak window, so a pit narrower than that
        // reads shallower. The dish D (1 - rho^2) averaged over a window Wx x Wy whose centre is
        // at most half a cell (cx / 2, row / 2) from the pit's centre is at least
        // D (1 - (cx^2 / 4 + Wx^2 / 12 + row^2 / 4 + Wy^2 / 12) / a^2), a the pit radius; less
        // three sigma of the window's noise (>= 4 points of 0.2 mm).
        const double cellArcMm = radiusMm * 0.5 * std::numbers::pi / 180.0;
        const double windowArcMm = (cellArcMm < 1.5 ? 3.0 : 1.0) * cellArcMm;  // 3 or 1 columns
        const double a = 0.5 * (truth.endMm - truth.startMm);
        const double spread =
            cellArcMm * cellArcMm / 4.0 + windowArcMm * windowArcMm / 12.0 + 0.25 + 9.0 / 12.0;
        const double lowest = truth.depthMm * (1.0 - spread / (a * a)) - 3.0 * 0.2 / 2.0;
        CHECK(match->peakMm >= lowest);
        CHECK(match->peakMm <= truth.depthMm + kPeakToleranceMm);
      }
    }
  }
}

TEST_CASE("a clean pipe gives no defect: noise, outliers, ovality and a wandering robot",
          "[map][defects]") {
  SyntheticPipe pipe;
  RingSampling sampling;
  sampling.noiseMm = 0.3;
  sampling.outlierFraction = 0.01;
  sampling.invalidFraction = 0.03;
  SECTION("round pipe") {
    CHECK(scan(pipe, 0.0, 800.0, 1.0, sampling, 21).empty());
  }
  SECTION("1 % oval pipe (deviation +-1.5 mm from the fitted circle), robot tilted") {
    pipe.ovalityAmplitudeMm = 1.5;
    sampling.yawDeg = -2.0;
    sampling.pitchDeg = 3.0;
    CHECK(scan(pipe, 0.0, 800.0, 1.0, sampling, 22).empty());
  }
  SECTION("a shape the scan core's fit left in the local deviation is removed") {
    sampling.localMisfitMm = 1.5;
    CHECK(scan(pipe, 0.0, 300.0, 1.0, sampling, 23).empty());
    // Without the second pass the misfit would be reported as defects.
    DeviationMapOptions raw;
    raw.filter.shapeHarmonics = 0;
    CHECK_FALSE(scan(pipe, 0.0, 300.0, 1.0, sampling, 23, raw).empty());
  }
}

TEST_CASE("a defect across 12 o'clock is one defect with a wrapped clock extent",
          "[map][defects]") {
  SyntheticPipe pipe;
  pipe.defects = {pipescan::testing::plate(60.0, 30.0, 0.0, 40.0, 3.0, pipe.radiusMm)};
  RingSampling sampling;
  sampling.noiseMm = 0.2;
  const std::vector<Defect> found = scan(pipe, 0.0, 150.0, 1.0, sampling, 31);
  checkFoundAccurately(found, pipe);
  REQUIRE(found.size() == 1);
  CHECK(found[0].clockToDeg < found[0].clockFromDeg);  // spans 12 o'clock
  CHECK(found[0].clockExtentDeg() == Approx(40.0 / 150.0 * 180.0 / std::numbers::pi).margin(2.0));
  CHECK(found[0].widthMm == Approx(40.0).margin(kExtentToleranceMm));
  // Wall area of a 30 x 40 mm plate.
  CHECK(found[0].areaMm2 == Approx(1200.0).margin(0.2 * 1200.0));
}

TEST_CASE("regions are merged across rows, split by sign, and closed all round", "[map][defects]") {
  constexpr int kBins = 360;
  DefectOptions options;
  options.minAreaMm2 = 0.0;
  options.peakWindowMm = 0.0;
  DefectSegmenter segmenter(kBins, 1.0, options);
  std::vector<float> row(kBins);
  std::int64_t index = 0;
  auto push = [&] { segmenter.pushRow(index++, row, 150.0); };
  // A "U": two arms (columns 10-12 and 20-22) over 5 rows, joined by a bottom bar; next to it
  // a protrusion touching the right arm (same cells' neighbours, opposite sign).
  for (int r = 0; r < 6; ++r) {
    std::fill(row.begin(), row.end(), 0.0f);
    for (int c = 10; c <= 12; ++c) row[c] = 2.0f;
    for (int c = 20; c <= 22; ++c) row[c] = 2.0f;
    if (r == 5) {
      for (int c = 10; c <= 22; ++c) row[c] = 2.0f;
    }
    for (int c = 23; c <= 25; ++c) row[c] = -1.5f;
    push();
  }
  // A band all round the pipe, then a region straddling 0 deg.
  std::fill(row.begin(), row.end(), 0.0f);
  push();
  std::fill(row.begin(), row.end(), 1.2f);
  push();
  std::fill(row.begin(), row.end(), 0.0f);
  push();
  for (int c = 355; c < 360; ++c) row[c] = 3.0f;
  for (int c = 0; c < 4; ++c) row[c] = 3.0f;
  push();
  push();
  std::fill(row.begin(), row.end(), 0.0f);
  push();
  // A region only ever beyond the extent threshold, never reaching the seed: not a defect.
  for (int c = 100; c < 110; ++c) row[c] = 0.8f;
  push();
  segmenter.finish();
  auto defects = segmenter.defects();
  REQUIRE(defects.size() == 4);
  std::sort(defects.begin(), defects.end(), [](const Defect& a, const Defect& b) {
    return a.startMm != b.startMm ? a.startMm < b.startMm : a.clockFromDeg < b.clockFromDeg;
  });
  const Defect& u = defects[0];
  CHECK(u.kind == DefectKind::Cavity);
  CHECK(u.cells == 5 * 6 + 13);
  CHECK(u.clockFromDeg == Approx(10.0));
  CHECK(u.clockToDeg == Approx(23.0));
  CHECK(u.startMm == Approx(0.0));
  CHECK(u.endMm == Approx(6.0));
  const Defect& bump = defects[1];
  CHECK(bump.kind == DefectKind::Protrusion);
  CHECK(bump.peakMm == Approx(-1.5));
  CHECK(bump.cells == 18);
  const Defect& band = defects[2];
  CHECK(band.clockFromDeg == Approx(0.0));
  CHECK(band.clockToDeg == Approx(360.0));
  CHECK(band.cells == kBins);
  CHECK(band.areaMm2 == Approx(2.0 * std::numbers::pi * 150.0 * 1.0));
  const Defect& wrapped = defects[3];
  CHECK(wrapped.cells == 18);
  CHECK(wrapped.clockFromDeg == Approx(355.0));
  CHECK(wrapped.clockToDeg == Approx(4.0));
  CHECK(wrapped.peakMm == Approx(3.0));
}

TEST_CASE("a snapshot is a finished copy and the map goes on unchanged", "[map][defects]") {
  const SyntheticPipe pipe = paperDefects();
  RingSampling sampling;
  sampling.points = 720;
  DeviationMap withSnapshots{DeviationMapOptions{}};
  DeviationMap plain{DeviationMapOptions{}};
  std::mt19937 a(5);
  std::mt19937 b(5);
  for (double d = 0.0; d <= 420.0; d += 1.0) {
    withSnapshots.addRing(pipescan::testing::sampleRing(pipe, d, sampling, a));
    plain.addRing(pipescan::testing::sampleRing(pipe, d, sampling, b));
    if (d == 230.0) {
      const DeviationMap snapshot = withSnapshots.finishedCopy();
      CHECK(snapshot.finished());
      CHECK_FALSE(withSnapshots.finished());
      // The 3 mm protrusion is complete; the 10 mm one is reported as far as it has come.
      REQUIRE(snapshot.defects().size() == 2);
      CHECK(snapshot.defects()[1].peakMm < -9.0);
      CHECK(snapshot.defects()[1].endMm < 240.0);
    }
  }
  withSnapshots.finish();
  plain.finish();
  REQUIRE(withSnapshots.defects().size() == plain.defects().size());
  for (std::size_t i = 0; i < plain.defects().size(); ++i) {
    CHECK(withSnapshots.defects()[i].peakMm == plain.defects()[i].peakMm);
    CHECK(withSnapshots.defects()[i].startMm == plain.defects()[i].startMm);
  }
}

TEST_CASE("a broad, shallow material loss is a defect though it never reaches the threshold",
          "[map][defects]") {
  // Corrosion that took 0.6-0.9 mm off a large area: below the 1 mm seed threshold everywhere,
  // but hundreds of cells past the 0.5 mm extent threshold, which noise never connects.
  for (const double radiusMm : {150.0, 300.0}) {
    for (const double depthMm : {0.65, 0.9}) {
      DYNAMIC_SECTION("radius " << radiusMm << " mm, depth " << depthMm << " mm") {
        SyntheticPipe pipe;
        pipe.radiusMm = radiusMm;
        SyntheticDefect loss;  // 60 mm along, 40 deg around
        loss.startMm = 100.0;
        loss.endMm = 160.0;
        loss.clockFromDeg = 200.0;
        loss.clockToDeg = 240.0;
        loss.depthMm = depthMm;
        pipe.defects = {loss};
        RingSampling sampling;
        sampling.points = radiusMm > 200.0 ? 3000 : 1500;
        sampling.noiseMm = 0.08;
        sampling.outlierFraction = 0.003;
        const std::vector<Defect> found =
            scan(pipe, 0.0, 260.0, 1.0, sampling, static_cast<unsigned>(31 + 10 * depthMm));
        REQUIRE(found.size() == 1);
        CHECK(found[0].kind == DefectKind::Cavity);
        CHECK(std::abs(found[0].startMm - loss.startMm) <= kExtentToleranceMm);
        CHECK(std::abs(found[0].endMm - loss.endMm) <= kExtentToleranceMm);
        CHECK(std::abs(found[0].peakMm - depthMm) <= 0.2);
        // Without the broad-area rule a loss well below the threshold (by 4 sigma of the
        // noise) is missed; one closer to it may be seeded by a noisy cell.
        if (depthMm < 0.7) {
          DeviationMapOptions narrow;
          narrow.defects.broadAreaMm2 = 0.0;
          CHECK(scan(pipe, 0.0, 260.0, 1.0, sampling, 31, narrow).empty());
        }
      }
    }
  }
}

TEST_CASE("an all-round band is a defect but a step in diameter is not", "[map][defects]") {
  // The scan core's circle fit follows a change all round the wall, so each ring's own
  // deviation does not show it; the rings' radius against its median along the pipe does.
  SyntheticPipe pipe;
  SyntheticDefect joint;  // an open joint: 8 mm long, 2.5 mm deep, all round
  joint.startMm = 150.0;
  joint.endMm = 158.0;
  joint.depthMm = 2.5;
  joint.allRound = true;
  SyntheticDefect section;  // from 300 mm on, a pipe section 4 mm wider in radius
  section.startMm = 300.0;
  section.endMm = 1e9;
  section.depthMm = 4.0;
  section.allRound = true;
  pipe.defects = {joint, section};
  RingSampling sampling;
  sampling.points = 720;
  const std::vector<Defect> found = scan(pipe, 0.0, 480.0, 1.0, sampling, 51);
  REQUIRE(found.size() == 1);
  CHECK(found[0].kind == DefectKind::Cavity);
  CHECK(found[0].clockFromDeg == 0.0);
  CHECK(found[0].clockToDeg == 360.0);
  CHECK(std::abs(found[0].startMm - joint.startMm) <= kExtentToleranceMm);
  CHECK(std::abs(found[0].endMm - joint.endMm) <= kExtentToleranceMm);
  CHECK(std::abs(found[0].peakMm - joint.depthMm) <= kPeakToleranceMm);
  DeviationMapOptions off;
  off.bandWindowMm = 0.0;
  CHECK(scan(pipe, 0.0, 480.0, 1.0, sampling, 51, off).empty());
}

TEST_CASE("points the scan core marks as poorly seen can be left out", "[map][defects]") {
  // A clean pipe where, over 20 rings, the stripe behind an imagined protrusion is only partly
  // seen: those points read 3 mm inwards and carry quality 0.2.
  SyntheticPipe pipe;
  RingSampling sampling;
  sampling.points = 720;
  auto run = [&](double minQuality) {
    DeviationMapOptions options;
    options.minPointQuality = minQuality;
    DeviationMap map(options);
    std::mt19937 random(41);
    for (double d = 0.0; d <= 150.0; d += 1.0) {
      auto ring = pipescan::testing::sampleRing(pipe, d, sampling, random);
      if (d >= 60.0 && d < 80.0) {
        for (int i = 100; i < 140; ++i) {
          auto& point = ring.points[static_cast<std::size_t>(i)];
          point.localDeviationMm -= 3.0f;
          point.deviationMm -= 3.0f;
          point.quality = 0.2f;
        }
      }
      map.addRing(ring);
    }
    map.finish();
    CHECK(map.pointsLowQuality() == (minQuality > 0.2 ? 20 * 40 : 0));
    return map.defects().size();
  };
  CHECK(run(0.0) == 1);
  CHECK(run(0.5) == 0);
}

TEST_CASE("options out of range are refused with the option named", "[map][defects]") {
  DeviationMapOptions options;
  options.clockBinDeg = 0.7;  // 360 / 0.7 is not whole
  CHECK_THROWS_WITH(DeviationMap(options), Catch::Contains("clock_bin_deg"));
  options = {};
  options.defects.extentThresholdMm = 2.0;  // above the threshold
  CHECK_THROWS_WITH(DeviationMap(options), Catch::Contains("extent_threshold_mm"));
  options = {};
  options.defects.broadAreaMm2 = -1.0;
  CHECK_THROWS_WITH(DeviationMap(options), Catch::Contains("broad_area_mm2"));
  options = {};
  options.filter.shapeHarmonics = 7;
  CHECK_THROWS_AS(DeviationMap(options), pipescan::InputError);
}

namespace {

pipescan::map::Defect boxDefect(pipescan::map::DefectKind kind, double start, double end,
                                double from, double to, double peak) {
  pipescan::map::Defect defect;
  defect.kind = kind;
  defect.startMm = start;
  defect.endMm = end;
  defect.clockFromDeg = from;
  defect.clockToDeg = to;
  defect.peakMm = peak;
  defect.areaMm2 = (end - start) * 10.0;
  defect.cells = 10;
  defect.widthMm = defect.clockExtentDeg() * 2.6;
  return defect;
}

}  // namespace

TEST_CASE("a fragment split off a defect by missing cells rejoins it, and only of its kind") {
  using pipescan::map::DefectKind;
  // tools/demo's 3 mm hole came out as 218-240 mm, 144-152.5 deg plus a 218-221 mm sliver.
  std::vector<pipescan::map::Defect> defects = {
      boxDefect(DefectKind::Cavity, 218.0, 240.0, 144.0, 152.5, 3.09),
      boxDefect(DefectKind::Cavity, 218.0, 221.0, 145.0, 146.0, 0.86),
      boxDefect(DefectKind::Protrusion, 219.0, 230.0, 146.0, 150.0, -2.0),  // other kind
      boxDefect(DefectKind::Cavity, 300.0, 320.0, 144.0, 152.0, 2.0),       // far along
      boxDefect(DefectKind::Cavity, 219.0, 225.0, 200.0, 210.0, 1.5),       // far around
  };
  pipescan::map::mergeTouchingDefects(defects, 2.0, 3.0);
  REQUIRE(defects.size() == 4);
  CHECK(defects[0].startMm == 218.0);
  CHECK(defects[0].endMm == 240.0);
  CHECK(defects[0].clockFromDeg == 144.0);
  CHECK(defects[0].clockToDeg == 152.5);
  CHECK(defects[0].peakMm == 3.09);
  CHECK(defects[0].cells == 20);

  // Across 12 o'clock: 350-10 deg and 8-20 deg touch and become 350-20 deg.
  std::vector<pipescan::map::Defect> wrapping = {
      boxDefect(DefectKind::Protrusion, 10.0, 20.0, 350.0, 10.0, -1.0),
      boxDefect(DefectKind::Protrusion, 15.0, 30.0, 8.0, 20.0, -4.0),
  };
  pipescan::map::mergeTouchingDefects(wrapping, 2.0, 3.0);
  REQUIRE(wrapping.size() == 1);
  CHECK(wrapping[0].clockFromDeg == 350.0);
  CHECK(wrapping[0].clockToDeg == Approx(20.0));
  CHECK(wrapping[0].startMm == 10.0);
  CHECK(wrapping[0].endMm == 30.0);
  CHECK(wrapping[0].peakMm == -4.0);
}
