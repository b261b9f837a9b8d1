// End-to-end accuracy of the scan core against the simulator's ground truth: rendered frame sets
// in, RingScans out, scored with the true pipe and the true rig pose of every frame.
#include <cmath>
#include <numbers>
#include <string>

#include <catch2/catch.hpp>

#include "pipescan/profile/scan_core.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"

using namespace pipescan;

namespace {

struct Score {
  int frames = 0;
  int validRings = 0;
  int laserOffFrames = 0;
  int invalidWithLaser = 0;
  double diameterRmseMm = 0.0;
  double diameterBiasMm = 0.0;
  double pointRmseMm = 0.0;
  double meanPredictedSigmaMm = 0.0;
  double worstCoveragePct = 100.0;  ///< Measured share of the wall the left camera sees.
  double worstYawErrorDeg = 0.0;
  double worstPitchErrorDeg = 0.0;
};

/// Processes `frames` frame sets of `scenario`, every `step`-th frame (the tracker and the
/// odometry handle the larger motion; this covers more pipe for the same rendering time).
Score score(const std::string& scenario, int frames, int step, int rays = 3000,
            int settleFrames = 0) {
  sim::Simulator simulator(sim::makeScenario(scenario));
  profile::ScanCoreOptions options;
  options.rayCount = rays;
  profile::ScanCore core(simulator.rig(), options);
  FrameSet frame;
  profile::RingScan ring;
  Score result;
  double sumDiameterSquares = 0.0, sumDiameter = 0.0, sumPointSquares = 0.0, sumSigma = 0.0;
  long points = 0;
  for (int k = 0; k < frames; ++k) {
    const std::int64_t index = static_cast<std::int64_t>(k) * step;
    simulator.render(index, frame);
    core.process(frame, ring);
    const sim::FrameTruth truth = simulator.truth(index);
    ++result.frames;
    if (!truth.laserOn) {
      ++result.laserOffFrames;
      CHECK_FALSE(ring.valid);  // a frame without laser is reported invalid
      continue;
    }
    if (!ring.valid) {
      ++result.invalidWithLaser;
      continue;
    }
    ++result.validRings;
    if (k < settleFrames) continue;
    const double diameterError = ring.diameterMm - truth.meanDiameterMm;
    sumDiameterSquares += diameterError * diameterError;
    sumDiameter += diameterError;
    int wallPoints = 0;
    for (const profile::RingPoint& point : ring.points) {
      if (!point.valid) continue;
      const Eigen::Vector3d inPipe = truth.pipeFromRig * point.positionMm.cast<double>();
      double clock = std::atan2(inPipe.x(), -inPipe.y()) * 180.0 / std::numbers::pi;
      if (clock < 0.0) clock += 360.0;
      const double error =
          std::hypot(inPipe.x(), inPipe.y()) - simulator.pipe().wallRadiusMm(clock, inPipe.z());
      sumPointSquares += error * error;
      sumSigma += static_cast<double>(point.sigmaMm);
      ++points;
      ++wallPoints;
    }
    int visible = 0;
    const auto truePoints = simulator.trueRingPoints(index, 720);
    for (const auto& truePoint : truePoints) visible += truePoint.visibleLeft ? 1 : 0;
    const double visibleShare = static_cast<double>(visible) / 720.0;
    result.worstCoveragePct =
        std::min(result.worstCoveragePct, 100.0 * wallPoints / (visibleShare * rays));
    result.worstYawErrorDeg =
        std::max(result.worstYawErrorDeg, std::abs(ring.pose.yawDeg - truth.yawDeg));
    result.worstPitchErrorDeg =
        std::max(result.worstPitchErrorDeg, std::abs(ring.pose.pitchDeg - truth.pitchDeg));
  }
  const int scored = std::max(1, result.validRings - settleFrames);
  result.diameterRmseMm = std::sqrt(sumDiameterSquares / scored);
  result.diameterBiasMm = sumDiameter / scored;
  result.pointRmseMm = std::sqrt(sumPointSquares / static_cast<double>(std::max(points, 1L)));
  result.meanPredictedSigmaMm = sumSigma / static_cast<double>(std::max(points, 1L));
  return result;
}

void report(const std::string& scenario, const Score& s) {
  INFO(scenario << ": " << s.validRings << "/" << s.frames << " valid, diameter RMSE "
                << s.diameterRmseMm << " mm (bias " << s.diameterBiasMm << "), point RMSE "
                << s.pointRmseMm << " mm (predicted " << s.meanPredictedSigmaMm
                << "), worst coverage " << s.worstCoveragePct << " %");
  SUCCEED();
}

}  // namespace

