#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "pipescan/geometry/rig.h"
#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim {

/// Names of the built-in scenarios, in the order --help lists them.
std::vector<std::string> scenarioNames();

/// The built-in scenario `name`. Throws InputError naming the valid names otherwise.
ScenarioParams makeScenario(const std::string& name);

/// Names of the built-in rigs: "standard_300" (300 mm pipes) and "wide_600" (600 mm pipes).
std::vector<std::string> rigNames();

/// The built-in rig `name` (its laserPlane unset) and its true laser sheet (plane and emitter).
/// Throws InputError naming the valid names otherwise.
geometry::Rig makeRig(const std::string& name, LaserParams* laser = nullptr);

/// Applies a user's override file (OpenCV FileStorage YAML, keys in docs/simulator.md) on top of
/// `params`. Relative paths inside (rig_file) are relative to the file's folder. Throws
/// InputError naming the file and key on an unknown key, a wrong type or an invalid value.
void applyScenarioFile(ScenarioParams& params, const std::filesystem::path& path);

/// Writes `params` as an override file that applyScenarioFile reads back to the same
/// parameters (with the rig written as its name, or as rig_file: `rigFile` when given).
/// Throws std::runtime_error naming the file when it cannot be written.
void saveScenarioFile(const ScenarioParams& params, const std::filesystem::path& path,
                      const std::string& rigFile = "");

/// True when `motion` uses a crawler effect (side-slip, slip stretches, stops, reversals,
/// vibration).
bool hasCrawlerEffects(const MotionParams& motion);

/// True when `params` uses any effect beyond version 1 of the scenario and truth formats
/// (crawler effects, ring, bloom, speckle, reflection, invert, timing): then truth.yaml is
/// truth_version 2 and truth.csv has the extended columns (docs/simulator.md).
bool hasExtendedEffects(const ScenarioParams& params);

/// Multi-line text for `pipescan sim --help`: each scenario with its main parameters, then
/// every override-file key with its meaning.
std::string scenarioHelp();

}  // namespace pipescan::sim
