// pipescan-bench: the paper's performance table (points per frame -> frames per second) for the
// WHOLE daemon pipeline: capture -> stereo -> fusion -> publish threads joined by the SPSC
// rings, encoding every ring on the wire and publishing it over ZeroMQ to a live subscriber
// that decodes it, with capture-to-publish latency (p50/p99/max) and drops.
//
//   pipescan-bench [--rays N] [--frames K] [--reps R] [--workers W] [--paced-only] [--pin]
//                  [--rt] [--paced-reps R] [--load N | --load-command CMD]
//
// Free-running: frames pre-rendered by the simulator are fed as fast as the pipeline takes
// them (a non-real-time source: nothing is dropped), so fps is the pipeline's throughput.
// Paced: the same frames at 30 fps like a camera (real-time: the drop policy applies), where
// the figures of merit are zero drops and the latency. Latencies are taken after the first 30
// frames (the ring's acquisition searches the whole image); fps counts every frame.
//
// Issue 12's figure: paced at 30 fps with 6000 points, p99 capture -> publish <= 5 ms while a
// background load runs (--load N busy processes at normal priority, or --load-command, e.g. a
// compile in a loop): the paced table then has a row without and one with the load. --rt puts
// the paced runs' threads under SCHED_FIFO on pinned cores and locks the process's memory, as
// the daemon's [threads.*] tables can (realTimePlacement below).
#include <sys/mman.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "background_load.h"
#include "bench_support.h"
#include "pipescan/pipeline/pipeline.h"
#include "pipescan/pipeline/tether_sink.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"
#include "pipescan/tether/publisher.h"
#include "pipescan/tether/subscriber.h"
#include "pipescan/wire/ring_codec.h"

using namespace pipescan;

namespace {

struct Arguments {
  int rays = 0;  // 0: every row
  int frames = 600;
  int reps = 5;
  int workers = -1;  // -1: 0 and 1
  bool pacedOnly = false;
  bool pin = false;       // stereo alone on core 1, the other stages on core 0
  bool realTime = false;  // SCHED_FIFO for the pipeline's threads, memory locked
  int pacedReps = 3;
  bench::LoadOptions load;
  int prerender = 24;
};

// Pre-rendered frames cycled as a source (as SimFrameSource's prerender, rendered once per
// bench so every run measures the pipeline, not the renderer).
class CycledFrames final : public source::FrameSource {
 public:
  CycledFrames(const std::vector<FrameSet>& frames, const geometry::Rig& rig, int count,
               double pacedFps)
      : frames_(frames), rig_(rig), count_(count), pacedFps_(pacedFps) {}

  std::string description() const override { return "bench frames"; }
  const geometry::Rig& rig() const override { return rig_; }
  bool realTime() const override { return pacedFps_ > 0; }
  source::SourceHealth health() const override { return {}; }

  source::SourceStatus next(FrameSet& frame, std::chrono::nanoseconds timeout) override {
    if (next_ >= count_) return source::SourceStatus::End;
    if (pacedFps_ > 0) {
      const auto now = std::chrono::steady_clock::now();
      if (next_ == 0) start_ = now;
      const auto due =
          start_ + std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 * next_ / pacedFps_));
      if (due - now > timeout) {
        std::this_thread::sleep_for(timeout);
        return source::SourceStatus::Timeout;
      }
      std::this_thread::sleep_until(due);
    }
    const auto cycle = static_cast<std::int64_t>(frames_.size());
    const FrameSet& source = frames_[static_cast<std::size_t>(next_ % cycle)];
    source.left.copyTo(frame.left);  // the copy a V4L2 source makes from its mmap buffer
    source.right.copyTo(frame.right);
    source.rgb.copyTo(frame.rgb);
    const std::int64_t lap = next_ / cycle;
    const std::int64_t countsPerLap =
        (frames_.back().encoderCounts - frames_.front().encoderCounts) * cycle / (cycle - 1);
    frame.index = next_;
    frame.timestampNs = next_ * 33'333'333;
    frame.encoderCounts = source.encoderCounts + lap * countsPerLap;
    ++next_;
    return source::SourceStatus::Frame;
  }

 private:
  const std::vector<FrameSet>& frames_;
  const geometry::Rig& rig_;
  std::int64_t count_;
  double pacedFps_;
  std::int64_t next_ = 0;
  std::chrono::steady_clock::time_point start_{};
};

struct RunResult {
  double fps = 0.0;
  double p50Ms = 0.0;
  double p99Ms = 0.0;
  double maxMs = 0.0;
  std::uint64_t drops = 0;
  std::uint64_t received = 0;
};

