#pragma once

#include <atomic>
#include <cstdint>

namespace pipescan::service {

/// A copy of one stage's heartbeat. Plain value type.
struct StageProgress {
  std::uint64_t processed = 0;      ///< Items the stage has finished since it started.
  std::uint32_t waiting = 0;        ///< Items waiting for it (0 = idle, nothing is expected).
  std::uint64_t dropped = 0;        ///< Items it dropped (by the drop policy) since it started.
  std::int64_t busyNs = 0;          ///< Time spent working on items, total, ns.
  std::int64_t lastProgressNs = 0;  ///< CLOCK_MONOTONIC of its last finished item; 0: none yet.
};

/// The one record of a pipeline stage's progress, written by the stage itself as it works: how
/// many items it has processed and dropped, how long it was busy, when it last finished one, and
/// how many items are waiting for it (its input queue's depth plus the item in hand, or 1 for a
/// source that expects the next frame from a streaming device; 0 while it is idle or blocked on
/// another stage, which is then the one to blame). The supervisor reads it for the watchdog,
/// the status messages take their stage counters from it. Lock-free and allocation-free; each
/// beat is a few relaxed atomic stores, so a stage may beat once per item.
///
/// Thread-safety: written by the one stage thread that owns it (single writer), read
/// concurrently by any thread. Relaxed order suffices: readers only need each value eventually
/// and never use them to find other data. Aligned to a cache line so that stages beating on
/// different cores do not share one (all of one stage's counters share its own line: one
/// writer).
class alignas(64) StageHeartbeat {
 public:
  /// Counts `items` more processed items (usually one, after each item).
  void processed(std::uint64_t items = 1) noexcept { add(processed_, items); }
  /// Counts `items` more dropped items.
  void countDropped(std::uint64_t items = 1) noexcept { add(dropped_, items); }
  /// Publishes how many items wait for the stage now; 0 when it is idle (empty queue, source
  /// not streaming) or blocked waiting for another stage. Call when it changes, e.g. before
  /// blocking and after popping.
  void setWaiting(std::uint32_t items) noexcept {
    waiting_.store(items, std::memory_order_relaxed);
  }
  /// One item done and `stillWaiting` left: processed(1) and setWaiting() together.
  void beat(std::uint32_t stillWaiting) noexcept {
    processed();
    setWaiting(stillWaiting);
  }
  /// One item done at `nowNs` (CLOCK_MONOTONIC) that was begun at `startNs`, `stillWaiting`
  /// left: adds the busy time, marks the progress and beats.
  void finishItem(std::int64_t startNs, std::int64_t nowNs, std::uint32_t stillWaiting) noexcept {
    add(busyNs_, nowNs - startNs);
    lastProgressNs_.store(nowNs, std::memory_order_relaxed);
    beat(stillWaiting);
  }

  /// The latest values (any thread).
  StageProgress read() const noexcept {
    return {processed_.load(std::memory_order_relaxed), waiting_.load(std::memory_order_relaxed),
            dropped_.load(std::memory_order_relaxed), busyNs_.load(std::memory_order_relaxed),
            lastProgressNs_.load(std::memory_order_relaxed)};
  }

 private:
  // Single writer: a load and a store avoid the locked read-modify-write of fetch_add.
  template <typename T>
  static void add(std::atomic<T>& counter, T amount) noexcept {
    counter.store(counter.load(std::memory_order_relaxed) + amount, std::memory_order_relaxed);
  }

  std::atomic<std::uint64_t> processed_{0};
  std::atomic<std::uint32_t> waiting_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::int64_t> busyNs_{0};
  std::atomic<std::int64_t> lastProgressNs_{0};
};

static_assert(std::atomic<std::uint64_t>::is_always_lock_free,
              "StageHeartbeat needs lock-free 64-bit atomics");
static_assert(sizeof(StageHeartbeat) == 64, "one stage's heartbeat fills exactly one cache line");

}  // namespace pipescan::service
