// Every ring says which part of the wall it measured and why the rest is missing; checked
// against the simulator's truth of which true ring points are under water, shadowed, hidden.
#include <cmath>
#include <numbers>
#include <string>

#include <catch2/catch.hpp>

#include "pipescan/profile/scan_core.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"

using namespace pipescan;
using profile::WallReason;

namespace {

struct ReasonTally {
  int underWater = 0;
  int underWaterNotMeasured = 0;
  int underWaterCalledWater = 0;
  int dryVisible = 0;
  int dryVisibleMeasured = 0;
  int dryVisibleCalledWater = 0;
};

// The ray of the left image whose clock angle about the cast centre is nearest `pixel`'s.
int rayOf(const vision::ImageRingTracker& tracker, const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d d = pixel - tracker.castCentrePx();
  double angle = std::atan2(d.x(), -d.y());
  if (angle < 0.0) angle += 2.0 * std::numbers::pi;
  const int rays = tracker.rayCount();
  return static_cast<int>(std::lround(angle / (2.0 * std::numbers::pi) * rays)) % rays;
}

}  // namespace

TEST_CASE("every ring says why the wall is missing where it is, as the truth has it",
          "[vision][reasons]") {
  for (const std::string name : {"real_300", "wet_debris_300"}) {
    for (const std::uint64_t seed : {1u, 2u}) {
      sim::ScenarioParams params = sim::makeScenario(name);
      params.seed = seed;
      params.imaging.renderRgb = false;
      sim::Simulator simulator(params);
      profile::ScanCore core(simulator.rig(), profile::ScanCoreOptions{});
      FrameSet frame;
      profile::RingScan ring;
      ReasonTally tally;
      for (std::int64_t index = 0; index <= 40; index += 8) {
        simulator.render(index, frame);
        core.process(frame, ring);
        if (index < 16 || !ring.valid) continue;  // the laser plane settles first
        // The shares are the points' reasons, summing to 100.
        double sum = 0.0;
        int measured = 0;
        for (const auto& point : ring.points) measured += point.valid ? 1 : 0;
        for (const float share : ring.wallSharePct) sum += static_cast<double>(share);
        CHECK(sum == Approx(100.0).margin(0.01));
        CHECK(ring.wallSharePct[0] ==
              Approx(100.0 * measured / static_cast<double>(ring.points.size())).margin(0.01));
        const auto& tracker = core.stereoStage().leftTracker();
        for (const auto& truth : simulator.trueRingPoints(index, 720)) {
          // The wall point's direction from the left camera (the rig frame): under water the
          // same ray meets the water's surface first.
          if (!(truth.inRigMm.z() > 0.0)) continue;
          const Eigen::Vector2d pixel = simulator.rig().left.project(truth.inRigMm);
          const auto& point = ring.points[static_cast<std::size_t>(rayOf(tracker, pixel))];
          if (truth.underWater) {
            ++tally.underWater;
            tally.underWaterNotMeasured += point.valid ? 0 : 1;
            tally.underWaterCalledWater += point.reason == WallReason::Water ? 1 : 0;
          } else if (truth.visibleLeft && !truth.shadowed && !truth.crowded) {
            ++tally.dryVisible;
            tally.dryVisibleMeasured += point.valid ? 1 : 0;
            tally.dryVisibleCalledWater += point.reason == WallReason::Water ? 1 : 0;
          }
        }
      }
      INFO(name << " seed " << seed << ": under water " << tally.underWater << ", not measured "
                << tally.underWaterNotMeasured << ", called water " << tally.underWaterCalledWater
                << "; dry visible " << tally.dryVisible << ", measured " << tally.dryVisibleMeasured
                << ", called water " << tally.dryVisibleCalledWater);
      REQUIRE(tally.underWater > 0);
      // The wall under water is not reported as measured wall; a good part of it as water (the
      // rest mostly as stereo/plane disagreement, which fusion decides before the fit finds the
      // water line: measured 36-82 % water on these runs).
      CHECK(tally.underWaterNotMeasured >= 0.95 * tally.underWater);
      CHECK(tally.underWaterCalledWater >= 0.3 * tally.underWater);
      // The dry wall the camera sees is measured, and never called water.
      CHECK(tally.dryVisibleMeasured >= 0.9 * tally.dryVisible);
      CHECK(tally.dryVisibleCalledWater <= 0.01 * tally.dryVisible);
    }
  }
}
