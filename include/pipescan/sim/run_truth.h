#pragma once

#include <filesystem>
#include <vector>

#include "pipescan/sim/frame_truth.h"
#include "pipescan/sim/pipe_model.h"
#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim {

/// Everything needed to score a reconstruction of a simulated RUN: what loadTruth rebuilds from
/// RUN/truth.yaml and RUN/truth.csv (files the processor never reads). Value type.
struct RunTruth {
  ScenarioParams params;           ///< As simulated; rig from RUN/rig.yaml, true laser plane.
  PipeModel pipe;                  ///< The wall, with every defect (generated pits included).
  std::vector<FrameTruth> frames;  ///< One per frame of frames.csv, in order.
  double firstRingAxialMm = 0.0;   ///< Pipe-frame z of frame 0's ring: distance_mm's zero.
  int truthVersion = 1;            ///< 2: extended effects (docs/simulator.md).
  std::vector<MotionEventTruth> motionEvents;  ///< Stops and reversals (version 2).
};

/// Reads RUN/truth.yaml and RUN/truth.csv written by writeRun. Throws InputError naming the file
/// and key or row when they are missing or malformed.
RunTruth loadTruth(const std::filesystem::path& runDirectory);

}  // namespace pipescan::sim
