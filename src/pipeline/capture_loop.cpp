#include "pipeline/capture_loop.h"

#include <chrono>
#include <thread>

#include "pipeline/invariant.h"
#include "pipescan/common/monotonic_clock.h"

namespace pipescan::pipeline {

namespace {

constexpr auto kSourceTimeout = std::chrono::milliseconds(50);
constexpr auto kHealthPeriodNs = std::int64_t{100'000'000};
// How often a non-real-time source's frame retries a full queue: stereo keeps consuming until
// capture closes the queue, so the retries end (also on stop).
constexpr auto kFullQueueRetry = std::chrono::microseconds(200);
// A slot capture took and holds goes back to its own free list: room for every slot.
constexpr const char* kOwnSlot = "capture took this slot from the pool it gives it back to";

}  // namespace

CaptureLoop::CaptureLoop(source::FrameSource& source, std::vector<FrameSlot>& frames,
                         SlotPool& freeFrames, FrameQueue& output, DropPolicy drop,
                         bool startMeasuring, ItemHook hook)
    : StageLoop(StageId::Capture, hook),
      source_(source),
      frames_(frames),
      freeFrames_(freeFrames),
      output_(output),
      drop_(drop),
      measuring_(startMeasuring) {}

void CaptureLoop::requestStop() {
  stopRequested_.store(true, std::memory_order_release);
  freeFrames_.wake();  // a capture waiting for a free slot looks again
}

source::SourceHealth CaptureLoop::health() const {
  const std::lock_guard lock(healthMutex_);
  return health_;
}

void CaptureLoop::pollHealth(bool force) {
  const std::int64_t now = monotonicNs();
  if (!force && now - lastHealthNs_ < kHealthPeriodNs) return;
  lastHealthNs_ = now;
  source::SourceHealth health = source_.health();
  const std::lock_guard lock(healthMutex_);
  health_ = std::move(health);
}

void CaptureLoop::putBack(std::uint32_t slot) {
  PIPESCAN_INVARIANT(freeFrames_.putBack(slot), kOwnSlot);
}

void CaptureLoop::run() {
  const bool realTime = source_.realTime();
  while (!stopRequested_.load(std::memory_order_acquire)) {
    pollHealth(false);
    queueHeld();
    if (!measuring()) {
      heartbeat_.setWaiting(0);  // paused: no frame is expected
      std::this_thread::sleep_for(kStageIdleWait);
      continue;
    }
    heartbeat_.setWaiting(1);  // measuring: the next frame is expected
    const std::optional<std::uint32_t> slot = freeFrames_.take();
    if (!slot && !realTime) {
      // Nothing is lost waiting for a recording: wait for the pipeline to free a slot (blocked
      // on the stages downstream, which are the ones to blame if it lasts).
      heartbeat_.setWaiting(0);
      freeFrames_.awaitFree(kStageIdleWait);
      continue;
    }
    FrameSet& target = slot ? frames_[*slot].frame : scratch_;
    const source::SourceStatus status = source_.next(target, kSourceTimeout);
    if (status != source::SourceStatus::Frame) {
      if (slot) putBack(*slot);
      if (status == source::SourceStatus::End) {
        sourceEnded_.store(true, std::memory_order_release);
        break;
      }
      continue;
    }
    const std::int64_t startNs = monotonicNs();
    framesCaptured_.fetch_add(1, std::memory_order_relaxed);
    runItemHook();
    if (!slot) {
      // Every slot is in use downstream: this frame cannot be kept.
      heartbeat_.countDropped();
    } else {
      frames_[*slot].captureNs = startNs;
      if (realTime) {
        queueOrDrop(*slot);
      } else if (!output_.push(*slot)) {
        heartbeat_.setWaiting(0);  // blocked on stereo, which is the one to blame if it lasts
        while (!output_.push(*slot)) std::this_thread::sleep_for(kFullQueueRetry);
      }
    }
    endItem(startNs, 1);
  }
  // Frames held back or waiting are still measured (stop drains the pipeline).
  if (held_) {
    output_.cancelSkipOldest();
    while (!output_.push(*held_)) std::this_thread::sleep_for(kFullQueueRetry);
    held_.reset();
  }
  pollHealth(true);
  output_.close();
}

void CaptureLoop::queueHeld() {
  if (held_ && output_.push(*held_)) {
    held_.reset();
    output_.cancelSkipOldest();
  }
}

void CaptureLoop::queueOrDrop(std::uint32_t slot) {
  // Stereo may have made room while the source was read: the held frame goes first.
  queueHeld();
  if (held_) {
    // Still no room: the held frame is now the oldest not queued.
    putBack(*held_);
    heartbeat_.countDropped();
    held_ = slot;
  } else if (!output_.push(slot)) {
    if (drop_ == DropPolicy::DropOldest) {
      held_ = slot;
      output_.requestSkipOldest();
    } else {
      putBack(slot);
      heartbeat_.countDropped();
    }
  }
}

}  // namespace pipescan::pipeline
