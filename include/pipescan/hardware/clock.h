#pragma once

#include <cstdint>

namespace pipescan::hardware {

/// Time for retry back-off and debouncing: CLOCK_MONOTONIC in production, a manual clock in
/// tests so that back-off of seconds runs in no time. Implementations are thread-safe.
class Clock {
 public:
  virtual ~Clock() = default;
  /// Now, ns on CLOCK_MONOTONIC (the kernel's frame and GPIO event clock).
  virtual std::int64_t nowNs() const = 0;
  /// Sleeps `durationNs` (a manual clock advances instead).
  virtual void sleepForNs(std::int64_t durationNs) = 0;
};

/// CLOCK_MONOTONIC and nanosleep. Stateless; thread-safe.
class MonotonicClock final : public Clock {
 public:
  std::int64_t nowNs() const override;
  void sleepForNs(std::int64_t durationNs) override;
};

}  // namespace pipescan::hardware
