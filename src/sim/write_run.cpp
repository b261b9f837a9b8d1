#include "pipescan/sim/write_run.h"

#include <optional>

#include "pipescan/io/run_writer.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"
#include "run_truth_files.h"

namespace pipescan::sim {

void writeRun(const ScenarioParams& params, const std::filesystem::path& runDirectory,
              const RunProgress& progress, bool overwrite) {
  Simulator simulator(params);
  // A colour camera on its own clock needs frames.csv's rgb_t_ns column (docs/simulator.md).
  const bool colourTimes = params.timing.rgbFps > 0.0;
  io::RunWriter writer(runDirectory, simulator.rig(), overwrite, colourTimes);
  const FrameTruth first = simulator.truth(0);
  detail::writeTruthYaml(runDirectory / "truth.yaml", simulator, first.ringAxialMm);
  detail::TruthCsvWriter truthCsv(runDirectory / "truth.csv", hasExtendedEffects(params));
  FrameSet frame;
  const std::int64_t total = simulator.frameCount();
  for (std::int64_t index = 0; index < total; ++index) {
    simulator.render(index, frame);
    const FrameTruth truth = simulator.truth(index);
    std::optional<std::int64_t> rgbTimestampNs;
    if (colourTimes && !frame.rgb.empty()) rgbTimestampNs = truth.rgbTimestampNs;
    writer.write(frame, rgbTimestampNs);
    truthCsv.write(truth);
    if (progress) progress(index + 1, total);
  }
}

}  // namespace pipescan::sim
