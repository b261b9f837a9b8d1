#include "pipescan/hardware/clock.h"

#include <cerrno>
#include <ctime>

namespace pipescan::hardware {

std::int64_t MonotonicClock::nowNs() const {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

void MonotonicClock::sleepForNs(std::int64_t durationNs) {
  if (durationNs <= 0) return;
  timespec remaining{static_cast<time_t>(durationNs / 1'000'000'000),
                     static_cast<long>(durationNs % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, 0, &remaining, &remaining) == EINTR) {
  }
}

}  // namespace pipescan::hardware
