#pragma once

#include <cstdint>

#include "pipescan/common/frame_set.h"
#include "pipescan/pipeline/ring_sink.h"
#include "pipescan/profile/ring_scan.h"
#include "pipescan/profile/stereo_frame.h"

namespace pipescan::pipeline {

/// One slot of the frame pool: a frame set and what the stages make of it. Allocated at start;
/// only its index travels between the threads (capture -> stereo -> fusion -> back), and the
/// thread holding the index is the only one touching the slot.
struct FrameSlot {
  FrameSet frame;               ///< Written by capture.
  std::int64_t captureNs = 0;   ///< CLOCK_MONOTONIC when capture received it.
  profile::StereoFrame stereo;  ///< Written by stereo (and its workers), read by fusion.
};

/// One slot of the ring pool (fusion -> publish -> back), owned as FrameSlot is.
struct RingSlot {
  profile::RingScan ring;
  RingTiming timing;
  std::int32_t rawSlot = -1;  ///< Its raw frame set in the raw pool, or -1 (none kept).
};

}  // namespace pipescan::pipeline
