#pragma once

#include <atomic>
#include <cstdint>

#include "pipescan/hardware/clock.h"

namespace pipescan::hardware::testing {

/// A clock that only moves when told (or slept on): back-off of seconds in no time.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(std::int64_t startNs = 1'000'000'000) : nowNs_(startNs) {}
  std::int64_t nowNs() const override { return nowNs_.load(); }
  void sleepForNs(std::int64_t durationNs) override {
    if (durationNs > 0) {
      nowNs_ += durationNs;
      slept_ += durationNs;
    }
  }
  void advance(std::int64_t durationNs) { nowNs_ += durationNs; }
  std::int64_t sleptNs() const { return slept_.load(); }

 private:
  std::atomic<std::int64_t> nowNs_;
  std::atomic<std::int64_t> slept_{0};
};

}  // namespace pipescan::hardware::testing
