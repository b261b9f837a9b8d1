#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <boost/lockfree/spsc_queue.hpp>

#include "pipescan/pipeline/wake_event.h"

namespace pipescan::pipeline {

/// The free slots of one pool allocated at start (frame sets, rings, raw frame sets): a free
/// list owned by the one thread that takes slots (the owner), and one SPSC return queue per
/// thread that gives slots back (a returner). A slot travels downstream as an index through
/// IndexQueues and comes back through its returner's queue, without locks or allocation.
///
/// Each return queue holds as many indices as the pool has slots, so give() cannot find it full
/// while every slot is in one place only: a false give() or putBack() is a programming error
/// (a slot given twice or never taken), which callers assert.
///
/// Thread-safety: take(), putBack(), wake() and freeCount() on the owner thread only;
/// give(r, ...) on returner r's thread only (one thread per returner).
class SlotPool {
 public:
  /// Identifies a returner: 0 .. returners - 1, fixed by the wiring.
  using Returner = std::size_t;

  /// `slots` (>= 1) slots numbered 0 .. slots - 1, all free; `returners` (>= 1) threads give
  /// them back. Allocates everything now. Throws std::invalid_argument for a zero count.
  SlotPool(std::size_t slots, std::size_t returners);
  SlotPool(const SlotPool&) = delete;
  SlotPool& operator=(const SlotPool&) = delete;

  /// Owner: a free slot, after taking back what the returners gave. When none is free, waits
  /// up to `wait` for one to come back (0: does not wait). nullopt: none within `wait`.
  [[nodiscard]] std::optional<std::uint32_t> take(
      std::chrono::nanoseconds wait = std::chrono::nanoseconds::zero());
  /// Owner: waits up to `timeout` until a slot is free, without taking it (a stage that looks
  /// at other things, a stop request, between waits). True when one is free.
  bool awaitFree(std::chrono::nanoseconds timeout);
  /// Owner: returns a slot it took and did not hand on (a frame the drop policy discards).
  /// False (nothing changed) when `slot` is out of range or every slot is already free.
  [[nodiscard]] bool putBack(std::uint32_t slot) noexcept;
  /// Returner `returner`: gives back a slot it was handed, and wakes an owner waiting in
  /// take(). False (nothing changed) when `returner` or `slot` is out of range or the return
  /// queue is full, which only a slot given twice can cause.
  [[nodiscard]] bool give(Returner returner, std::uint32_t slot) noexcept;
  /// Owner: ends a wait in take() early (a stop request).
  void wake() noexcept { event_.notify(); }

  /// Slots in the pool.
  std::size_t size() const { return slots_; }
  /// Owner: slots free now, those waiting in the return queues included.
  std::size_t freeCount() const;

 private:
  using ReturnQueue = boost::lockfree::spsc_queue<std::uint32_t>;
  void takeBackReturns();

  std::size_t slots_;
  std::vector<std::uint32_t> free_;                    // the owner's list, capacity slots_
  std::vector<std::unique_ptr<ReturnQueue>> returns_;  // one per returner
  WakeEvent event_;                                    // notified by give()
};

}  // namespace pipescan::pipeline
