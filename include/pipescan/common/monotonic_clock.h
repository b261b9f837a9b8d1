#pragma once

#include <time.h>

#include <cstdint>

namespace pipescan {

/// CLOCK_MONOTONIC now, ns: the clock of frame timestamps, latencies and the wire's times.
inline std::int64_t monotonicNs() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

}  // namespace pipescan
