#pragma once

#include <atomic>
#include <cstdint>

namespace pipescan::service {

/// A snapshot of one stage's heartbeat.
struct StageProgress {
  std::uint64_t processed = 0;  ///< Items the stage has finished since it started.
  std::uint32_t waiting = 0;    ///< Items waiting for it (0 = idle, nothing is expected).
};

/// The progress a pipeline stage publishes for the supervisor: how many items it has processed
/// and how many are waiting for it (its input queue's depth, or 1 for a source that expects the
/// next frame from a streaming device). Lock-free and allocation-free; each beat is one or two
/// relaxed atomic stores, so a stage may beat once per item.
///
/// Thread-safety: written by the one stage thread that owns the reference (single writer), read
/// concurrently by the supervising thread. Relaxed order suffices: the supervisor only needs
/// each value eventually and never uses them to find other data. Aligned to a cache line so
/// that stages beating on different cores do not share one.
class alignas(64) StageHeartbeat {
 public:
  /// Counts `items` more processed items (usually one, after each item).
  void processed(std::uint64_t items = 1) noexcept {
    // Single writer: a load and a store avoid the locked read-modify-write of fetch_add.
    processed_.store(processed_.load(std::memory_order_relaxed) + items, std::memory_order_relaxed);
  }
  /// Publishes how many items wait for the stage now; 0 when it is idle (empty queue, source
  /// not streaming). Call when it changes, e.g. before blocking on the queue and after popping.
  void setWaiting(std::uint32_t items) noexcept {
    waiting_.store(items, std::memory_order_relaxed);
  }
  /// One item done and `stillWaiting` left: processed(1) and setWaiting() together.
  void beat(std::uint32_t stillWaiting) noexcept {
    processed();
    setWaiting(stillWaiting);
  }

  /// The latest values, for the supervisor (any thread).
  StageProgress read() const noexcept {
    return {processed_.load(std::memory_order_relaxed), waiting_.load(std::memory_order_relaxed)};
  }

 private:
  std::atomic<std::uint64_t> processed_{0};
  std::atomic<std::uint32_t> waiting_{0};
};

static_assert(std::atomic<std::uint64_t>::is_always_lock_free,
              "StageHeartbeat needs lock-free 64-bit atomics");

}  // namespace pipescan::service
