#pragma once

#include <atomic>
#include <cstddef>

#include "pipescan/pipeline/index_queue.h"

namespace pipescan::pipeline {

/// capture -> stereo: frame slot indices, plus the one request drop-oldest needs. A producer
/// cannot take the oldest item out of an SPSC ring, so when the queue is full capture (which
/// owns the drop policy) holds its newest frame back and asks stereo to discard the oldest on
/// its next pop; stereo does, counts the drop and returns the slot.
///
/// Thread-safety: as IndexQueue; requestSkipOldest()/cancelSkipOldest() on the producer's
/// thread, takeSkipRequest() on the consumer's.
class FrameQueue : public IndexQueue {
 public:
  explicit FrameQueue(std::size_t depth) : IndexQueue(depth) {}

  /// Capture: a newer frame is held back for want of room.
  void requestSkipOldest() { skipOldest_.store(true, std::memory_order_release); }
  /// Capture: the held frame got into the queue after all.
  void cancelSkipOldest() { skipOldest_.store(false, std::memory_order_release); }
  /// Stereo, after a pop: true (once per request) when the item just popped is to be dropped.
  bool takeSkipRequest() { return skipOldest_.exchange(false, std::memory_order_acq_rel); }

 private:
  std::atomic<bool> skipOldest_{false};
};

}  // namespace pipescan::pipeline
