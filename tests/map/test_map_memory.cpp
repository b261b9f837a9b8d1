#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "map/synthetic_pipe.h"
#include "pipescan/map/deviation_map.h"
#include "pipescan/map/map_overview.h"
#include "pipescan/map/profile_series.h"

using pipescan::map::DeviationMap;
using pipescan::map::DeviationMapOptions;
using pipescan::map::MapOverview;
using pipescan::map::OverviewCell;
using pipescan::map::ProfileSeries;

TEST_CASE("the deviation map's memory does not grow with the run", "[map][memory]") {
  const DeviationMapOptions options;
  DeviationMap map(options);
  pipescan::testing::SyntheticPipe pipe;
  pipe.defects = {pipescan::testing::plate(15000.0, 30.0, 90.0, 30.0, 3.0, pipe.radiusMm)};
  pipescan::testing::RingSampling sampling;
  sampling.points = 720;  // one point per 0.5 deg column
  std::mt19937 random(3);
  // 21 m of pipe, a ring every 3 mm (the empty rows between are interpolated).
  std::size_t afterWarmUp = 0;
  for (int i = 0; i < 7000; ++i) {
    map.addRing(pipescan::testing::sampleRing(pipe, 3.0 * i, sampling, random, i));
    if (i == 500) afterWarmUp = map.memoryBytes();
  }
  CHECK(map.memoryBytes() == afterWarmUp);
  // The bound, from the options alone: the open window's per-cell sums (28 bytes a cell), the
  // overview (6 bytes a cell) and, for the segmenter, per-column rows and labels plus a pool of
  // 2 * bins + 4 regions (under 1 MB at 720 columns).
  const std::size_t bins = 720;
  const std::size_t bound =
      bins * static_cast<std::size_t>(options.windowRows) * 28 +
      bins * static_cast<std::size_t>(options.overviewMaxRows) * sizeof(OverviewCell) + (1u << 20);
  CHECK(map.memoryBytes() <= bound);
  map.finish();
  // 21 m at 1 mm rows is ~21000 rows: the overview halved its resolution until it fit.
  CHECK(map.overview().rows() <= options.overviewMaxRows);
  CHECK(map.overview().rowLengthMm() >= 16.0);
  CHECK(map.overview().rows() * map.overview().rowLengthMm() >= 20990.0);
  // The 3 mm hole 15 m in is still found at full resolution.
  REQUIRE(map.defects().size() == 1);
  CHECK(map.defects()[0].startMm == Approx(15000.0).margin(3.0));
  CHECK(map.defects()[0].peakMm == Approx(3.0).margin(0.5));
}

TEST_CASE("the overview keeps a small defect visible when it merges rows", "[map][memory]") {
  MapOverview overview(8, 1.0, 4);
  std::vector<float> deviation(8, 0.1f);
  std::vector<std::uint8_t> colour(24, 100);
  std::vector<std::uint8_t> hasColour(8, 1);
  for (int row = 0; row < 16; ++row) {
    deviation[3] = row == 9 ? -2.5f : 0.1f;  // one protruding cell in row 9
    colour[0] = static_cast<std::uint8_t>(row * 10);
    overview.pushRow(row, deviation, colour, hasColour);
  }
  overview.finish();
  CHECK(overview.rows() == 4);
  CHECK(overview.rowLengthMm() == Approx(4.0));
  CHECK(overview.startMm() == Approx(0.0));
  // Row 9 lies in merged row 2 (rows 8-11): its extreme survives, its neighbours keep 0.1.
  CHECK(*overview.deviationMm(2, 3) == Approx(-2.5f));
  CHECK(*overview.deviationMm(1, 3) == Approx(0.1f));
  // Colours are averaged: rows 0-3 had blue 0, 10, 20, 30.
  CHECK(overview.cell(0, 0).blue == 15);
}

TEST_CASE("the profile series stays within its bins on a long run", "[map][memory]") {
  ProfileSeries series(1.0, 64);
  pipescan::profile::RingScan ring;
  ring.valid = true;
  ring.diameterMm = 300.0;
  ring.minDiameterMm = 299.0;
  ring.maxDiameterMm = 301.0;
  const std::size_t memory = series.memoryBytes();
  for (int i = 0; i < 1000; ++i) {
    ring.distanceMm = static_cast<double>(i);
    ring.ovalityPct = i == 700 ? 2.0 : 0.3;
    series.addRing(ring);
  }
  // The robot backs up over the start: still covered.
  ring.distanceMm = -5.0;
  series.addRing(ring);
  CHECK(series.memoryBytes() == memory);
  const auto bins = series.bins();
  CHECK(bins.size() <= 64);
  CHECK(series.binMm() >= 1000.0 / 64.0);
  std::int64_t rings = 0;
  double maxOvality = 0.0;
  for (const auto& bin : bins) {
    rings += bin.rings;
    maxOvality = std::max(maxOvality, bin.maxOvalityPct);
    CHECK(bin.meanDiameterMm == Approx(300.0));
  }
  CHECK(rings == 1001);
  CHECK(maxOvality == Approx(2.0));
  CHECK(bins.front().startMm <= -5.0);
}
