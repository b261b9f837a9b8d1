#pragma once

#include <cstdint>

namespace pipescan::pipeline {

/// Counts what a consumer missed from a stream of increasing sequence numbers (frame indices,
/// ring sequences): each number skipped is one lost item; a number at or below the last one
/// means the producer restarted (counted, and the count starts again from it). Plain value type.
class SequenceGaps {
 public:
  /// Records that `sequence` arrived; returns how many were skipped just before it.
  std::uint64_t observe(std::uint64_t sequence);

  std::uint64_t received() const { return received_; }
  std::uint64_t missed() const { return missed_; }
  std::uint64_t restarts() const { return restarts_; }
  bool started() const { return started_; }
  std::uint64_t last() const { return last_; }

 private:
  bool started_ = false;
  std::uint64_t last_ = 0;
  std::uint64_t received_ = 0;
  std::uint64_t missed_ = 0;
  std::uint64_t restarts_ = 0;
};

}  // namespace pipescan::pipeline
