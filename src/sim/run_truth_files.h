#pragma once

// Writers of RUN/truth.yaml and RUN/truth.csv (docs/simulator.md), used by writeRun.

#include <filesystem>
#include <fstream>

#include "pipescan/geometry/plane.h"
#include "pipescan/sim/frame_truth.h"
#include "pipescan/sim/pipe_model.h"
#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim::detail {

/// Writes RUN/truth.yaml: the scenario (rig_file: rig.yaml), the true laser plane, the pipe and
/// every defect with its extent. Throws std::runtime_error naming the file on failure.
void writeTruthYaml(const std::filesystem::path& path, const ScenarioParams& params,
                    const PipeModel& pipe, const geometry::Plane& plane, double firstRingAxialMm);

/// Appends truth.csv rows, flushed one by one like frames.csv. Bound to one thread.
class TruthCsvWriter {
 public:
  explicit TruthCsvWriter(const std::filesystem::path& path);
  void write(const FrameTruth& truth);

 private:
  std::filesystem::path path_;
  std::ofstream out_;
};

}  // namespace pipescan::sim::detail
