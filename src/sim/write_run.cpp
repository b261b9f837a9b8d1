#include "pipescan/sim/write_run.h"

#include "pipescan/io/run_writer.h"
#include "pipescan/sim/simulator.h"
#include "run_truth_files.h"

namespace pipescan::sim {

void writeRun(const ScenarioParams& params, const std::filesystem::path& runDirectory,
              const RunProgress& progress, bool overwrite) {
  Simulator simulator(params);
  io::RunWriter writer(runDirectory, simulator.rig(), overwrite);
  const FrameTruth first = simulator.truth(0);
  detail::writeTruthYaml(runDirectory / "truth.yaml", simulator.params(), simulator.pipe(),
                         simulator.truePlaneInRig(), first.ringAxialMm);
  detail::TruthCsvWriter truthCsv(runDirectory / "truth.csv");
  FrameSet frame;
  const std::int64_t total = simulator.frameCount();
  for (std::int64_t index = 0; index < total; ++index) {
    simulator.render(index, frame);
    writer.write(frame);
    truthCsv.write(simulator.truth(index));
    if (progress) progress(index + 1, total);
  }
}

}  // namespace pipescan::sim
