// The field check on simulated recordings: pairing the laser rings without the epipolar
// geometry, and `checkRigOnRun` on a RUN directory with the true rig and with changed rigs.
#include <cmath>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "pipescan/calibration/laser_pairing.h"
#include "pipescan/calibration/run_check.h"
#include "pipescan/common/input_error.h"
#include "pipescan/io/rig_file.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"
#include "pipescan/sim/write_run.h"
#include "support/temp_dir.h"

using namespace pipescan;
using calibration::RigVerdict;
using calibration::RingPairing;

namespace {

// A short clean run whose rig.yaml carries the true laser plane.
sim::ScenarioParams cleanScenario(const std::string& name, int frames) {
  sim::ScenarioParams params = sim::makeScenario(name);
  params.laser.writePlaneToRig = true;
  params.imaging.renderRgb = false;
  params.frameCount = frames;
  return params;
}

// Every `step`-th of `count` frames of `params`, rendered once (clones).
std::vector<FrameSet> renderFrames(sim::Simulator& simulator, int count, int step) {
  std::vector<FrameSet> frames;
  FrameSet frame;
  for (int k = 0; k < count; ++k) {
    simulator.render(static_cast<std::int64_t>(k) * step, frame);
    frames.push_back({frame.index, frame.timestampNs, frame.encoderCounts, frame.left.clone(),
                      frame.right.clone(), cv::Mat()});
  }
  return frames;
}

// Pairs `frames` with `method` and checks `rig` on them (frames whose ring is partly hidden
// are skipped; at least half must pair).
calibration::RigCheckReport checkOnFrames(const std::vector<FrameSet>& frames,
                                          const geometry::Rig& rig, RingPairing method) {
  calibration::LaserPairingOptions options;
  options.method = method;
  calibration::LaserPairer pairer(rig, options);
  std::vector<calibration::LaserCorrespondence> pairs;
  std::size_t paired = 0;
  for (const FrameSet& frame : frames) {
    const auto result = pairer.pairFrame(frame.left, frame.right, pairs);
    if (result == calibration::FramePairingResult::Paired) ++paired;
  }
  CHECK(2 * paired >= frames.size());
  return calibration::checkRig(rig, pairs);
}

geometry::Rig withRightPitched(geometry::Rig rig, double pitchDeg) {
  rig.rightFromLeft.rotation =
      geometry::rotationFromYawPitchRoll(0.0, pitchDeg, 0.0) * rig.rightFromLeft.rotation;
  return rig;
}

geometry::Rig withBaselineChanged(geometry::Rig rig, double deltaMm) {
  const Eigen::Vector3d t = rig.rightFromLeft.translation;
  rig.rightFromLeft.translation = t * ((t.norm() + deltaMm) / t.norm());
  return rig;
}

bool anyFindingContains(const calibration::RigCheckReport& report, const std::string& text) {
  for (const std::string& finding : report.findings) {
    if (finding.find(text) != std::string::npos) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("pairing the rings by shape is unbiased with the true rig", "[calibration][check]") {
  // The robot on the pipe axis, and off it, yawed, in an oval pipe.
  for (const char* scenario : {"clean_300", "tilted_oval_300"}) {
    sim::Simulator simulator(cleanScenario(scenario, 100));
    const geometry::Rig& rig = simulator.rig();
    const std::vector<FrameSet> frames = renderFrames(simulator, 4, 20);
    CAPTURE(scenario);
    const auto shape = checkOnFrames(frames, rig, RingPairing::RectifiedShape);
    INFO(calibration::formatRigCheckReport(shape));
    CHECK(shape.verdict == RigVerdict::Holds);
    CHECK(shape.rowErrorMedianPx < 0.03);  // measured 0.008 (clean), 0.010 (tilted oval)
    CHECK(shape.systematicRowErrorPx < 0.3 * shape.rowTolerancePx);
    CHECK(shape.pointsUsed > 600);
    // The same clock angle about each ring's centre is biased along the stripe, i.e. in rows
    // at 3 and 9 o'clock: by the rig's own roll and the lenses in the raw images (~1.5 px), by
    // the laser plane's tilt after rectification (~0.2 px).
    const auto rawClock = checkOnFrames(frames, rig, RingPairing::RawClock);
    CHECK(rawClock.rowErrorMedianPx > 0.5);
    const auto rectifiedClock = checkOnFrames(frames, rig, RingPairing::RectifiedClock);
    CHECK(rectifiedClock.rowErrorMedianPx > 0.1);
  }
}

namespace {

// An 8-frame clean run with the true laser plane in rig.yaml, written once per process.
const testing::TempDir& simulatedRun() {
  static const testing::TempDir directory("pipescan-run-check");
  static const bool written = [] {
    sim::writeRun(cleanScenario("clean_300", 8), directory / "run");
    return true;
  }();
  (void)written;
  return directory;
}

calibration::RunCheckResult checkOnRun(const geometry::Rig& rig) {
  calibration::RunCheckOptions options;
  options.maxFrames = 4;
  return calibration::checkRigOnRun(rig, simulatedRun() / "run", options);
}

geometry::Rig runRig() {
  return io::loadRig(simulatedRun() / "run" / "rig.yaml");
}

}  // namespace

TEST_CASE("the true rig holds on a simulated run", "[calibration][check]") {
  int progressCalls = 0;
  calibration::RunCheckOptions options;
  options.maxFrames = 4;
  const auto result = calibration::checkRigOnRun(runRig(), simulatedRun() / "run", options,
                                                 [&](int done, int total) {
                                                   ++progressCalls;
                                                   CHECK(done == progressCalls);
                                                   CHECK(total == 4);
                                                 });
  INFO(calibration::formatRunCheckReport(result));
  CHECK(result.framesInRun == 8);
  CHECK(result.frameStride == 2);
  CHECK(result.framesChecked == 4);
  CHECK(result.framesPaired == 4);
  CHECK(progressCalls == 4);
  CHECK(result.report.verdict == RigVerdict::Holds);
  CHECK(result.report.rowErrorMedianPx < 0.03);
  REQUIRE(result.report.storedPlaneOffsetMm);
  CHECK(std::abs(*result.report.storedPlaneOffsetMm) < 0.1);
  CHECK(calibration::exitStatus(result.report.verdict) == 0);
}

TEST_CASE("a right camera pitched by 0.3 degrees fails on the rows", "[calibration][check]") {
  const auto result = checkOnRun(withRightPitched(runRig(), 0.3));
  INFO(calibration::formatRunCheckReport(result));
  CHECK(result.report.verdict == RigVerdict::Fails);
  CHECK(anyFindingContains(result.report, "rows disagree after rectification"));
  // The right camera looks turned the other way relative to the changed rig (measured -0.375).
  CHECK(result.report.apparentPitchDeg < -0.25);
  CHECK(result.report.apparentPitchDeg > -0.45);
  CHECK(calibration::exitStatus(result.report.verdict) == 1);
}

TEST_CASE("a baseline 0.5 mm off fails against the stored laser plane", "[calibration][check]") {
  const auto result = checkOnRun(withBaselineChanged(runRig(), 0.5));
  INFO(calibration::formatRunCheckReport(result));
  CHECK(result.report.verdict == RigVerdict::Fails);
  CHECK(anyFindingContains(result.report, "from the rig's laser plane"));
  CHECK_FALSE(anyFindingContains(result.report, "rows disagree"));
}

TEST_CASE("the run check rejects a rig of other cameras and an empty budget",
          "[calibration][check]") {
  geometry::Rig other = runRig();
  other.right.widthPx = 640;
  CHECK_THROWS_WITH(checkOnRun(other),
                    Catch::Contains("right camera is 640 x 720 px but the run") &&
                        Catch::Contains("recorded 1280 x 720"));
  calibration::RunCheckOptions options;
  options.maxFrames = 0;
  CHECK_THROWS_AS(calibration::checkRigOnRun(runRig(), simulatedRun() / "run", options),
                  InputError);
  CHECK_THROWS_AS(calibration::checkRigOnRun(runRig(), simulatedRun() / "missing"), InputError);
}

TEST_CASE("frames without the laser make the run check inconclusive", "[calibration][check]") {
  const testing::TempDir directory("pipescan-run-check-dark");
  sim::ScenarioParams params = cleanScenario("clean_300", 2);
  params.harsh.laserOffFrames = {0, 1};
  sim::writeRun(params, directory / "run");
  const auto result =
      calibration::checkRigOnRun(io::loadRig(directory / "run" / "rig.yaml"), directory / "run");
  INFO(calibration::formatRunCheckReport(result));
  CHECK(result.framesWithoutRing == 2);
  CHECK(result.report.verdict == RigVerdict::Inconclusive);
  CHECK(anyFindingContains(result.report, "0 of 2 checked frames had a complete laser ring"));
  CHECK(calibration::exitStatus(result.report.verdict) == 3);
}