bool gPin = false;
bool gRealTime = false;
constexpr std::uint64_t kWarmUpFrames = 30;
constexpr int kPacedFrames = 300;
// Lets a background load's processes reach their steady state (caches, page churn) first.
constexpr auto kLoadSettle = std::chrono::seconds(1);

// The real-time placement of --rt for the paced runs, the one a 2-core robot's pipescand.toml
// should carry in its [threads.*] tables (config/README.md): the whole capture -> publish chain
// under SCHED_FIFO on one core, core 1, the other left to the rest of the machine.
// - FIFO puts the chain above any normal process, so a compile or a logger cannot make it wait
//   its turn.
// - One core, because this kernel (PREEMPT_NONE, as most distribution kernels) switches to a
//   woken real-time thread only when the running task leaves the kernel: a hand-off to a thread
//   on the other core waits for whatever system call the load is in there. On one core only
//   capture's own wake-up meets the load, and that comes before the capture timestamp; each
//   later stage is woken by the one before it on a core the load has already left. Under a
//   compile loop at 6000 points: p99 2.5-2.7 ms so, 3.2-16 ms with stereo on core 1 and a
//   worker, fusion and publish on core 0, 5.3 ms unpinned (threads moved between the cores).
// - Downstream stages rank higher: a frame in flight is finished before the next is started;
//   capture, whose work is a short copy out of the camera's buffer, ranks above all so a frame
//   is never taken late. A stereo worker (pipeline.stereo_workers = 1) gets the other core at
//   its leader's priority: its wake-up meets the load there, but ForkJoin lets stereo take over
//   a share the worker has not started, so it can only help (6000 points, 4 busy processes:
//   p99 2.9-3.4 ms with it, 3.8-4.1 ms without).
// - At most 50, as config/README.md asks: the kernel's threaded interrupt handlers (50 here and
//   on PREEMPT_RT) go first, so a camera's or the tether's interrupt is never held up by a frame.
void realTimePlacement(pipeline::StagePlacements& threads) {
  auto place = [](pipeline::ThreadPlacement& thread, int cpu, int priority) {
    thread.cpu = cpu;
    thread.policy = pipeline::SchedPolicy::Fifo;
    thread.priority = priority;
  };
  place(threads.capture, 1, 50);
  place(threads.stereo, 1, 47);
  place(threads.stereoWorker, 0, 47);
  place(threads.fusion, 1, 48);
  place(threads.publish, 1, 49);
}

