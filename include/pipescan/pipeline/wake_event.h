#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>

namespace pipescan::pipeline {

/// Wakes a thread waiting for work that another thread produces, without locks: the producer
/// bumps a counter and, only when a thread waits, wakes it with FUTEX_WAKE; the consumer reads
/// the counter, checks its queue, and waits on the counter's old value (with a timeout, so it
/// can also do periodic work). A notify() while nobody waits is one atomic increment and one
/// load, no system call; no allocation.
///
/// Thread-safety: any thread may notify(); waitFor() from any thread (the pipeline has one
/// waiter per event), each with the generation it read itself.
class WakeEvent {
 public:
  /// The value to pass to waitFor: read it BEFORE checking for work.
  std::uint32_t generation() const { return generation_.load(std::memory_order_acquire); }

  /// Wakes the waiters (if any). Everything the caller wrote before is visible to a waiter that
  /// sees the new generation (the increment releases it).
  void notify() noexcept {
    // seq_cst on both sides makes a store-buffer (Dekker) pair with waitFor(), which
    // increments waiters_ and then reads generation_: in the single total order either the
    // waiter's increment comes first (this load sees it and wakes the kernel) or this increment
    // does (the waiter's load, or the kernel's compare in FUTEX_WAIT, sees the new generation
    // and does not sleep). With weaker orders both loads could read the old values on ARM and
    // the waiter would sleep through the notify until its timeout.
    generation_.fetch_add(1, std::memory_order_seq_cst);
    if (waiters_.load(std::memory_order_seq_cst) == 0) return;
    wakeKernel();
  }

  /// Blocks until notify() has been called since `generation` was read, or `timeout` passed
  /// (or, rarely, a signal interrupted the wait: callers re-check their condition in a loop).
  /// Returns false when it timed out, true otherwise (notified, or nothing to wait for).
  bool waitFor(std::uint32_t generation, std::chrono::nanoseconds timeout) const;

  /// FUTEX_WAKE system calls made so far: the cost counter of this event (a notify() with no
  /// waiter adds nothing). Any thread.
  std::uint64_t kernelWakes() const { return kernelWakes_.load(std::memory_order_relaxed); }
  /// Threads inside waitFor() now (diagnostics and tests). Any thread.
  std::uint32_t waiters() const { return waiters_.load(std::memory_order_relaxed); }

 private:
  void wakeKernel() noexcept;

  std::atomic<std::uint32_t> generation_{0};  // the futex word
  mutable std::atomic<std::uint32_t> waiters_{0};
  std::atomic<std::uint64_t> kernelWakes_{0};
};

}  // namespace pipescan::pipeline
