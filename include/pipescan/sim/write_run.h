#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>

#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim {

/// Called after each frame written: (frames done, frames in all).
using RunProgress = std::function<void(std::int64_t done, std::int64_t total)>;

/// Renders params.frameCount frames into a RUN directory (FORMAT.md, via io::RunWriter) plus
/// its ground truth RUN/truth.yaml and RUN/truth.csv (docs/simulator.md), which loadTruth reads.
/// `overwrite` as io::RunWriter. Throws InputError on unusable parameters and
/// std::runtime_error naming the path when a file cannot be written.
void writeRun(const ScenarioParams& params, const std::filesystem::path& runDirectory,
              const RunProgress& progress = {}, bool overwrite = false);

}  // namespace pipescan::sim
