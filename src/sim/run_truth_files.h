#pragma once

// Writers of RUN/truth.yaml and RUN/truth.csv (docs/simulator.md), used by writeRun.

#include <filesystem>
#include <fstream>

#include "pipescan/geometry/plane.h"
#include "pipescan/sim/frame_truth.h"
#include "pipescan/sim/pipe_model.h"
#include "pipescan/sim/scenario_params.h"
#include "pipescan/sim/simulator.h"

namespace pipescan::sim::detail {

/// Writes RUN/truth.yaml: the scenario (rig_file: rig.yaml), the true laser plane, the pipe and
/// every defect with its extent; with extended effects (truth_version 2) also what they drew
/// from the seed and did (docs/simulator.md). Throws std::runtime_error naming the file on
/// failure.
void writeTruthYaml(const std::filesystem::path& path, const Simulator& simulator,
                    double firstRingAxialMm);

/// Appends truth.csv rows, flushed one by one like frames.csv; `extended`: with the columns of
/// truth_version 2. Bound to one thread.
class TruthCsvWriter {
 public:
  TruthCsvWriter(const std::filesystem::path& path, bool extended);
  void write(const FrameTruth& truth);

 private:
  std::filesystem::path path_;
  std::ofstream out_;
  bool extended_;
};

}  // namespace pipescan::sim::detail
