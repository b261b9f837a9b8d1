#pragma once

// The laser ring's dim and bright sectors (RingParams): the scenario's own plus those drawn
// from the seed, and the brightness factor they give at a clock about the emitter.

#include <cstdint>
#include <vector>

#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim::detail {

/// ring.sectors followed by ring.sector_count sectors drawn from `seed`: centre uniform around
/// the ring, width uniform in [sector_width_min_deg, max], gain log-uniform in
/// [sector_gain_min, max] (as likely a factor 2 dimmer as 2 brighter).
std::vector<RingSector> ringSectors(const RingParams& ring, std::uint64_t seed);

/// The product of every sector's factor at rig clock `clockDeg` about the emitter: `gain` inside
/// a sector, 1 outside, a raised-cosine transition of `edgeDeg` centred on each boundary.
double sectorFactor(const std::vector<RingSector>& sectors, double edgeDeg, double clockDeg);

}  // namespace pipescan::sim::detail