RunResult runOnce(const std::vector<FrameSet>& frames, const geometry::Rig& rig, int rays,
                  int count, int workers, double pacedFps, int run) {
  const std::string endpoint =
      "ipc:///tmp/pipescan-bench-" + std::to_string(getpid()) + "-" + std::to_string(run);
  tether::Publisher publisher(endpoint, 1000);
  pipeline::TetherSink sink(&publisher, nullptr, {.statusHz = 5.0, .sessionId = 1, .startNs = 0});
  CycledFrames source(frames, rig, count, pacedFps);
  pipeline::PipelineOptions options;
  options.scan.rayCount = rays;
  options.pipeline.stereoWorkers = workers;
  options.startMeasuring = false;
  if (gPin) {
    options.threads.stereo.cpu = 1;
    options.threads.stereoWorker.cpu = 0;
    options.threads.capture.cpu = 0;
    options.threads.fusion.cpu = 0;
    options.threads.publish.cpu = 0;
  }
  // Free-running, FIFO threads would take both cores whole (the machine's other work with them).
  if (gRealTime && pacedFps > 0) realTimePlacement(options.threads);
  pipeline::Pipeline pipe(source, sink, options);
  sink.attach(&pipe);

  // The live subscriber decodes every ring, as a station does.
  std::atomic<bool> subscribed{false};
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> received{0};
  std::thread station([&] {
    tether::Subscriber subscriber(endpoint);
    wire::RingDecoder decoder;
    profile::RingScan ring;
    wire::RingMeta meta;
    tether::TetherMessage message;
    while (!done.load()) {
      if (!subscriber.receive(message, std::chrono::milliseconds(50))) continue;
      if (message.topic == "status") subscribed.store(true);
      if (message.topic == "ring") {
        decoder.decode(message.payloadView(), ring, meta);
        received.fetch_add(1);
      }
    }
  });
  const std::vector<std::string> warnings = pipe.start();
  if (run == 0) {
    for (const std::string& warning : warnings) std::fprintf(stderr, "%s\n", warning.c_str());
  }
  while (!subscribed.load()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const double started = bench::nowSeconds();
  pipe.setMeasuring(true);
  // Latency in steady state: the first frames acquire the ring with a whole-image search.
  while (received.load() < kWarmUpFrames && !pipe.finished()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  sink.resetLatencies();
  pipe.join();
  const double seconds = bench::nowSeconds() - started;
  // Let the subscriber take what is in flight.
  for (int i = 0; i < 100 && received.load() < static_cast<std::uint64_t>(count); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  done.store(true);
  station.join();

  RunResult result;
  result.fps = count / seconds;
  const pipeline::LatencyHistogram latency = sink.latencies();
  result.p50Ms = static_cast<double>(latency.quantileNs(0.5)) * 1e-6;
  result.p99Ms = static_cast<double>(latency.quantileNs(0.99)) * 1e-6;
  result.maxMs = static_cast<double>(latency.maxNs()) * 1e-6;
  for (const auto& stage : pipe.snapshot().stages) result.drops += stage.dropped;
  result.drops += publisher.dropped();
  result.received = received.load();
  return result;
}

const char* paperFps(int rays) {
  switch (rays) {
    case 1000:
      return "60";
    case 3000:
      return "30";
    case 6000:
      return "10";
    default:
      return "-";
  }
}

std::string medianAndRange(std::vector<double> samples) {
  const bench::Spread spread = bench::spreadOf(samples);
  char text[64];
  std::snprintf(text, sizeof text, "%.2f (%.2f-%.2f)", spread.median, spread.min, spread.max);
  return text;
}

Arguments parse(int argc, char** argv) {
  Arguments arguments;
  for (int i = 1; i < argc; ++i) {
    const std::string key = argv[i];
    auto text = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "option %s needs a value (see --help)\n", key.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    auto value = [&]() { return std::atoi(text().c_str()); };
    if (key == "--help" || key == "-h") {
      std::printf(
          "pipescan-bench: fps of the whole pipeline (threads, rings, ZeroMQ to a live "
          "subscriber)\n"
          "  --rays N        only the row with N points per frame (1000, 3000, 6000, 12000)\n"
          "  --frames K      frames per timed run (default 600)\n"
          "  --reps R        timed runs per row, >= 1 (default 5)\n"
          "  --workers W     stereo workers 0..3 (default: rows for 0 and 1)\n"
          "  --paced-only    only the paced 30 fps latency runs\n"
          "  --pin           pin stereo to core 1 and the other stages to core 0\n"
          "  --rt            paced runs in the real-time placement: SCHED_FIFO (capture 50,\n"
          "                  publish 49, fusion 48, stereo 47) all on core 1, stereo workers\n"
          "                  on core 0 (47), memory locked (mlockall); needs root or\n"
          "                  CAP_SYS_NICE + CAP_IPC_LOCK (else warns, runs without)\n"
          "  --paced-reps R  paced runs per row, >= 1 (default 3; median and range)\n"
          "  --load N        paced rows again under N busy processes at normal priority\n"
          "                  (cycling cpu, memory, page churn: a compile's mix)\n"
          "  --load-command CMD  the same under `sh -c CMD` instead (e.g. a compile loop)\n");
      std::exit(0);
    } else if (key == "--rays") {
      arguments.rays = value();
    } else if (key == "--frames") {
      arguments.frames = std::max(50, value());
    } else if (key == "--reps") {
      arguments.reps = std::max(1, value());
    } else if (key == "--workers") {
      arguments.workers = value();
    } else if (key == "--pin") {
      arguments.pin = true;
    } else if (key == "--rt") {
      arguments.realTime = true;
    } else if (key == "--paced-reps") {
      arguments.pacedReps = std::max(1, value());
    } else if (key == "--load") {
      arguments.load.processes = std::max(0, value());
    } else if (key == "--load-command") {
      arguments.load.command = text();
    } else if (key == "--paced-only") {
      arguments.pacedOnly = true;
    } else {
      std::fprintf(stderr, "unknown option %s (see --help)\n", key.c_str());
      std::exit(2);
    }
  }
  return arguments;
}

// The paced table: each row `pacedReps` runs, without the background load and (when one is
// asked for) with it.
void printPaced(const Arguments& arguments, const std::vector<FrameSet>& frames,
                const geometry::Rig& rig, const std::vector<int>& workerRows, int& run) {
  const bool withLoad = arguments.load.processes > 0 || !arguments.load.command.empty();
  std::printf(
      "\nPaced at 30 fps like a camera (%d frames a run, %d runs a row; placement: %s): zero "
      "drops and latency wanted\n",
      kPacedFrames, arguments.pacedReps,
      gRealTime ? "real-time: SCHED_FIFO, chain on core 1"
                : (gPin ? "default policy, pinned" : "default"));
  if (withLoad) {
    std::printf("load: %s\n", bench::BackgroundLoad::describe(arguments.load).c_str());
  }
  std::printf("%6s %8s %8s %20s %20s %10s %7s %9s\n", "load", "points", "workers", "p50 ms (range)",
              "p99 ms (range)", "max ms", "drops", "received");
  bench::printRule(95);
  const std::vector<int> rows =
      arguments.rays > 0 ? std::vector<int>{arguments.rays} : std::vector<int>{3000, 6000};
  for (const bool loaded : withLoad ? std::vector<bool>{false, true} : std::vector<bool>{false}) {
    std::optional<bench::BackgroundLoad> load;
    if (loaded) {
      load.emplace(arguments.load);
      std::this_thread::sleep_for(kLoadSettle);
    }
    for (const int rays : rows) {
      for (const int workers : workerRows) {
        std::vector<double> p50;
        std::vector<double> p99;
        double worst = 0.0;
        std::uint64_t drops = 0;
        std::uint64_t received = 0;
        for (int rep = 0; rep < arguments.pacedReps; ++rep) {
          const RunResult result = runOnce(frames, rig, rays, kPacedFrames, workers, 30.0, run++);
          p50.push_back(result.p50Ms);
          p99.push_back(result.p99Ms);
          worst = std::max(worst, result.maxMs);
          drops += result.drops;
          received += result.received;
        }
        std::printf("%6s %8d %8d %20s %20s %10.2f %7llu %9llu\n", loaded ? "yes" : "no", rays,
                    workers, medianAndRange(p50).c_str(), medianAndRange(p99).c_str(), worst,
                    static_cast<unsigned long long>(drops),
                    static_cast<unsigned long long>(received));
        std::fflush(stdout);
      }
    }
  }
}

// mlockall for --rt: no page fault (a page reclaimed under a load's memory pressure, a stack
// page first touched) in the real-time threads. Warns and goes on when refused.
void lockMemory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    std::fprintf(stderr, "mlockall refused (%s): memory not locked (needs CAP_IPC_LOCK)\n",
                 std::strerror(errno));
  }
}

}  // namespace

