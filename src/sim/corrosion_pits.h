#pragma once

// The pipe a scenario describes: its explicit defects plus the corrosion pits drawn from the
// seed.

#include <cstdint>
#include <vector>

#include "pipescan/sim/defect.h"
#include "pipescan/sim/pipe_model.h"
#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim::detail {

/// `corrosion.pitCount` non-overlapping Round pits (no plateau, so every pit's peak is its own
/// depth) on a wall of `nominalDiameterMm`, placed by rejection from the counter-based stream
/// of `seed`: at most 200 draws per pit, so a crowded range yields fewer pits. Throws InputError
/// when the ranges are empty or inverted.
std::vector<Defect> generateCorrosionPits(const CorrosionParams& corrosion,
                                          double nominalDiameterMm, std::uint64_t seed);

/// The PipeModel of `params`: pipe.defects, then the generated pits, and the water. Throws
/// InputError (from the pits or the PipeModel) naming the parameter.
PipeModel makePipeModel(const ScenarioParams& params);

}  // namespace pipescan::sim::detail
