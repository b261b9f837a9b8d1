// The keys of the real-world effects in override files and the truth files they produce: every
// key read, refused out of range with the key and the range named, saved and read back, and the
// truth of a run with them (truth_version 2) loaded back as rendered.
#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include "pipescan/common/input_error.h"
#include "pipescan/io/run_reader.h"
#include "pipescan/sim/run_truth.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"
#include "pipescan/sim/write_run.h"
#include "support/temp_dir.h"

using namespace pipescan;
using namespace pipescan::sim;

namespace {

std::filesystem::path writeFile(const pipescan::testing::TempDir& dir, const std::string& name,
                                const std::string& body) {
  const auto path = dir / name;
  std::ofstream(path) << "%YAML:1.0\n---\n" << body;
  return path;
}

// Every effect away from its default.
ScenarioParams everyEffect() {
  ScenarioParams p = makeScenario("defects_300");
  p.motion.sideSlipDeg = 1.5;
  p.motion.sideSlipPeriodMm = 800.0;
  p.motion.slipStretches = {{100.0, 180.0, 0.15}, {250.0, 260.0, 0.3}};
  p.motion.stops = {{40.0, 0.5}};
  p.motion.reversals = {{60.0, 20.0}};
  p.motion.vibrationMm = 0.1;
  p.motion.vibrationDeg = 0.05;
  p.motion.vibrationHz = 30.0;
  p.ring.sectors = {{10.0, 40.0, 0.2}, {300.0, 20.0, 3.0}};
  p.ring.sectorCount = 3;
  p.ring.sectorGainMin = 0.3;
  p.ring.sectorGainMax = 5.0;
  p.ring.sectorWidthMinDeg = 12.0;
  p.ring.sectorWidthMaxDeg = 40.0;
  p.ring.sectorEdgeDeg = 4.0;
  p.bloom = {300.0, 0.6, 50, 0.1, 5.0};
  p.speckle = {0.4, 850.0, 2.8, 3.0, 0.6};
  p.reflection.wallReflectance = 0.3;
  p.reflection.wetClockFromDeg = 90.0;
  p.reflection.wetClockToDeg = 270.0;
  p.reflection.waterMirror = true;
  p.reflection.glarePatchCount = 4;
  p.reflection.glareAxialFromMm = 300.0;
  p.reflection.glareAxialToMm = 600.0;
  p.reflection.glareRadiusMinMm = 25.0;
  p.reflection.glareRadiusMaxMm = 70.0;
  p.reflection.glareFilmReflectance = 0.04;
  p.reflection.glareRoughnessDeg = 25.0;
  p.invert.waterLaserAlbedo = 0.9;
  p.invert.debrisCount = 5;
  p.invert.debrisAxialFromMm = 320.0;
  p.invert.debrisAxialToMm = 500.0;
  p.invert.debrisRadiusMinMm = 4.0;
  p.invert.debrisRadiusMaxMm = 9.0;
  p.invert.debrisSpreadDeg = 20.0;
  p.invert.debrisSunkFraction = 0.25;
  p.invert.debrisAlbedo = 0.8;
  p.invert.debrisBgr = Eigen::Vector3d(60.0, 70.0, 80.0);
  p.timing = {2.0, 15.0, 10.0};
  return p;
}

}  // namespace

TEST_CASE("every effect key is saved and read back to the same parameters", "[sim][scenario]") {
  const pipescan::testing::TempDir dir("pipescan-sim-effects");
  const ScenarioParams original = everyEffect();
  REQUIRE(hasExtendedEffects(original));
  saveScenarioFile(original, dir / "effects.yaml");
  ScenarioParams loaded = makeScenario("clean_300");
  applyScenarioFile(loaded, dir / "effects.yaml");
  CHECK(loaded.motion == original.motion);
  CHECK(loaded.ring == original.ring);
  CHECK(loaded.bloom == original.bloom);
  CHECK(loaded.speckle == original.speckle);
  CHECK(loaded.reflection == original.reflection);
  CHECK(loaded.invert == original.invert);
  CHECK(loaded.timing == original.timing);
  // A version-1 scenario writes none of these sections (its file is as it always was).
  saveScenarioFile(makeScenario("harsh_300"), dir / "harsh.yaml");
  std::ifstream in(dir / "harsh.yaml");
  std::string text;
  for (std::string line; std::getline(in, line);) text += line + "\n";
  for (const char* key : {"ring:", "bloom:", "speckle:", "reflection:", "invert:", "timing:",
                          "side_slip_deg", "vibration_mm", "stops"}) {
    INFO(key);
    CHECK(text.find(key) == std::string::npos);
  }
  CHECK_FALSE(hasExtendedEffects(makeScenario("harsh_300")));
}

