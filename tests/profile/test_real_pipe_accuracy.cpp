// Issue 13's figures against the simulator's ground truth, on the real-pipe scenarios with their
// seeds and parameters varied (tests/support/scenario_score.h scores every ring; pipescan-score
// prints the same figures for the closing notes). Each case renders a few hundred frames: they
// are the slowest of the profile tests, a minute or two each on one core.
#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include "pipescan/sim/scenario.h"
#include "support/scenario_score.h"

using namespace pipescan;
using testing::ScenarioScore;
using testing::ScoreOptions;

namespace {

ScenarioScore scoreWithSeed(const std::string& scenario, std::uint64_t seed,
                            const ScoreOptions& options,
                            void (*vary)(sim::ScenarioParams&, std::uint64_t) = nullptr) {
  sim::ScenarioParams params = sim::makeScenario(scenario);
  params.seed = seed;
  if (vary) vary(params, seed);
  return testing::scoreScenario(params, options);
}

}  // namespace

// Every ring effect at once: a 20x uneven ring with blooming hot sectors and speckle, a mirror
// ring off the wet invert, glare, 20 mm of water and debris, the plane estimated online, colour
// at half rate; the paper's defects. The brightness pattern, noise and texture change with the
// seed, and so do the water depth and the robot's offset.
TEST_CASE("A wet, unevenly lit 300 mm sewer is measured within 0.2 mm, its wall within 0.3 mm",
          "[accuracy][profile][real]") {
  for (const std::uint64_t seed : {3u, 8u}) {
    ScoreOptions options;
    options.defects = true;
    options.settleMm = 20.0;
    const ScenarioScore s =
        scoreWithSeed("real_300", seed, options, [](sim::ScenarioParams& p, std::uint64_t k) {
          p.harsh.waterDepthMm = 15.0 + 3.0 * (k % 4);
          p.motion.offsetRightMm += static_cast<double>(k % 3);
        });
    INFO("real_300 seed " << seed << ": " << s.summary());
    CHECK(s.invalidWithLaser == 0);
    CHECK(s.diameterRmseMm <= 0.2);  // issue 13's bar
    CHECK(s.pointRmseMm <= 0.3);     // issue 13's bar, points within 3 mm of the wall
    // Issue 13 asks 98 % and no gross point (a reflection taken for the wall) and no false
    // defect; the mirror ring where it crosses the faintest sector still wins there (open
    // work): these guard what holds today.
    CHECK(s.coverageMedianPct >= 90.0);
    REQUIRE(s.defects.size() >= 2);  // the third may lie under this seed's deeper water
    for (const testing::DefectScore& d : s.defects) {
      INFO("defect " << d.trueIndex << " true " << d.truePeakMm << " reported "
                     << d.reportedPeakMm);
      CHECK(d.detected);
      CHECK(std::abs(d.reportedPeakMm - d.truePeakMm) <= 0.3);  // issue 13's bar
    }
  }
}

// The robot yawed 3 deg and pitched -2 deg in a 3 % oval pipe while its path side-slips up to
// 2 deg: the section perpendicular to the axis, from what the data shows. Scored after the
// axis estimate's first 300 mm.
TEST_CASE("An oblique crawler side-slipping in an oval pipe: diameter and ovality unbiased",
          "[accuracy][profile][real]") {
  for (const std::uint64_t seed : {2u, 5u}) {
    ScoreOptions options;
    options.step = 2;
    options.settleMm = 300.0;
    const ScenarioScore s = scoreWithSeed("oblique_oval_300", seed, options,
                                          [](sim::ScenarioParams& p, std::uint64_t k) {
                                            p.frameCount = 700;
                                            p.pipe.ovalityAxisDeg += 20.0 * static_cast<double>(k);
                                          });
    INFO("oblique_oval_300 seed " << seed << ": " << s.summary());
    CHECK(s.scoredRings >= 150);
    // Issue 13's bar is 0.2 mm: met with the true travel direction (test_cross_section.cpp),
    // not yet with the visual odometry's, which is not fed to the axis estimate (open work).
    CHECK(std::abs(s.diameterBiasMm) <= 0.25);
    CHECK(s.ovalityErrorWorstPct <= 0.1);  // issue 13's bar
  }
}

// A steady right-camera lag while the rig shakes makes the stereo err coherently: every ring
// is still measured (by the laser plane) and covers the wall.
TEST_CASE("Cameras exposing 5 ms apart on a shaking crawler still give every ring",
          "[accuracy][profile][real]") {
  for (const std::uint64_t seed : {4u, 9u}) {
    ScoreOptions options;
    options.frames = 120;
    options.settleMm = 20.0;
    const ScenarioScore s =
        scoreWithSeed("shaky_300", seed, options, [](sim::ScenarioParams& p, std::uint64_t k) {
          p.timing.rightOffsetMs = 3.0 + 0.5 * (k % 5);
        });
    INFO("shaky_300 seed " << seed << ": " << s.summary());
    CHECK(s.invalidWithLaser == 0);
    CHECK(s.coverageMedianPct >= 98.0);
    CHECK(s.diameterRmseMm <= 1.0);  // the paper's floor; the plane estimate's bias is open
  }
}
