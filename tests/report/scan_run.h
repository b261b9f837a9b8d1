#pragma once

// A synthetic inspection run for the report tests: the paper's defects on a 300 mm pipe, rings
// with colour where an emulated colour camera sees the wall, some frames lost.

#include <cmath>
#include <numbers>
#include <random>

#include "map/synthetic_pipe.h"
#include "pipescan/report/scan_output.h"

namespace pipescan::testing {

inline SyntheticPipe paperPipe() {
  SyntheticPipe pipe;
  const double r = pipe.radiusMm;
  pipe.defects = {plate(100.0, 40.0, 45.0, 40.0, -3.0, r),
                  plate(200.0, 50.0, 200.0, 50.0, -10.0, r),
                  plate(320.0, 30.0, 300.0, 30.0, 3.0, r)};
  return pipe;
}

/// The wall's colour as the emulated camera sees it: none at the bottom (150..210 deg).
inline void paintRing(profile::RingScan& ring) {
  for (auto& point : ring.points) {
    if (!point.valid) continue;
    const double clock = static_cast<double>(point.clockDeg) * std::numbers::pi / 180.0;
    point.hasColour = point.clockDeg < 150.0f || point.clockDeg > 210.0f;
    point.red = static_cast<std::uint8_t>(140 + 100 * std::sin(clock));
    point.green = static_cast<std::uint8_t>(120 + 60 * std::cos(3 * clock));
    point.blue = static_cast<std::uint8_t>(90 + 0.1 * ring.distanceMm);
  }
}

/// Adds rings from fromMm to toMm (1 mm apart) to `output`; every 50th frame is lost.
inline void addRun(report::ScanOutput& output, const SyntheticPipe& pipe, double fromMm,
                   double toMm, std::mt19937& random, int points = 720) {
  RingSampling sampling;
  sampling.points = points;
  sampling.noiseMm = 0.2;
  sampling.outlierFraction = 0.003;
  for (double d = fromMm; d <= toMm; d += 1.0) {
    const auto frame = static_cast<std::int64_t>(std::lround(d));
    profile::RingScan ring = sampleRing(pipe, d, sampling, random, frame);
    paintRing(ring);
    if (frame % 50 == 49) {
      ring.valid = false;
      ring.coveragePct = 4.0;
    }
    output.addRing(ring);
  }
}

}  // namespace pipescan::testing
