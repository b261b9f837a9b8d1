#pragma once

#include <cstddef>
#include <cstdint>

#include <boost/lockfree/spsc_queue.hpp>

#include "pipescan/pipeline/wake_event.h"

namespace pipescan::pipeline {

/// A single-producer/single-consumer queue of pool slot indices between two pipeline threads
/// (Boost.Lockfree's wait-free ring, sized at construction), with a WakeEvent so the consumer
/// can sleep while it is empty. Only indices travel: the frames and rings stay in their pools.
/// push() from one thread, pop() and waitFor() from one other thread.
class IndexQueue {
 public:
  explicit IndexQueue(std::size_t capacity) : queue_(capacity), capacity_(capacity) {}

  /// False when full (nothing was pushed).
  bool push(std::uint32_t index) {
    if (!queue_.push(index)) return false;
    event_.notify();
    return true;
  }
  bool pop(std::uint32_t& index) { return queue_.pop(index); }
  /// Items waiting (approximate while the other side works; exact for the consumer's own view).
  std::size_t size() const { return queue_.read_available(); }
  std::size_t capacity() const { return capacity_; }
  bool full() const { return queue_.write_available() == 0; }
  /// Consumer side: the generation to wait on, read before trying pop().
  std::uint32_t generation() const { return event_.generation(); }
  void waitFor(std::uint32_t generation, std::chrono::nanoseconds timeout) const {
    event_.waitFor(generation, timeout);
  }
  /// Wakes the consumer without an item (shutdown).
  void wake() { event_.notify(); }

 private:
  boost::lockfree::spsc_queue<std::uint32_t> queue_;
  std::size_t capacity_;
  WakeEvent event_;
};

}  // namespace pipescan::pipeline