int main(int argc, char** argv) {
  const Arguments arguments = parse(argc, argv);
  gPin = arguments.pin;
  gRealTime = arguments.realTime;
  sim::ScenarioParams params = sim::makeScenario("defects_300");
  sim::Simulator simulator(params);
  std::vector<FrameSet> frames(static_cast<std::size_t>(arguments.prerender));
  std::fprintf(stderr, "rendering %d frames of %s ...\n", arguments.prerender, params.name.c_str());
  for (int k = 0; k < arguments.prerender; ++k) {
    simulator.render(k, frames[static_cast<std::size_t>(k)]);
  }
  const std::vector<int> rows = arguments.rays > 0 ? std::vector<int>{arguments.rays}
                                                   : std::vector<int>{1000, 3000, 6000, 12000};
  const std::vector<int> workerRows =
      arguments.workers >= 0 ? std::vector<int>{arguments.workers} : std::vector<int>{0, 1};
  const unsigned cores = std::thread::hardware_concurrency();
  int run = 0;
  // After the frames are rendered: they are locked too, as a camera's mmap buffers would be.
  if (gRealTime) lockMemory();

  if (!arguments.pacedOnly) {
    std::printf(
        "\nWhole pipeline, free-running (%d frames a run, %d runs, %u cores; paper: 4 "
        "cores, ROS)\n",
        arguments.frames, arguments.reps, cores);
    std::printf("%8s %8s %22s %8s %10s %10s %10s %7s\n", "points", "workers", "fps median (range)",
                "paper", "p50 ms", "p99 ms", "max ms", "drops");
    bench::printRule(92);
    for (const int rays : rows) {
      for (const int workers : workerRows) {
        std::vector<double> fps;
        RunResult last;
        double p99 = 0.0;
        double worst = 0.0;
        std::uint64_t drops = 0;
        for (int rep = 0; rep < arguments.reps; ++rep) {
          last = runOnce(frames, simulator.rig(), rays, arguments.frames, workers, 0.0, run++);
          fps.push_back(last.fps);
          p99 = std::max(p99, last.p99Ms);
          worst = std::max(worst, last.maxMs);
          drops += last.drops;
        }
        const bench::Spread spread = bench::spreadOf(fps);
        char range[64];
        std::snprintf(range, sizeof range, "%.0f (%.0f-%.0f)", spread.median, spread.min,
                      spread.max);
        std::printf("%8d %8d %22s %8s %10.2f %10.2f %10.2f %7llu\n", rays, workers, range,
                    paperFps(rays), last.p50Ms, p99, worst, static_cast<unsigned long long>(drops));
      }
    }
  }

  printPaced(arguments, frames, simulator.rig(), workerRows, run);
  return 0;
}
