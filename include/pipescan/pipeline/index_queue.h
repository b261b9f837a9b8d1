#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>

#include <boost/lockfree/spsc_queue.hpp>

#include "pipescan/pipeline/wake_event.h"

namespace pipescan::pipeline {

/// A single-producer/single-consumer queue of pool slot indices between two pipeline threads
/// (Boost.Lockfree's wait-free ring, sized at construction), with a WakeEvent so the consumer
/// can sleep while it is empty. Only indices travel: the frames and rings stay in their pools.
///
/// Thread-safety: push() and close() from one thread (the producer), pop() and waitFor() from
/// one other thread (the consumer); size(), full(), closed() and capacity() from any thread.
class IndexQueue {
 public:
  explicit IndexQueue(std::size_t capacity) : queue_(capacity), capacity_(capacity) {}

  /// Producer: appends `index` and wakes the consumer; false when full (nothing was pushed).
  /// The caller decides what a full queue means: a drop it counts, a retry, or a proven
  /// invariant (a queue sized to its pool cannot fill).
  [[nodiscard]] bool push(std::uint32_t index) {
    if (!queue_.push(index)) return false;
    event_.notify();
    return true;
  }
  /// Consumer: takes the oldest index; false when empty.
  [[nodiscard]] bool pop(std::uint32_t& index) { return queue_.pop(index); }
  /// Items waiting (approximate while the other side works; exact for the consumer's own view).
  std::size_t size() const { return queue_.read_available(); }
  std::size_t capacity() const { return capacity_; }
  bool full() const { return queue_.write_available() == 0; }

  /// Consumer side: the generation to wait on, read before trying pop().
  std::uint32_t generation() const { return event_.generation(); }
  /// Consumer: sleeps until a push() or close() after `generation` was read, or `timeout`;
  /// false when it timed out (WakeEvent::waitFor).
  bool waitFor(std::uint32_t generation, std::chrono::nanoseconds timeout) const {
    return event_.waitFor(generation, timeout);
  }

  /// Producer: no more items will come (the producing stage has ended); wakes the consumer.
  /// Everything pushed before is visible to a consumer that sees closed().
  void close() {
    closed_.store(true, std::memory_order_release);
    event_.notify();
  }
  /// True once close() was called. A consumer that sees it and then finds the queue empty has
  /// had every item.
  bool closed() const { return closed_.load(std::memory_order_acquire); }
  /// Wakes the consumer without an item (a stop request it should look at).
  void wake() { event_.notify(); }

 private:
  boost::lockfree::spsc_queue<std::uint32_t> queue_;
  std::size_t capacity_;
  WakeEvent event_;
  std::atomic<bool> closed_{false};
};

}  // namespace pipescan::pipeline
