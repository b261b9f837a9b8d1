#pragma once

// Checks that a scenario can be rendered, at the Simulator's boundary: each throws InputError
// naming the parameter and what would be valid. The keys' own ranges are checked where they are
// read (scenario_file.cpp); these are the checks that need several parameters or the geometry.

#include <vector>

#include <Eigen/Core>

#include "pipescan/sim/pipe_model.h"
#include "pipescan/sim/robot_trajectory.h"
#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim::detail {

/// Frame rate, frame count, speed, encoder, imaging ranges, the laser plane's unit normal and its
/// emitter on it, the ghost's intensity.
void validateScenario(const ScenarioParams& params);

/// The rig must sit inside the pipe, above any water, for the whole run: at the first and the
/// last frame every one of `pointsInRigMm` (camera centres, the emitter) must stay within 80 %
/// of the pipe's innermost radius and 5 mm above the water surface.
void checkRigClearance(const ScenarioParams& params, const PipeModel& pipe,
                       const RobotTrajectory& trajectory,
                       const std::vector<Eigen::Vector3d>& pointsInRigMm);

}  // namespace pipescan::sim::detail
