#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "pipescan/sim/scenario_params.h"
#include "pipescan/sim/simulator.h"
#include "pipescan/source/frame_source.h"

namespace pipescan::source {

/// How the simulated rig delivers frames. Must be valid (the config reader checks the ranges,
/// naming the keys [source.sim] frames, prerender, render_threads).
struct SimSourceOptions {
  bool paced = true;        ///< At the scenario's fps like a camera (real-time), or as fast as
                            ///< the pipeline takes them (not real-time: nothing is dropped).
  std::int64_t frames = 0;  ///< Frames before the end (>= 0); 0: the scenario's frameCount.
  int prerender = 0;        ///< Render this many frames at start and cycle them, 0..4096; 0: live.
  int renderThreads = 1;    ///< Live rendering: threads rendering frames ahead, 1..8 (each with
                            ///< its own simulator, ~150 MB); frames still come in order.
};

/// The built-in simulated rig as a frame source (the daemon's default, the demo and the bench).
/// Frame k is the simulator's frame k with its encoder count, so the daemon measures exactly
/// what `pipescan process` measures on a RUN the simulator wrote. Its timestampNs is
/// CLOCK_MONOTONIC (monotonicNs) when next() hands it over, as the cameras' is, not
/// the scenario's k / fps (which frames.csv of a written RUN holds): nothing measured depends
/// on it. With prerender, frames beyond the rendered ones repeat them (index and encoder count
/// go on increasing, as if the pipe repeated): for benches that must outrun the renderer. With
/// renderThreads > 1, frame k is rendered ahead by thread k mod N (the renderer, not the pipeline,
/// limits a live simulated scan). Bound to the capture thread.
class SimFrameSource final : public FrameSource {
 public:
  /// Throws InputError naming the parameter when `params` are unusable.
  SimFrameSource(const sim::ScenarioParams& params, const SimSourceOptions& options);
  ~SimFrameSource() override;

  std::string description() const override;
  const geometry::Rig& rig() const override;
  SourceStatus next(FrameSet& frame, std::chrono::nanoseconds timeout) override;
  SourceHealth health() const override;
  bool realTime() const override { return options_.paced; }

  const sim::Simulator& simulator() const { return *simulator_; }
  std::int64_t frameCount() const { return frames_; }

 private:
  // One render-ahead thread: renders frames w, w + N, w + 2N, ... into its slot.
  struct RenderSlot {
    std::unique_ptr<sim::Simulator> simulator;
    FrameSet frame;
    std::int64_t frameIndex = -1;  // what `frame` holds once ready
    bool ready = false;
    std::mutex mutex;
    std::condition_variable changed;
    std::thread thread;
  };
  void renderAhead(RenderSlot& slot, std::int64_t first);
  // Stamps `frame` with the capture time and counts it.
  SourceStatus delivered(FrameSet& frame);

  std::unique_ptr<sim::Simulator> simulator_;
  SimSourceOptions options_;
  std::vector<std::unique_ptr<RenderSlot>> slots_;
  std::atomic<bool> stopping_{false};
  std::int64_t frames_ = 0;
  std::int64_t next_ = 0;
  std::vector<FrameSet> prerendered_;
  std::chrono::steady_clock::time_point start_{};
  std::chrono::nanoseconds period_{0};
  SourceHealth health_;
};

}  // namespace pipescan::source