TEST_CASE("an effect key out of range is refused naming the file, the key and the range",
          "[sim][scenario]") {
  const pipescan::testing::TempDir dir("pipescan-sim-effects");
  struct Case {
    const char* body;
    const char* key;
    const char* range;
  };
  const Case cases[] = {
      {"motion:\n  side_slip_deg: 6\n", "motion.side_slip_deg", "[-5"},
      {"motion:\n  vibration_mm: -0.1\n", "motion.vibration_mm", "[0"},
      {"motion:\n  vibration_hz: 0.5\n", "motion.vibration_hz", "[1"},
      {"motion:\n  slip_stretches: [{from_mm: 0, to_mm: 10, over_read: 1.5}]\n",
       "motion.slip_stretches[0].over_read", "[0"},
      {"motion:\n  slip_stretches: [{from_mm: 0, to_mm: 10, ratio: 0.1}]\n",
       "motion.slip_stretches[0].ratio", "over_read"},
      {"motion:\n  stops: [{at_mm: 10, duration_s: -1}]\n", "motion.stops[0].duration_s", "[0"},
      {"motion:\n  reversals: [{at_mm: 10, back_mm: -5}]\n", "motion.reversals[0].back_mm", "[0"},
      {"ring:\n  sectors: [{clock_from_deg: 0, clock_to_deg: 10, gain: 30}]\n",
       "ring.sectors[0].gain", "[0.05"},
      {"ring:\n  sector_count: 40\n", "ring.sector_count", "[0"},
      {"ring:\n  sector_edge_deg: 0.1\n", "ring.sector_edge_deg", "[0.5"},
      {"bloom:\n  full_well_dn: 50\n", "bloom.full_well_dn", "[100"},
      {"bloom:\n  spill_fraction: 1.2\n", "bloom.spill_fraction", "[0"},
      {"bloom:\n  max_spread_px: 0\n", "bloom.max_spread_px", "[1"},
      {"bloom:\n  halo_sigma_px: 30\n", "bloom.halo_sigma_px", "[0.5"},
      {"speckle:\n  contrast: 1.1\n", "speckle.contrast", "[0"},
      {"speckle:\n  f_number: 0.5\n", "speckle.f_number", "[0.7"},
      {"speckle:\n  wavelength_nm: 3000\n", "speckle.wavelength_nm", "[400"},
      {"speckle:\n  decorrelation_mm: 0\n", "speckle.decorrelation_mm", "[0.01"},
      {"reflection:\n  wall_reflectance: 0\n", "reflection.wall_reflectance", "[0.02"},
      {"reflection:\n  glare_roughness_deg: 60\n", "reflection.glare_roughness_deg", "[2"},
      {"reflection:\n  glare_film_reflectance: 0.5\n", "reflection.glare_film_reflectance", "[0"},
      {"reflection:\n  water_mirror: 2\n", "reflection.water_mirror", "0, 1"},
      {"invert:\n  debris_sunk_fraction: 0.95\n", "invert.debris_sunk_fraction", "[0"},
      {"invert:\n  debris_bgr: [1, 2, 300]\n", "invert.debris_bgr", "[0, 255]"},
      {"invert:\n  water_laser_albedo: -1\n", "invert.water_laser_albedo", "[0"},
      {"timing:\n  right_offset_ms: 12\n", "timing.right_offset_ms", "[-10"},
      {"timing:\n  rgb_fps: 0.2\n", "timing.rgb_fps", "[0.5"},
      {"timing:\n  rgb_fsp: 15\n", "timing.rgb_fsp", "rgb_fps"},
  };
  int index = 0;
  for (const Case& c : cases) {
    INFO(c.body);
    const std::string name = "bad" + std::to_string(index++) + ".yaml";
    ScenarioParams params = makeScenario("clean_300");
    CHECK_THROWS_WITH(applyScenarioFile(params, writeFile(dir, name, c.body)),
                      Catch::Contains(name) && Catch::Contains(c.key) && Catch::Contains(c.range));
  }
}

