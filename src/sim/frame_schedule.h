#pragma once

// When each frame is taken and what the robot has done by then: the simulator's frame clock.
// Pure functions of the scenario and the frame index, so frames may be rendered in any order.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim::detail {

/// True distance travelled along the body axis at frame `frame`, mm: speed x frame / fps.
inline double pathMmAtFrame(const ScenarioParams& params, std::int64_t frame) {
  return params.motion.speedMmPerS * static_cast<double>(frame) / params.fps;
}

/// Timestamp of frame `frame`, ns: round(frame x 1e9 / fps).
inline std::int64_t timestampNsAtFrame(const ScenarioParams& params, std::int64_t frame) {
  return static_cast<std::int64_t>(std::llround(static_cast<double>(frame) * 1e9 / params.fps));
}

/// False in the frames harsh.laser_off_frames lists.
inline bool laserOnAtFrame(const ScenarioParams& params, std::int64_t frame) {
  const std::vector<std::int64_t>& off = params.harsh.laserOffFrames;
  return std::find(off.begin(), off.end(), frame) == off.end();
}

}  // namespace pipescan::sim::detail
