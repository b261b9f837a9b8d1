#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>

namespace pipescan::pipeline {

/// Wakes a thread waiting for work that another thread produces, without locks: the producer
/// bumps a counter and wakes the futex; the consumer reads the counter, checks its queue, and
/// waits on the counter's old value (with a timeout, so it can also do periodic work). No
/// system call when nobody waits; no allocation. Any thread may notify; one thread waits.
class WakeEvent {
 public:
  /// The value to pass to waitFor: read it BEFORE checking for work.
  std::uint32_t generation() const { return generation_.load(std::memory_order_acquire); }
  /// Wakes the waiter (if any).
  void notify();
  /// Blocks until notify() has been called since `generation` was read, or `timeout` passed.
  void waitFor(std::uint32_t generation, std::chrono::nanoseconds timeout) const;

 private:
  std::atomic<std::uint32_t> generation_{0};
};

}  // namespace pipescan::pipeline
