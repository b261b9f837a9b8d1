#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <vector>

#include "pipeline/frame_queue.h"
#include "pipeline/pool_slots.h"
#include "pipeline/stage_loop.h"
#include "pipescan/pipeline/pipeline.h"
#include "pipescan/pipeline/slot_pool.h"
#include "pipescan/source/frame_source.h"

namespace pipescan::pipeline {

/// The capture stage: reads the source into free frame slots and queues them for stereo, and
/// owns the drop policy (pipeline.drop). Capture never waits for a real-time source's sake:
/// when stereo lags and its queue is full, drop-newest discards the frame just captured;
/// drop-oldest keeps it (at most one held back) and has stereo skip the oldest waiting frame
/// (FrameQueue), so the freshest frames get measured. Each drop is counted at the stage that
/// made it; frame indices show the gaps. A source that is not real-time is waited for instead
/// (nothing dropped). When every slot is in use downstream, a real-time frame is read into a
/// scratch set and dropped, so the device's queue never overflows.
///
/// Thread-safety: run() on the capture thread; setMeasuring(), requestStop() and the readers
/// on any thread.
class CaptureLoop final : public StageLoop {
 public:
  /// Takes slots of `frames` from `freeFrames` (its owner) and queues them on `output`.
  CaptureLoop(source::FrameSource& source, std::vector<FrameSlot>& frames, SlotPool& freeFrames,
              FrameQueue& output, DropPolicy drop, bool startMeasuring, ItemHook hook);

  /// Starts or pauses reading the source.
  void setMeasuring(bool measuring) { measuring_.store(measuring, std::memory_order_release); }
  bool measuring() const { return measuring_.load(std::memory_order_acquire); }
  /// Ends the loop after the frame being read; the frames captured are still queued.
  void requestStop();

  bool sourceEnded() const { return sourceEnded_.load(std::memory_order_acquire); }
  /// Frame sets the source delivered.
  std::uint64_t framesCaptured() const { return framesCaptured_.load(std::memory_order_relaxed); }
  /// The source's health as last polled (every 100 ms).
  source::SourceHealth health() const;

 private:
  void run() override;
  // Queues `slot` for stereo, or drops a frame by the policy when the queue is full.
  void queueOrDrop(std::uint32_t slot);
  // Queues the frame held back by drop-oldest if there is room now.
  void queueHeld();
  void pollHealth(bool force);
  void putBack(std::uint32_t slot);

  source::FrameSource& source_;
  std::vector<FrameSlot>& frames_;
  SlotPool& freeFrames_;
  FrameQueue& output_;
  const DropPolicy drop_;
  FrameSet scratch_;                   // what a real-time source is read into when no slot is free
  std::optional<std::uint32_t> held_;  // drop-oldest: captured, waiting for room in the queue
  std::int64_t lastHealthNs_ = 0;

  std::atomic<bool> measuring_;
  std::atomic<bool> stopRequested_{false};
  std::atomic<bool> sourceEnded_{false};
  std::atomic<std::uint64_t> framesCaptured_{0};
  mutable std::mutex healthMutex_;  // guards health_ (polled off the per-item path)
  source::SourceHealth health_;
};

}  // namespace pipescan::pipeline
