// The encoder fused with the visual travel, and wheel slip found per stretch, on synthetic
// runs: a crawler's true path (stops, reversals), an encoder that over-reads where it slips
// (with its random walk), visual steps with noise and a scale error.
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "pipescan/profile/slip_detector.h"

using namespace pipescan;

namespace {

struct Stretch {
  double fromMm;
  double toMm;
  double overRead;
};

struct Run {
  double speedMmPerS = 50.0;
  double lengthMm = 5000.0;
  double stopAtMm = -1.0;     // stands 3 s there
  double reverseAtMm = -1.0;  // backs up 300 mm there
  std::vector<Stretch> slips;
  double visualScale = 1.0;     // the visual odometry's scale error
  double visualNoiseMm = 0.03;  // per colour step
  double encoderNoiseMmPerSqrtM = 1.0;
  double colourHz = 15.0;
  std::uint64_t seed = 1;
};

struct Outcome {
  double finalTrueMm = 0.0;
  double finalDistanceMm = 0.0;
  double finalEncoderMm = 0.0;
  std::vector<profile::WheelSlip> stretches;
};

double overReadAt(const Run& run, double pathMm) {
  for (const Stretch& s : run.slips) {
    if (pathMm >= s.fromMm && pathMm < s.toMm) return s.overRead;
  }
  return 0.0;
}

// Drives the run: forward to lengthMm with the stop and the reversal on the way.
Outcome drive(const Run& run, const profile::SlipDetectorOptions& options = {}) {
  profile::SlipDetector detector(options);
  std::mt19937_64 random(run.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double dt = 1.0 / run.colourHz;
  double path = 0.0, encoder = 0.0;
  bool stopped = false, reversed = false;
  double standUntil = 0.0, backTo = 0.0;
  bool backing = false;
  std::int64_t t = 0;
  detector.addSample(0, 0.0, 0.0, false);
  for (double time = dt; path < run.lengthMm; time += dt) {
    double step = run.speedMmPerS * dt;
    if (!stopped && run.stopAtMm >= 0.0 && path >= run.stopAtMm) {
      stopped = true;
      standUntil = time + 3.0;
    }
    if (time < standUntil) step = 0.0;
    if (!reversed && run.reverseAtMm >= 0.0 && path >= run.reverseAtMm) {
      reversed = true;
      backing = true;
      backTo = path - 300.0;
    }
    if (backing) {
      step = -step;
      if (path + step <= backTo) backing = false;
    }
    const double over = overReadAt(run, path);
    path += step;
    encoder += step * (1.0 + over) +
               run.encoderNoiseMmPerSqrtM * std::sqrt(std::abs(step) / 1000.0) * normal(random);
    const double visual = step * run.visualScale + run.visualNoiseMm * normal(random);
    t += static_cast<std::int64_t>(dt * 1e9);
    detector.addSample(t, encoder, visual, true);
  }
  detector.finish();
  return {path, detector.distanceAt(encoder), encoder, detector.stretches()};
}

}  // namespace

TEST_CASE(
    "Slip is found, dated and corrected: the distance follows the wall where the wheels "
    "slip",
    "[slip]") {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    for (const double scale : {0.99, 1.0, 1.01}) {
      Run run;
      run.seed = seed;
      run.visualScale = scale;
      run.stopAtMm = 1200.0;
      run.reverseAtMm = 2600.0;  // inside the slipping stretch: the encoder over-reads back too
      run.slips = {{2000.0, 3000.0, 0.15}};
      const Outcome outcome = drive(run);
      INFO("seed " << seed << " scale " << scale << ": final error "
                   << outcome.finalDistanceMm - outcome.finalTrueMm << " mm (encoder "
                   << outcome.finalEncoderMm - outcome.finalTrueMm << " mm)");
      REQUIRE(outcome.stretches.size() == 1);
      const profile::WheelSlip& slip = outcome.stretches.front();
      INFO("stretch " << slip.fromDistanceMm << " .. " << slip.toDistanceMm << " mm, "
                      << slip.slipPct() << " %");
      CHECK(std::abs(slip.fromDistanceMm - 2000.0) < 30.0);
      CHECK(std::abs(slip.toDistanceMm - 3000.0) < 30.0);
      CHECK(std::abs(slip.slipPct() - 15.0) < 1.5);
      CHECK_FALSE(slip.open);
      // The wall's scale error counts only over the slipping metre (plus the reversal).
      CHECK(std::abs(outcome.finalDistanceMm - outcome.finalTrueMm) < 0.005 * 5000.0);
    }
  }
}

TEST_CASE("Stops, reversals and the visual odometry's scale error are not slip", "[slip]") {
  for (const std::uint64_t seed : {4u, 5u}) {
    for (const double scale : {0.985, 1.015}) {
      Run run;
      run.seed = seed;
      run.visualScale = scale;
      run.stopAtMm = 800.0;
      run.reverseAtMm = 1500.0;
      const Outcome outcome = drive(run);
      CHECK(outcome.stretches.empty());
      // Without slip the distance is the encoder's.
      CHECK(outcome.finalDistanceMm == Approx(outcome.finalEncoderMm).margin(1e-9));
    }
  }
}

TEST_CASE("A run that ends while slipping reports the stretch as open", "[slip]") {
  Run run;
  run.lengthMm = 1500.0;
  run.slips = {{1000.0, 2000.0, 0.10}};
  const Outcome outcome = drive(run);
  REQUIRE(outcome.stretches.size() == 1);
  CHECK(outcome.stretches.front().open);
  CHECK(std::abs(outcome.stretches.front().fromDistanceMm - 1000.0) < 40.0);
  CHECK(std::abs(outcome.finalDistanceMm - outcome.finalTrueMm) < 5.0);
}
