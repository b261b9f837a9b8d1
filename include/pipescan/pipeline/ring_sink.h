#pragma once

#include <cstdint>

#include "pipescan/common/frame_set.h"
#include "pipescan/profile/ring_scan.h"

namespace pipescan::pipeline {

/// When a ring was captured and measured, and its place in the stream.
struct RingTiming {
  std::uint64_t sequence = 0;   ///< Rings handed to the sink, from 0 (gaps: none; drops happen
                                ///< before measuring and show as frame index gaps).
  std::int64_t captureNs = 0;   ///< CLOCK_MONOTONIC when capture received the frame set.
  std::int64_t measuredNs = 0;  ///< ... when fusion finished the ring.
};

/// Where measured rings go: the daemon's tether publisher and recorder, or a test's collector.
/// Called on the publish thread only.
class RingSink {
 public:
  virtual ~RingSink() = default;
  /// Every measured ring, in capture order, with the raw frame set it came from when the
  /// pipeline keeps raw frames (PipelineOptions::rawEveryNth; else null). Must not block for
  /// long: the fusion stage waits for free ring slots when this falls behind.
  virtual void publishRing(const profile::RingScan& ring, const RingTiming& timing,
                           const FrameSet* rawFrame) = 0;
  /// About every PipelineOptions::tickInterval, with or without rings (status, marks, flushing).
  virtual void tick() = 0;
  /// Once, after the last ring, before the publish thread ends (flush and close files).
  virtual void finish() = 0;
};

}  // namespace pipescan::pipeline
