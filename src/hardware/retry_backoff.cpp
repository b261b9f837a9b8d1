#include "pipescan/hardware/retry_backoff.h"

#include <algorithm>

namespace pipescan::hardware {

RetryBackoff::RetryBackoff(std::int64_t initialNs, std::int64_t maximumNs)
    : initialNs_(std::max<std::int64_t>(1, initialNs)),
      maximumNs_(std::max(initialNs_, maximumNs)),
      nextDelayNs_(initialNs_) {}

std::int64_t RetryBackoff::failed(std::int64_t nowNs) {
  const std::int64_t delay = nextDelayNs_;
  nextAttemptNs_ = nowNs + delay;
  nextDelayNs_ = std::min(maximumNs_, 2 * nextDelayNs_);
  ++failures_;
  return delay;
}

void RetryBackoff::succeeded() {
  nextDelayNs_ = initialNs_;
  nextAttemptNs_ = 0;
  failures_ = 0;
}

}  // namespace pipescan::hardware
