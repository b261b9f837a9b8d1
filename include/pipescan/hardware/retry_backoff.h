#pragma once

#include <cstdint>

namespace pipescan::hardware {

/// When to try a failed device again: after 1, 2, 4, ... s, capped (the first retry after
/// `initialNs`, each further one twice as late, at most `maximumNs`). Pure value type.
class RetryBackoff {
 public:
  RetryBackoff(std::int64_t initialNs = 1'000'000'000, std::int64_t maximumNs = 30'000'000'000);

  /// A failure at `nowNs`: schedules the next attempt and returns its delay, ns.
  std::int64_t failed(std::int64_t nowNs);
  /// Success: the next failure starts at the initial delay again.
  void succeeded();
  /// Whether the scheduled attempt is due at `nowNs` (true before any failure).
  bool due(std::int64_t nowNs) const { return nowNs >= nextAttemptNs_; }
  std::int64_t nextAttemptNs() const { return nextAttemptNs_; }
  int failures() const { return failures_; }  ///< Consecutive failures.

 private:
  std::int64_t initialNs_;
  std::int64_t maximumNs_;
  std::int64_t nextDelayNs_;
  std::int64_t nextAttemptNs_ = 0;
  int failures_ = 0;
};

}  // namespace pipescan::hardware
