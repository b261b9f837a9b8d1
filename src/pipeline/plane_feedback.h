#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>

#include "pipescan/geometry/plane.h"
#include "pipescan/pipeline/wake_event.h"
#include "pipescan/profile/scan_core.h"

namespace pipescan::pipeline {

/// fusion -> stereo: the laser plane that predicts frame k's disparities is fusion's after
/// frame k - profile::kPredictionPlaneLag, exactly as in profile::ScanCore, so stereo waits for
/// it. The history holds kPredictionPlaneLag planes; fusion overwrites the one for frame k only
/// after fusing frame k, which stereo has finished with by then, so the entries need no lock:
/// the release store of the count publishes each one.
///
/// Thread-safety: record() on the fusion thread; ready(), await() and forFrame() on the stereo
/// thread.
class PlaneFeedback {
 public:
  /// `fixedPlane`: a calibrated plane fusion uses throughout (rig.yaml's), if any.
  explicit PlaneFeedback(std::optional<geometry::Plane> fixedPlane)
      : history_(std::move(fixedPlane)) {}

  /// Fusion: the plane it has after its next frame (frames counted from 0); wakes stereo.
  void record(const std::optional<geometry::Plane>& plane) {
    history_.record(recorded_, plane);
    ++recorded_;
    framesFused_.store(recorded_, std::memory_order_release);
    fused_.notify();
  }

  /// Stereo: the plane for the frame numbered `framesSeen` is known.
  bool ready(std::int64_t framesSeen) const {
    return framesFused_.load(std::memory_order_acquire) >=
           framesSeen - profile::kPredictionPlaneLag + 1;
  }
  /// Stereo: blocks until ready(framesSeen), re-checking every `slice`.
  void await(std::int64_t framesSeen, std::chrono::nanoseconds slice) const {
    for (;;) {
      const std::uint32_t generation = fused_.generation();
      if (ready(framesSeen)) return;
      fused_.waitFor(generation, slice);
    }
  }
  /// Stereo, once ready(framesSeen): the plane that predicts that frame.
  std::optional<geometry::Plane> forFrame(std::int64_t framesSeen) const {
    return history_.forFrame(framesSeen);
  }

 private:
  profile::PredictionPlaneHistory history_;
  std::int64_t recorded_ = 0;  // fusion's own count
  std::atomic<std::int64_t> framesFused_{0};
  WakeEvent fused_;
};

}  // namespace pipescan::pipeline
