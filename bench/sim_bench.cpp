// Single-core rendering speed of the simulator: both IR images and the colour image per frame,
// for each built-in scenario. Reference: the live demo needs 30 frames/s on one core (issue
// "Foundation"); the paper's robot records at 30 fps.
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "bench_support.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"

namespace {

// CPU time of the calling thread, s: on a shared machine it excludes the time the thread waited
// for the core (it still includes slow-down from other work on sibling threads and caches).
double threadCpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pipescan;
  const int frames = argc > 1 ? std::max(3, std::atoi(argv[1])) : 15;
  std::vector<std::string> names = sim::scenarioNames();
  if (argc > 2) names = {argv[2]};
  bench::pinCurrentThread(0);
  std::printf("sim_bench: %d renders per scenario, one thread pinned to core 0\n", frames);
  std::printf("%-22s %8s %8s %8s %9s %9s %9s %8s\n", "scenario", "fps med", "fps min", "fps max",
              "ms med", "cpu ms", "cpu fps", "setup s");
  bench::printRule(90);
  // Each scenario as built in, then clean_300 without the colour camera (its share of the time).
  std::vector<std::pair<std::string, bool>> runs;
  for (const std::string& name : names) runs.emplace_back(name, true);
  if (argc <= 2) runs.emplace_back("clean_300", false);
  for (const auto& [name, rgb] : runs) {
    sim::ScenarioParams params = sim::makeScenario(name);
    params.imaging.renderRgb = rgb;
    const std::string label = rgb ? name : name + " (IR only)";
    const double start = bench::nowSeconds();
    sim::Simulator simulator(params);
    const double setup = bench::nowSeconds() - start;
    FrameSet frame;
    simulator.render(0, frame);  // allocate the buffers once
    std::vector<double> rates;
    std::vector<double> millis;
    std::vector<double> cpuMillis;
    for (int i = 0; i < frames; ++i) {
      const std::int64_t index = (i * 37) % simulator.frameCount();
      const double begin = bench::nowSeconds();
      const double cpuBegin = threadCpuSeconds();
      simulator.render(index, frame);
      cpuMillis.push_back(1e3 * (threadCpuSeconds() - cpuBegin));
      const double seconds = bench::nowSeconds() - begin;
      rates.push_back(1.0 / seconds);
      millis.push_back(1e3 * seconds);
    }
    const bench::Spread fps = bench::spreadOf(rates);
    const bench::Spread ms = bench::spreadOf(millis);
    const bench::Spread cpu = bench::spreadOf(cpuMillis);
    std::printf("%-22s %8.1f %8.1f %8.1f %9.1f %9.1f %9.1f %8.2f\n", label.c_str(), fps.median,
                fps.min, fps.max, ms.median, cpu.median, 1e3 / cpu.median, setup);
  }
  bench::printRule(90);
  std::printf("reference: 30 fps on one core for the live demo (2 x 1280x720 IR + colour)\n");
  return 0;
}
