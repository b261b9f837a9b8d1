#include "corrosion_pits.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "counter_rng.h"
#include "pipescan/common/input_error.h"

namespace pipescan::sim::detail {

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

// Stream of the pit draws (see counter_rng.h).
constexpr std::uint64_t kPitStream = 0xC0440Dull;

bool overlapsAny(const Defect& pit, const std::vector<Defect>& pits, double radiusMm) {
  for (const Defect& other : pits) {
    double dClock = std::fmod(std::abs(other.clockDeg - pit.clockDeg), 360.0);
    dClock = std::min(dClock, 360.0 - dClock);
    const double arc = radiusMm * dClock * kRadPerDeg;
    if (std::hypot(arc, other.axialMm - pit.axialMm) < other.edgeMm + pit.edgeMm) return true;
  }
  return false;
}

}  // namespace

std::vector<Defect> generateCorrosionPits(const CorrosionParams& c, double nominalDiameterMm,
                                          std::uint64_t seed) {
  std::vector<Defect> pits;
  if (c.pitCount <= 0) return pits;
  if (!(c.axialToMm > c.axialFromMm) || !(c.depthMaxMm >= c.depthMinMm) ||
      !(c.radiusMaxMm >= c.radiusMinMm) || !(c.radiusMinMm > 0.0)) {
    throw InputError(
        "pipe.corrosion: need axial_to_mm > axial_from_mm, depth_max_mm >= "
        "depth_min_mm, radius_max_mm >= radius_min_mm > 0");
  }
  // Non-overlapping pits by rejection, so that every pit's peak is its own depth.
  const double radius = 0.5 * nominalDiameterMm;
  std::uint64_t draw = 0;
  auto uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * unitFromHash(streamKey(seed, kPitStream, draw++));
  };
  for (int attempt = 0; attempt < 200 * c.pitCount && static_cast<int>(pits.size()) < c.pitCount;
       ++attempt) {
    Defect pit;
    pit.shape = DefectShape::Round;
    pit.axialMm = uniform(c.axialFromMm, c.axialToMm);
    pit.clockDeg = uniform(0.0, 360.0);
    pit.edgeMm = uniform(c.radiusMinMm, c.radiusMaxMm);
    pit.lengthMm = 0.0;
    pit.peakMm = uniform(c.depthMinMm, c.depthMaxMm);
    if (!overlapsAny(pit, pits, radius)) pits.push_back(pit);
  }
  return pits;
}

PipeModel makePipeModel(const ScenarioParams& p) {
  std::vector<Defect> defects = p.pipe.defects;
  const std::vector<Defect> pits =
      generateCorrosionPits(p.pipe.corrosion, p.pipe.nominalDiameterMm, p.seed);
  defects.insert(defects.end(), pits.begin(), pits.end());
  return PipeModel(p.pipe.nominalDiameterMm, p.pipe.ovalityPct, p.pipe.ovalityAxisDeg,
                   std::move(defects), p.harsh.waterDepthMm);
}

}  // namespace pipescan::sim::detail
