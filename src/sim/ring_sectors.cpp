#include "ring_sectors.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "counter_rng.h"

namespace pipescan::sim::detail {

namespace {

// Stream of the sector draws (see counter_rng.h).
constexpr std::uint64_t kSectorStream = 0x5EC708ull;

// Clockwise angle from `from` to `clock`, in [0, 360).
double clockwiseFrom(double from, double clock) {
  double angle = std::fmod(clock - from, 360.0);
  if (angle < 0.0) angle += 360.0;
  return angle;
}

}  // namespace

std::vector<RingSector> ringSectors(const RingParams& ring, std::uint64_t seed) {
  std::vector<RingSector> sectors = ring.sectors;
  std::uint64_t draw = 0;
  auto uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * unitFromHash(streamKey(seed, kSectorStream, draw++));
  };
  for (int k = 0; k < ring.sectorCount; ++k) {
    const double centre = uniform(0.0, 360.0);
    const double width = uniform(ring.sectorWidthMinDeg, ring.sectorWidthMaxDeg);
    const double gain =
        std::exp(uniform(std::log(ring.sectorGainMin), std::log(ring.sectorGainMax)));
    RingSector sector;
    sector.clockFromDeg = std::fmod(centre - 0.5 * width + 360.0, 360.0);
    sector.clockToDeg = std::fmod(centre + 0.5 * width, 360.0);
    sector.gain = gain;
    sectors.push_back(sector);
  }
  return sectors;
}

double sectorFactor(const std::vector<RingSector>& sectors, double edgeDeg, double clockDeg) {
  double factor = 1.0;
  for (const RingSector& sector : sectors) {
    const double span = clockwiseFrom(sector.clockFromDeg, sector.clockToDeg);
    // Distance inside the sector to its nearer boundary (negative outside it).
    const double into = clockwiseFrom(sector.clockFromDeg, clockDeg);
    const double inside =
        into <= span ? std::min(into, span - into) : -std::min(into - span, 360.0 - into);
    const double half = 0.5 * edgeDeg;
    double weight = inside >= half ? 1.0 : 0.0;
    if (std::abs(inside) < half) {
      weight = 0.5 * (1.0 + std::sin(0.5 * std::numbers::pi * inside / half));
    }
    factor *= 1.0 + (sector.gain - 1.0) * weight;
  }
  return factor;
}

}  // namespace pipescan::sim::detail
