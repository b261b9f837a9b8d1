// `pipescan sim`: render a simulated scenario into a RUN directory (FORMAT.md) plus its ground
// truth. Thin: parse, call sim::writeRun, print.
#include <cstdio>
#include <string>
#include <vector>

#include "command_line.h"
#include "pipescan/common/input_error.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/write_run.h"
#include "progress_line.h"

namespace pipescan::app {

namespace {

void printHelp() {
  std::printf(
      "usage: pipescan sim --scenario NAME --out RUN [--frames N] [--seed S] [--params FILE]\n"
      "                    [--save-params FILE] [--overwrite]\n\n"
      "Renders what the rig's IR pair, colour camera and encoder would record in a simulated\n"
      "pipe into RUN (rig.yaml, frames.csv, left/ right/ rgb/), with the ground truth in\n"
      "RUN/truth.yaml and RUN/truth.csv (never read by `pipescan process`).\n\n"
      "  --scenario NAME     built-in scenario to start from (below)\n"
      "  --out RUN           directory to create\n"
      "  --frames N          number of frames (default: the scenario's)\n"
      "  --seed S            seed of the noise, texture and generated pits (0..2147483647)\n"
      "  --params FILE       override file applied on top of the scenario (YAML, keys below)\n"
      "  --save-params FILE  write the effective parameters as an override file and stop\n"
      "  --overwrite         replace the frames of an existing RUN\n\n%s",
      sim::scenarioHelp().c_str());
}

}  // namespace

int runSimCommand(const std::vector<std::string>& arguments) {
  const CommandLine line("sim", arguments,
                         {"scenario", "out", "frames", "seed", "params", "save-params"},
                         {"help", "overwrite"});
  if (line.has("help")) {
    printHelp();
    return 0;
  }
  line.requirePositional(0, "no positional arguments");
  const auto scenario = line.value("scenario");
  if (!scenario) throw InputError("pipescan sim: --scenario NAME is required (see --help)");
  sim::ScenarioParams params = sim::makeScenario(*scenario);
  if (const auto file = line.value("params")) sim::applyScenarioFile(params, *file);
  params.frameCount = line.intValue("frames", params.frameCount, 1, 1000000);
  params.seed = static_cast<std::uint64_t>(
      line.intValue("seed", static_cast<long long>(params.seed), 0, 2147483647));
  if (const auto file = line.value("save-params")) {
    sim::saveScenarioFile(params, *file);
    std::printf("wrote the parameters of '%s' to %s\n", params.name.c_str(), file->c_str());
    return 0;
  }
  const auto out = line.value("out");
  if (!out) throw InputError("pipescan sim: --out RUN is required (see --help)");
  std::fprintf(stderr, "pipescan sim: %s, %lld frames -> %s\n", params.name.c_str(),
               static_cast<long long>(params.frameCount), out->c_str());
  ProgressLine progress("sim " + params.name, params.frameCount);
  sim::writeRun(
      params, *out,
      [&progress](std::int64_t done, std::int64_t) { progress.update(done, "frames"); },
      line.has("overwrite"));
  progress.finish();
  std::printf("%s\n", out->c_str());
  return 0;
}

}  // namespace pipescan::app