// The paper's floor is 1 mm diameter RMSE on 300 mm; the product's is 0.5 mm, and each point's
// radial error 0.5 mm. With ~0.03 px stripe noise the points' own sigma is ~0.02-0.1 mm (the
// plane-fused range and the pixel error on the wall), so the points' RMSE must also agree with
// the predicted sigma (within a factor 3: the model is a first-order one).
TEST_CASE("clean 300 mm pipe: diameter and wall within the product's accuracy",
          "[accuracy][profile]") {
  const Score s = score("clean_300", 8, 1);
  report("clean_300", s);
  CHECK(s.validRings == 8);
  CHECK(s.diameterRmseMm <= 0.5);
  CHECK(s.pointRmseMm <= 0.5);
  CHECK(s.pointRmseMm <= 3.0 * s.meanPredictedSigmaMm);
  CHECK(s.worstCoveragePct >= 98.0);
}

TEST_CASE("defects and a lateral offset do not bias the diameter", "[accuracy][profile]") {
  // Every 6th frame over 60 mm: the ring passes the defects' edges.
  const Score s = score("defects_300", 10, 6);
  report("defects_300", s);
  CHECK(s.validRings == 10);
  CHECK(std::abs(s.diameterBiasMm) <= 0.3);
  CHECK(s.diameterRmseMm <= 0.5);
  CHECK(s.pointRmseMm <= 0.5);
  CHECK(s.worstCoveragePct >= 98.0);
}

TEST_CASE("a tilted, steering robot in an oval pipe: diameter perpendicular to the axis",
          "[accuracy][profile]") {
  // 600 mm of travel, every 10th frame; the axis estimate starts after 40 mm.
  // The axis estimate starts from a constant-heading line fit whose error (L dtheta/ds, up to
  // ~3 deg with this steering) decays as exp(-s / L), L = 300 mm: score after 300 mm.
  const Score s = score("tilted_oval_300", 60, 10, 3000, 30);
  report("tilted_oval_300", s);
  CHECK(s.validRings == 60);
  CHECK(std::abs(s.diameterBiasMm) <= 0.3);
  CHECK(s.pointRmseMm <= 0.5);
  CHECK(s.worstCoveragePct >= 98.0);
}

TEST_CASE("corroded 600 mm pipe: diameter within 1 mm", "[accuracy][profile]") {
  const Score s = score("corroded_600", 5, 10);
  report("corroded_600", s);
  CHECK(s.validRings == 5);
  CHECK(s.diameterRmseMm <= 1.0);
  CHECK(s.pointRmseMm <= 1.0);
  CHECK(s.worstCoveragePct >= 98.0);
}

TEST_CASE("harsh scenario: no laser means invalid, ghost and water do not corrupt the fit",
          "[accuracy][profile]") {
  // Every other frame up to 46: the laser is off in frames 37-39.
  const Score s = score("harsh_300", 24, 2);
  report("harsh_300", s);
  CHECK(s.laserOffFrames > 0);
  CHECK(s.invalidWithLaser == 0);
  CHECK(s.diameterRmseMm <= 0.5);
  // Points on the water surface are not the wall: they must have been left out.
  CHECK(s.pointRmseMm <= 0.5);
}
