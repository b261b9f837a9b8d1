// pipescan-bench: the paper's performance table (points per frame -> frames per second) for the
// WHOLE daemon pipeline: capture -> stereo -> fusion -> publish threads joined by the SPSC
// rings, encoding every ring on the wire and publishing it over ZeroMQ to a live subscriber
// that decodes it, with capture-to-publish latency (p50/p99/max) and drops.
//
//   pipescan-bench [--rays N] [--frames K] [--reps R] [--workers W] [--paced-only]
//
// Free-running: frames pre-rendered by the simulator are fed as fast as the pipeline takes
// them (a non-real-time source: nothing is dropped), so fps is the pipeline's throughput.
// Paced: the same frames at 30 fps like a camera (real-time: the drop policy applies), where
// the figures of merit are zero drops and the latency. Latencies are taken after the first 30
// frames (the ring's acquisition searches the whole image); fps counts every frame.
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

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
  bool pin = false;  // stereo alone on core 1, the other stages on core 0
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
constexpr std::uint64_t kWarmUpFrames = 30;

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
  pipe.start();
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

Arguments parse(int argc, char** argv) {
  Arguments arguments;
  for (int i = 1; i < argc; ++i) {
    const std::string key = argv[i];
    auto value = [&]() {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "option %s needs a value (see --help)\n", key.c_str());
        std::exit(2);
      }
      return std::atoi(argv[++i]);
    };
    if (key == "--help" || key == "-h") {
      std::printf(
          "pipescan-bench: fps of the whole pipeline (threads, rings, ZeroMQ to a live "
          "subscriber)\n"
          "  --rays N        only the row with N points per frame (1000, 3000, 6000, 12000)\n"
          "  --frames K      frames per timed run (default 600)\n"
          "  --reps R        timed runs per row, >= 1 (default 5)\n"
          "  --workers W     stereo workers 0..3 (default: rows for 0 and 1)\n"
          "  --paced-only    only the paced 30 fps latency runs\n"
          "  --pin           pin stereo to core 1 and the other stages to core 0\n");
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
    } else if (key == "--paced-only") {
      arguments.pacedOnly = true;
    } else {
      std::fprintf(stderr, "unknown option %s (see --help)\n", key.c_str());
      std::exit(2);
    }
  }
  return arguments;
}

}  // namespace

int main(int argc, char** argv) {
  const Arguments arguments = parse(argc, argv);
  gPin = arguments.pin;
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

  std::printf("\nPaced at 30 fps like a camera (%d frames a run): zero drops and latency wanted\n",
              300);
  std::printf("%8s %8s %10s %10s %10s %7s %9s\n", "points", "workers", "p50 ms", "p99 ms", "max ms",
              "drops", "received");
  bench::printRule(70);
  for (const int rays :
       arguments.rays > 0 ? std::vector<int>{arguments.rays} : std::vector<int>{3000, 6000}) {
    for (const int workers : workerRows) {
      const RunResult result = runOnce(frames, simulator.rig(), rays, 300, workers, 30.0, run++);
      std::printf("%8d %8d %10.2f %10.2f %10.2f %7llu %9llu\n", rays, workers, result.p50Ms,
                  result.p99Ms, result.maxMs, static_cast<unsigned long long>(result.drops),
                  static_cast<unsigned long long>(result.received));
    }
  }
  return 0;
}
