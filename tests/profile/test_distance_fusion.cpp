// The distance along the pipe end to end on the simulator: frame sets through the scan core and
// DistanceFusion (the colour camera's visual odometry on the measured wall, fused with the
// encoder), scored with the true distance and the true slip stretches.
#include <cmath>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "pipescan/profile/distance_fusion.h"
#include "pipescan/profile/scan_core.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"

using namespace pipescan;

namespace {

struct RunResult {
  double travelledMm = 0.0;   // true distance at the last frame
  double finalErrorMm = 0.0;  // fused - true, last frame
  double finalEncoderErrorMm = 0.0;
  std::vector<profile::WheelSlip> stretches;
  int slippingRingsOutsideSlip = 0;  // rings flagged slipping well away from any true stretch
  int visualSteps = 0;
  int invalidVisualSteps = 0;
};

// Every frame of `params` (render at the scenario's own rate: lower params.fps for a shorter
// test; the colour camera then sees the wall move further between images).
RunResult runDistance(const sim::ScenarioParams& params) {
  sim::Simulator simulator(params);
  profile::ScanCoreOptions options;
  options.rayCount = 1000;  // the ring is only the wall's cylinder here
  profile::ScanCore core(simulator.rig(), options);
  profile::DistanceFusion distance(simulator.rig(), profile::DistanceFusionOptions{});
  FrameSet frame;
  profile::RingScan ring;
  RunResult result;
  for (std::int64_t k = 0; k < simulator.frameCount(); ++k) {
    simulator.render(k, frame);
    core.process(frame, ring);
    distance.update(frame, ring);
    const sim::FrameTruth truth = simulator.truth(k);
    if (ring.slipping) {
      bool nearSlip = false;
      for (const sim::SlipStretch& s : params.motion.slipStretches) {
        nearSlip |= truth.pathMm > s.fromMm - 100.0 && truth.pathMm < s.toMm + 150.0;
      }
      if (!nearSlip) ++result.slippingRingsOutsideSlip;
    }
    result.travelledMm = truth.distanceMm;
    result.finalErrorMm = ring.distanceMm - truth.distanceMm;
    result.finalEncoderErrorMm = ring.encoderDistanceMm - truth.distanceMm;
  }
  distance.finish();
  result.stretches = distance.slipStretches();
  result.visualSteps = distance.visualSteps();
  result.invalidVisualSteps = distance.invalidVisualSteps();
  return result;
}

}  // namespace

TEST_CASE(
    "15 % wheel slip over a metre of a 5 m run: the distance is corrected to 0.5 % and the "
    "stretch reported within 50 mm",
    "[distance_fusion]") {
  // slip_5m with another seed (texture, noise, encoder walk), rendered at 4 frames/s: 12.5 mm
  // between frames instead of 1.7, so the colour camera's steps are 7x the real ones.
  sim::ScenarioParams params = sim::makeScenario("slip_5m");
  params.seed = 5;
  params.fps = 4.0;
  params.frameCount = 468;  // 117 s
  const RunResult run = runDistance(params);
  INFO("travelled " << run.travelledMm << " mm; final error " << run.finalErrorMm
                    << " mm (encoder alone " << run.finalEncoderErrorMm << " mm); visual steps "
                    << run.visualSteps << ", invalid " << run.invalidVisualSteps);
  REQUIRE(run.travelledMm > 4900.0);
  CHECK(std::abs(run.finalEncoderErrorMm) > 100.0);  // the slip is there to correct
  CHECK(std::abs(run.finalErrorMm) <= 0.005 * run.travelledMm);
  REQUIRE(run.stretches.size() == 1);
  const profile::WheelSlip& slip = run.stretches.front();
  INFO("stretch " << slip.fromDistanceMm << " .. " << slip.toDistanceMm << " mm, encoder "
                  << slip.encoderTravelMm << " mm, visual " << slip.visualTravelMm << " mm, "
                  << slip.slipPct() << " %");
  CHECK(std::abs(slip.fromDistanceMm - 2000.0) <= 50.0);
  CHECK(std::abs(slip.toDistanceMm - 3000.0) <= 50.0);
  CHECK(std::abs(slip.slipPct() - 15.0) < 2.0);
  CHECK(run.slippingRingsOutsideSlip == 0);
  CHECK(run.invalidVisualSteps == 0);
}

TEST_CASE(
    "Stops, a reversal and side-slip without wheel slip report no slip and keep the "
    "encoder's distance",
    "[distance_fusion]") {
  sim::ScenarioParams params = sim::makeScenario("slip_5m");
  params.seed = 9;
  params.fps = 4.0;
  params.motion.slipStretches.clear();
  params.motion.stops = {{300.0, 3.0}};
  params.motion.reversals = {{700.0, 250.0}};
  params.motion.sideSlipPeriodMm = 800.0;
  params.frameCount = 120;  // 1.2 m forward, 0.5 m back and forth, 3 s standing
  const RunResult run = runDistance(params);
  INFO("final error " << run.finalErrorMm << " mm (encoder " << run.finalEncoderErrorMm << ")");
  CHECK(run.stretches.empty());
  CHECK(run.slippingRingsOutsideSlip == 0);
  CHECK(run.finalErrorMm == Approx(run.finalEncoderErrorMm).margin(1e-9));
}

TEST_CASE(
    "Standing water, glare and a colour camera at half the IR rate on its own clock are "
    "not slip",
    "[distance_fusion]") {
  // real_300: 20 mm of water (the colour camera sees its surface and the wall mirrored in it),
  // glare, debris, colour at 15 fps 11 ms after the IR pair. Before the water line was masked
  // the visual odometry read 18 % short here and called it slip.
  sim::ScenarioParams params = sim::makeScenario("real_300");
  params.seed = 2;
  params.frameCount = 90;
  const RunResult run = runDistance(params);
  INFO("final error " << run.finalErrorMm << " mm (encoder " << run.finalEncoderErrorMm
                      << "); visual steps " << run.visualSteps << ", invalid "
                      << run.invalidVisualSteps);
  CHECK(run.stretches.empty());
  CHECK(run.slippingRingsOutsideSlip == 0);
  CHECK(run.visualSteps >= 40);  // 45 colour images
  CHECK(run.finalErrorMm == Approx(run.finalEncoderErrorMm).margin(1e-9));
}
