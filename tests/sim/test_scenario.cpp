#include <fstream>
#include <string>

#include <catch2/catch.hpp>

#include "pipescan/common/input_error.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"
#include "support/temp_dir.h"

using namespace pipescan;
using namespace pipescan::sim;

TEST_CASE("every scenario keeps the whole ring 15 px inside both IR images", "[sim][scenario]") {
  // Design rule: with the scenario's offsets, tilts and drift, at the first, middle and last
  // frame. Building each Simulator also proves every lens inverts over its whole image.
  for (const std::string& name : scenarioNames()) {
    ScenarioParams params = makeScenario(name);
    params.imaging.renderRgb = false;
    const Simulator simulator(params);
    int outside = 0;
    int points = 0;
    for (std::int64_t frame : {std::int64_t{0}, params.frameCount / 2, params.frameCount - 1}) {
      for (const TrueRingPoint& p : simulator.trueRingPoints(frame, 360)) {
        ++points;
        if (p.underWater) continue;
        if (!simulator.rig().left.contains(p.leftPixel, 15.0)) ++outside;
        if (!simulator.rig().right.contains(p.rightPixel, 15.0)) ++outside;
      }
    }
    INFO(name);
    CHECK(points == 3 * 360);
    CHECK(outside == 0);
  }
}

TEST_CASE("an unknown scenario is refused with the valid names", "[sim][scenario]") {
  CHECK_THROWS_AS(makeScenario("clean_301"), InputError);
  CHECK_THROWS_WITH(makeScenario("clean_301"), Catch::Contains("clean_300") &&
                                                   Catch::Contains("harsh_300") &&
                                                   Catch::Contains("clean_301"));
  CHECK(scenarioHelp().find("corroded_600") != std::string::npos);
  CHECK(scenarioHelp().find("laser_off_frames") != std::string::npos);
}

TEST_CASE("a scenario file overrides exactly the keys it names", "[sim][scenario]") {
  const pipescan::testing::TempDir dir("pipescan-sim");
  const auto path = dir / "mine.yaml";
  {
    std::ofstream out(path);
    out << "%YAML:1.0\n---\n"
           "name: my_pipe\nframes: 12\nseed: 9\n"
           "pipe:\n  ovality_pct: 3.5\n  defects:\n"
           "    - { shape: round, axial_mm: 420.0, clock_deg: 45.0, length_mm: 10.0, "
           "edge_mm: 3.0, peak_mm: 2.0 }\n"
           "motion:\n  yaw_deg: 1.5\n  speed_mm_s: 60\n"
           "imaging:\n  render_rgb: 0\n"
           "laser:\n  write_plane_to_rig: 1\n"
           "harsh:\n  laser_off_frames: [2, 3]\n";
  }
  ScenarioParams params = makeScenario("clean_300");
  const ScenarioParams before = params;
  applyScenarioFile(params, path);
  CHECK(params.name == "my_pipe");
  CHECK(params.frameCount == 12);
  CHECK(params.seed == 9);
  CHECK(params.pipe.ovalityPct == 3.5);
  REQUIRE(params.pipe.defects.size() == 1);
  CHECK(params.pipe.defects[0].shape == DefectShape::Round);
  CHECK(params.pipe.defects[0].peakMm == 2.0);
  CHECK(params.motion.yawDeg == 1.5);
  CHECK(params.motion.speedMmPerS == 60.0);
  CHECK_FALSE(params.imaging.renderRgb);
  CHECK(params.laser.writePlaneToRig);
  CHECK(params.harsh.laserOffFrames == std::vector<std::int64_t>{2, 3});
  // Untouched keys keep the scenario's values.
  CHECK(params.pipe.nominalDiameterMm == before.pipe.nominalDiameterMm);
  CHECK(params.motion.pitchDeg == before.motion.pitchDeg);
  CHECK(params.imaging.readNoiseDn == before.imaging.readNoiseDn);
  CHECK(params.rig.left.fx == before.rig.left.fx);
}

TEST_CASE("a bad scenario file is refused with the file and key named", "[sim][scenario]") {
  const pipescan::testing::TempDir dir("pipescan-sim");
  auto write = [&dir](const std::string& name, const std::string& body) {
    const auto path = dir / name;
    std::ofstream(path) << "%YAML:1.0\n---\n" << body;
    return path;
  };
  ScenarioParams params = makeScenario("clean_300");
  const auto typo = write("typo.yaml", "motion:\n  yaw_dge: 2.0\n");
  CHECK_THROWS_WITH(applyScenarioFile(params, typo), Catch::Contains("typo.yaml") &&
                                                         Catch::Contains("motion.yaw_dge") &&
                                                         Catch::Contains("yaw_deg"));
  const auto type = write("type.yaml", "pipe:\n  ovality_pct: abc\n");
  CHECK_THROWS_WITH(applyScenarioFile(params, type), Catch::Contains("pipe.ovality_pct"));
  const auto range = write("range.yaml", "imaging:\n  supersample: 9\n");
  CHECK_THROWS_WITH(applyScenarioFile(params, range), Catch::Contains("imaging.supersample"));
  const auto shape = write("shape.yaml", "pipe:\n  defects:\n    - { shape: cube }\n");
  CHECK_THROWS_WITH(applyScenarioFile(params, shape),
                    Catch::Contains("pipe.defects[0].shape") && Catch::Contains("patch"));
  CHECK_THROWS_AS(applyScenarioFile(params, dir / "missing.yaml"), InputError);
  // A refused file leaves the parameters as they were.
  CHECK(params.motion.yawDeg == makeScenario("clean_300").motion.yawDeg);
}

TEST_CASE("a saved scenario file reads back to the same parameters", "[sim][scenario]") {
  const pipescan::testing::TempDir dir("pipescan-sim");
  for (const std::string& name : {std::string("harsh_300"), std::string("corroded_600")}) {
    const ScenarioParams original = makeScenario(name);
    const auto path = dir / (name + ".yaml");
    saveScenarioFile(original, path);
    ScenarioParams loaded = makeScenario("clean_300");
    applyScenarioFile(loaded, path);
    INFO(name);
    CHECK(loaded.name == original.name);
    CHECK(loaded.rigName == original.rigName);
    CHECK(loaded.rig.left.fx == original.rig.left.fx);
    CHECK(loaded.pipe.nominalDiameterMm == original.pipe.nominalDiameterMm);
    CHECK(loaded.pipe.corrosion.pitCount == original.pipe.corrosion.pitCount);
    REQUIRE(loaded.pipe.defects.size() == original.pipe.defects.size());
    for (std::size_t i = 0; i < loaded.pipe.defects.size(); ++i) {
      CHECK(loaded.pipe.defects[i].axialMm == original.pipe.defects[i].axialMm);
      CHECK(loaded.pipe.defects[i].peakMm == original.pipe.defects[i].peakMm);
    }
    CHECK(loaded.motion.offsetDownMm == original.motion.offsetDownMm);
    CHECK(loaded.motion.slipNoiseMmPerSqrtM == original.motion.slipNoiseMmPerSqrtM);
    CHECK(loaded.imaging.readNoiseDn == original.imaging.readNoiseDn);
    CHECK(loaded.harsh.waterDepthMm == original.harsh.waterDepthMm);
    CHECK(loaded.harsh.laserOffFrames == original.harsh.laserOffFrames);
    CHECK((loaded.laser.planeInRig.normal - original.laser.planeInRig.normal).norm() < 1e-15);
    CHECK(loaded.laser.planeInRig.offset ==
          Approx(original.laser.planeInRig.offset).epsilon(1e-15));
  }
}
