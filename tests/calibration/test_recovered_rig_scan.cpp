// Issue 7's end-to-end accuracy line: a scan processed with the rig recovered from simulated
// chessboard views gives the same diameters (within 0.3 mm) as with the true rig.
#include <algorithm>
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "pipescan/profile/scan_core.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"
#include "simulated_session.h"

using namespace pipescan;

TEST_CASE("a scan with the recovered rig measures the diameters of the true rig",
          "[calibration][accuracy]") {
  const testing::SimulatedSession& session = testing::workshopSession();
  REQUIRE(session.calibration.acceptable());

  // The simulated pipe seen through the session's true rig (the calibration's truth).
  sim::ScenarioParams params = sim::makeScenario("tilted_oval_300");
  const geometry::Rig simulatorRig = params.rig;
  params.rig = session.truth;
  params.rig.encoderCountsPerRev = simulatorRig.encoderCountsPerRev;
  params.rig.wheelCircumferenceMm = simulatorRig.wheelCircumferenceMm;
  params.rigName = "file";
  params.imaging.renderRgb = false;
  sim::Simulator simulator(params);
  const geometry::Rig& truth = simulator.rig();
  const geometry::Rig recovered = session.calibration.apply(truth);

  profile::ScanCoreOptions options;
  profile::ScanCore withTruth(truth, options);
  profile::ScanCore withRecovered(recovered, options);
  profile::RingScan truthRing;
  profile::RingScan recoveredRing;
  FrameSet frame;
  const int frames = 24;
  const int step = 4;  // 4 mm apart at 30 mm/s and 30 fps
  int compared = 0;
  double worstMm = 0.0;
  double sumMm = 0.0;
  for (int k = 0; k < frames; ++k) {
    simulator.render(static_cast<std::int64_t>(k) * step, frame);
    withTruth.process(frame, truthRing);
    withRecovered.process(frame, recoveredRing);
    REQUIRE(truthRing.valid == recoveredRing.valid);
    if (!truthRing.valid) continue;
    const double difference = recoveredRing.diameterMm - truthRing.diameterMm;
    worstMm = std::max(worstMm, std::abs(difference));
    sumMm += difference;
    ++compared;
  }
  INFO("rings compared " << compared << ", mean difference " << sumMm / compared << " mm");
  CHECK(compared >= frames - 2);
  CHECK(worstMm <= 0.3);
}