TEST_CASE("effect parameters that contradict each other are refused before rendering",
          "[sim][scenario]") {
  struct Case {
    const char* what;
    void (*spoil)(ScenarioParams&);
    const char* phrase;
  };
  const Case cases[] = {
      {"overlapping slip stretches",
       [](ScenarioParams& p) {
         p.motion.slipStretches = {{0.0, 100.0, 0.1}, {50.0, 80.0, 0.1}};
       },
       "overlap"},
      {"an empty slip stretch",
       [](ScenarioParams& p) {
         p.motion.slipStretches = {{100.0, 100.0, 0.1}};
       },
       "motion.slip_stretches[].from_mm"},
      {"backing up past the start",
       [](ScenarioParams& p) {
         p.motion.reversals = {{30.0, 40.0}};
       },
       "motion.reversals"},
      {"blooming that makes charge",
       [](ScenarioParams& p) {
         p.bloom.fullWellDn = 300.0;
         p.bloom.spillFraction = 0.8;
         p.bloom.haloFraction = 0.3;
       },
       "bloom.spill_fraction + bloom.halo_fraction"},
      {"inverted sector gains",
       [](ScenarioParams& p) {
         p.ring.sectorGainMin = 3.0;
         p.ring.sectorGainMax = 2.0;
       },
       "ring.sector_gain_min"},
      {"glare patches nowhere",
       [](ScenarioParams& p) {
         p.reflection.glarePatchCount = 2;
         p.reflection.glareAxialFromMm = 400.0;
         p.reflection.glareAxialToMm = 300.0;
       },
       "reflection.glare_axial_from_mm"},
      {"debris nowhere", [](ScenarioParams& p) { p.invert.debrisCount = 2; },
       "invert.debris_axial_from_mm"},
      {"a colour phase beyond the colour period",
       [](ScenarioParams& p) {
         p.timing.rgbFps = 15.0;
         p.timing.rgbOffsetMs = 70.0;
       },
       "timing.rgb_offset_ms"},
      {"a colour phase without a colour clock",
       [](ScenarioParams& p) { p.timing.rgbOffsetMs = 5.0; }, "timing.rgb_offset_ms"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    ScenarioParams params = makeScenario("clean_300");
    params.frameCount = 2;
    params.imaging.renderRgb = false;
    c.spoil(params);
    CHECK_THROWS_WITH(Simulator(params), Catch::Contains(c.phrase));
  }
}

TEST_CASE("a run with the crawler's and the cameras' effects loads back as rendered",
          "[sim][run]") {
  const pipescan::testing::TempDir dir("pipescan-sim-effects");
  ScenarioParams params = makeScenario("clean_300");
  params.frameCount = 6;
  params.fps = 10.0;  // 3 mm per frame at 30 mm/s
  params.motion.stops = {{4.0, 0.15}};
  params.motion.reversals = {{9.0, 2.0}};
  params.motion.slipStretches = {{1.0, 12.0, 0.15}};
  params.motion.sideSlipDeg = 2.0;
  params.motion.vibrationMm = 0.2;
  params.motion.vibrationDeg = 0.1;
  params.timing.rightOffsetMs = 4.0;
  params.timing.rgbFps = 5.0;
  params.timing.rgbOffsetMs = 20.0;
  const auto run = dir / "run";
  writeRun(params, run);

  const Simulator simulator(params);
  const RunTruth truth = loadTruth(run);
  CHECK(truth.truthVersion == 2);
  CHECK(truth.params.motion == params.motion);
  CHECK(truth.params.timing == params.timing);
  REQUIRE(truth.frames.size() == 6);
  io::RunReader reader(run);
  CHECK(reader.hasColourTimestamps());
  int colourImages = 0;
  for (std::int64_t i = 0; i < 6; ++i) {
    INFO("frame " << i);
    const FrameTruth& loaded = truth.frames[static_cast<std::size_t>(i)];
    const FrameTruth original = simulator.truth(i);
    CHECK(loaded.encoderCounts == original.encoderCounts);
    CHECK(loaded.pathMm == original.pathMm);
    CHECK(loaded.speedMmPerS == original.speedMmPerS);
    CHECK(loaded.sideSlipDeg == original.sideSlipDeg);
    CHECK(loaded.overRead == original.overRead);
    CHECK((loaded.pipeFromRig.rotation - original.pipeFromRig.rotation).norm() < 1e-12);
    CHECK(loaded.rightTimestampNs == original.rightTimestampNs);
    CHECK((loaded.pipeFromRigAtRight.translation - original.pipeFromRigAtRight.translation).norm() <
          1e-9);
    CHECK((loaded.pipeFromRigAtRight.rotation - original.pipeFromRigAtRight.rotation).norm() <
          1e-12);
    CHECK(loaded.rgbFresh == original.rgbFresh);
    const std::optional<FrameSet> frame = reader.next();
    REQUIRE(frame);
    CHECK(frame->rgb.empty() == !original.rgbFresh);
    if (original.rgbFresh) {
      ++colourImages;
      CHECK(loaded.rgbFrame == original.rgbFrame);
      CHECK(loaded.rgbTimestampNs == original.rgbTimestampNs);
      CHECK(reader.rgbTimestampNs() == original.rgbTimestampNs);
      CHECK((loaded.pipeFromRigAtRgb.translation - original.pipeFromRigAtRgb.translation).norm() <
            1e-9);
    } else {
      CHECK_FALSE(reader.rgbTimestampNs());
    }
  }
  CHECK(colourImages == 3);  // 5 fps beside 10 fps, the first at 20 ms
  REQUIRE(truth.motionEvents.size() == 2);
  CHECK_FALSE(truth.motionEvents[0].reversal);
  CHECK(truth.motionEvents[0].atPathMm == Approx(4.0));
  CHECK(truth.motionEvents[0].toNs - truth.motionEvents[0].fromNs == 150000000);
  CHECK(truth.motionEvents[1].reversal);
  CHECK(truth.motionEvents[1].backMm == 2.0);
}
