// Scan-core speed: frames per second of the per-frame measurement (stripe extraction ... cross-
// section) on simulator frames, single-threaded and pinned, at 1000/3000/6000/12000 points per
// frame, beside the reference paper's table and a paper-style OpenCV baseline run on the same
// frames. Also counts heap allocations per frame in steady state (must be 0).
//
//   scan_core_bench [--scenario NAME] [--frames K] [--reps R] [--core C] [--rays N]
//                   [--baseline 0|1]
// For instruction counts (load-independent), run one row under callgrind and divide the
// instructions inside ScanCore::process by the frames processed (printed):
//   valgrind --tool=callgrind --toggle-collect='pipescan::profile::ScanCore::process*'
//            scan_core_bench --rays 3000 --baseline 0 --reps 3   (one command line)
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "allocation_counter.h"
#include "bench_support.h"
#include "paper_baseline.h"
#include "pipescan/profile/scan_core.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"

using namespace pipescan;

namespace {

struct Arguments {
  std::string scenario = "defects_300";
  int frames = 12;
  int reps = 15;
  int core = 0;
  int rays = 0;          // 0: every row of the table
  bool baseline = true;  // also time the paper-style baseline
};

void printHelp() {
  std::printf(
      "scan_core_bench: frames/s of the scan core on simulator frames, one pinned core\n"
      "  --scenario NAME   simulator scenario (default defects_300)\n"
      "  --frames K        distinct frames rendered and cycled through (default 12)\n"
      "  --reps R          timed passes over the frames, >= 3 (default 15)\n"
      "  --core C          core to pin to (default 0; or run under taskset)\n"
      "  --rays N          only the row with N points per frame (1000, 3000, 6000, 12000)\n"
      "  --baseline 0|1    time the paper-style baseline too (default 1)\n");
}

Arguments parse(int argc, char** argv) {
  Arguments arguments;
  for (int i = 1; i < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--help" || key == "-h") {
      printHelp();
      std::exit(0);
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "option %s needs a value (see --help)\n", argv[i]);
      std::exit(2);
    }
    if (key == "--scenario")
      arguments.scenario = argv[i + 1];
    else if (key == "--frames")
      arguments.frames = std::max(1, std::atoi(argv[i + 1]));
    else if (key == "--reps")
      arguments.reps = std::max(3, std::atoi(argv[i + 1]));
    else if (key == "--core")
      arguments.core = std::atoi(argv[i + 1]);
    else if (key == "--rays")
      arguments.rays = std::atoi(argv[i + 1]);
    else if (key == "--baseline")
      arguments.baseline = std::atoi(argv[i + 1]) != 0;
    else {
      std::fprintf(stderr, "unknown option %s (see --help)\n", argv[i]);
      std::exit(2);
    }
  }
  return arguments;
}

template <typename Process>
bench::Spread measureFps(const std::vector<FrameSet>& frames, int reps, Process&& process) {
  for (const FrameSet& frame : frames) process(frame);  // warm-up pass
  std::vector<double> fps;
  fps.reserve(static_cast<std::size_t>(reps));
  for (int rep = 0; rep < reps; ++rep) {
    const double start = bench::nowSeconds();
    for (const FrameSet& frame : frames) process(frame);
    fps.push_back(static_cast<double>(frames.size()) / (bench::nowSeconds() - start));
  }
  return bench::spreadOf(fps);
}

}  // namespace

int main(int argc, char** argv) {
  const Arguments arguments = parse(argc, argv);
  bench::pinCurrentThread(arguments.core);
  sim::Simulator simulator(sim::makeScenario(arguments.scenario));
  std::fprintf(stderr, "rendering %d frames of %s...\n", arguments.frames,
               arguments.scenario.c_str());
  std::vector<FrameSet> frames(static_cast<std::size_t>(arguments.frames));
  for (int i = 0; i < arguments.frames; ++i) {
    FrameSet rendered;
    simulator.render(i, rendered);
    frames[static_cast<std::size_t>(i)] = rendered;  // each frame owns its buffers
  }
  const geometry::Rig& rig = simulator.rig();

  std::printf("scan core, one core (pinned to %d), %s, %dx%d, %d frames x %d reps\n",
              arguments.core, arguments.scenario.c_str(), rig.left.widthPx, rig.left.heightPx,
              arguments.frames, arguments.reps);
  std::printf("%-8s %-24s %-10s %-10s %-12s %-14s %-10s\n", "points", "ours fps median (range)",
              "ms/frame", "allocs/fr", "target fps", "paper fps(4c)", "x baseline");
  bench::printRule(96);
  struct Row {
    int rays;
    int target;
    int paper;
  };
  const Row rows[] = {{1000, 1000, 60}, {3000, 600, 30}, {6000, 400, 10}, {12000, 0, 0}};
  bench::Spread baselineFps;
  if (arguments.baseline) {
    bench::PaperBaseline baseline(rig, 3000);
    baselineFps = measureFps(frames, std::max(3, arguments.reps / 3),
                             [&](const FrameSet& frame) { baseline.process(frame); });
  }
  for (const Row& row : rows) {
    if (arguments.rays > 0 && row.rays != arguments.rays) continue;
    profile::ScanCoreOptions options;
    options.rayCount = row.rays;
    profile::ScanCore core(rig, options);
    profile::RingScan ring;
    for (const FrameSet& frame : frames) core.process(frame, ring);  // sizes the ring once
    // Allocations counted inside process() only, not the harness's own bookkeeping.
    std::uint64_t allocations = 0;
    std::uint64_t calls = 0;
    const bench::Spread fps = measureFps(frames, arguments.reps, [&](const FrameSet& frame) {
      const std::uint64_t before = bench::allocationCount();
      core.process(frame, ring);
      allocations += bench::allocationCount() - before;
      ++calls;
    });
    const double allocationsPerFrame =
        static_cast<double>(allocations) / static_cast<double>(std::max<std::uint64_t>(calls, 1));
    char ours[64], target[16], paper[16];
    std::snprintf(ours, sizeof ours, "%.0f (%.0f-%.0f)", fps.median, fps.min, fps.max);
    std::snprintf(target, sizeof target, row.target ? ">= %d" : "-", row.target);
    std::snprintf(paper, sizeof paper, row.paper ? "%d" : "-", row.paper);
    char ratio[16];
    std::snprintf(ratio, sizeof ratio, arguments.baseline ? "%.1f" : "-",
                  fps.median / baselineFps.median);
    std::printf("%-8d %-24s %-10.3f %-10.2f %-12s %-14s %-10s\n", row.rays, ours,
                1000.0 / fps.median, allocationsPerFrame, target, paper, ratio);
    std::printf("  (%llu frames through ScanCore::process, warm-up included)\n",
                static_cast<unsigned long long>(calls + frames.size()));
  }
  bench::printRule(96);
  if (!arguments.baseline) return 0;
  std::printf(
      "paper-style baseline (remap both images, threshold, morphology, HoughCircles, ray\n"
      "casting, row search; integer pixels): %.1f fps median (%.1f-%.1f), 3000 rays\n",
      baselineFps.median, baselineFps.min, baselineFps.max);
  return 0;
}
