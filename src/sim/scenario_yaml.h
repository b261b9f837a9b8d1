#pragma once

// The scenario parameters as a FileStorage map, shared by override files (scenario_file.cpp)
// and the scenario section of RUN/truth.yaml (run_truth.cpp).

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim::detail {

/// Applies the keys of `map` on top of `params`; `file` names the source in errors and relative
/// rig_file paths are resolved against `folder`. Throws InputError naming file and key.
void readScenario(ScenarioParams& params, const cv::FileNode& map, const std::string& file,
                  const std::filesystem::path& folder);

/// Writes every parameter as keys of the currently open map of `storage` (the top level or a
/// "{" section); the rig as its name, or as rig_file: `rigFile` when that is not empty.
void writeScenario(cv::FileStorage& storage, const ScenarioParams& params,
                   const std::string& rigFile);

}  // namespace pipescan::sim::detail
