#include <filesystem>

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

TEST_CASE("writeRun produces a RUN directory the io RunReader accepts, with its truth",
          "[sim][run]") {
  const pipescan::testing::TempDir dir("pipescan-sim-run");
  ScenarioParams params = makeScenario("defects_300");
  params.frameCount = 3;
  const auto run = dir / "run";
  std::int64_t reported = 0;
  writeRun(params, run, [&reported](std::int64_t done, std::int64_t total) {
    CHECK(total == 3);
    reported = done;
  });
  CHECK(reported == 3);

  io::RunReader reader(run);
  CHECK(reader.frameCount() == 3);
  CHECK_FALSE(reader.rig().laserPlane.has_value());  // default: the system estimates it
  REQUIRE(reader.rig().nominalDiameterMm.has_value());
  CHECK(*reader.rig().nominalDiameterMm == 300.0);
  Simulator simulator(params);
  FrameSet expected;
  std::int64_t frames = 0;
  while (const auto frame = reader.next()) {
    simulator.render(frame->index, expected);
    CHECK(frame->index == frames);
    CHECK(frame->timestampNs == expected.timestampNs);
    CHECK(frame->encoderCounts == expected.encoderCounts);
    CHECK(cv::norm(frame->left, expected.left, cv::NORM_INF) == 0.0);
    CHECK(cv::norm(frame->right, expected.right, cv::NORM_INF) == 0.0);
    CHECK(cv::norm(frame->rgb, expected.rgb, cv::NORM_INF) == 0.0);
    ++frames;
  }
  CHECK(frames == 3);

  const RunTruth truth = loadTruth(run);
  REQUIRE(truth.frames.size() == 3);
  CHECK(truth.params.name == "defects_300");
  CHECK(truth.pipe.defects().size() == 3);
  CHECK(truth.pipe.deviationMm(250.0, 460.0) == Approx(-10.0));  // the 10 mm protrusion
  CHECK(truth.firstRingAxialMm == Approx(simulator.truth(0).ringAxialMm).margin(1e-9));
  for (std::int64_t i = 0; i < 3; ++i) {
    const FrameTruth& loaded = truth.frames[static_cast<std::size_t>(i)];
    const FrameTruth original = simulator.truth(i);
    CHECK(loaded.index == i);
    CHECK(loaded.encoderCounts == original.encoderCounts);
    CHECK(loaded.distanceMm == Approx(original.distanceMm).margin(1e-9));
    CHECK((loaded.pipeFromRig.translation - original.pipeFromRig.translation).norm() < 1e-9);
    CHECK((loaded.pipeFromRig.rotation - original.pipeFromRig.rotation).norm() < 1e-12);
    CHECK(loaded.meanDiameterMm == Approx(original.meanDiameterMm).margin(1e-9));
  }
  // A non-empty RUN is not overwritten by accident.
  CHECK_THROWS(writeRun(params, run));
}

TEST_CASE("the laser plane is written to rig.yaml only where the scenario says it is calibrated",
          "[sim][run]") {
  const pipescan::testing::TempDir dir("pipescan-sim-run");
  ScenarioParams params = makeScenario("clean_300");
  params.frameCount = 1;
  params.imaging.renderRgb = false;
  params.laser.writePlaneToRig = true;
  writeRun(params, dir / "run");
  io::RunReader reader(dir / "run");
  REQUIRE(reader.rig().laserPlane.has_value());
  CHECK((reader.rig().laserPlane->normal - params.laser.planeInRig.normal).norm() < 1e-12);
  CHECK(reader.rig().laserPlane->offset == Approx(params.laser.planeInRig.offset).epsilon(1e-12));
  const RunTruth truth = loadTruth(dir / "run");
  CHECK(truth.params.laser.writePlaneToRig);
  CHECK_THROWS_AS(loadTruth(dir / "nowhere"), InputError);
}
