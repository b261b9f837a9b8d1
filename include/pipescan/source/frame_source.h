#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "pipescan/common/frame_set.h"
#include "pipescan/geometry/rig.h"

namespace pipescan::source {

/// What FrameSource::next delivered.
enum class SourceStatus {
  Frame,    ///< A frame set was written.
  Timeout,  ///< Nothing within the timeout; call again.
  End,      ///< No frame will ever come (a replay reached its end).
  Fault,    ///< The device failed; health() says why. The source retries on later calls.
};

/// A source's state and counters, for the daemon's status messages. Plain value type.
struct SourceHealth {
  std::string state = "starting";  ///< In words: "streaming", "reconnecting: ...", "ended".
  bool faulted = false;            ///< In a fault now (device lost, being retried).
  std::uint64_t framesDelivered = 0;
  std::uint64_t framesDropped = 0;  ///< Incomplete or unpaired sets dropped inside the source.
  std::uint64_t faults = 0;         ///< Faults seen since start.
  std::uint64_t reconnects = 0;     ///< Successful recoveries after a fault.
};

/// Where the daemon's frame sets come from: the simulator, a recording, or the cameras and the
/// encoder. The hardware boundary of the pipeline: everything behind it is pure measurement.
/// Used by the capture thread only (one thread).
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// What the frames come from, for status and logs ("sim defects_300", "replay RUN", ...).
  virtual std::string description() const = 0;
  /// The rig the frames are taken with.
  virtual const geometry::Rig& rig() const = 0;
  /// Waits at most `timeout` for the next frame set and writes it into `frame`, reusing its
  /// buffers (no heap allocation once they have the rig's sizes). Sets index (increasing; gaps
  /// mean lost frames), timestampNs (CLOCK_MONOTONIC) and encoderCounts at that time.
  virtual SourceStatus next(FrameSet& frame, std::chrono::nanoseconds timeout) = 0;
  /// State and counters now.
  virtual SourceHealth health() const = 0;
  /// A real-time source (cameras, a paced simulator, a replay at recorded speed) does not wait
  /// for the pipeline: what the pipeline cannot take is dropped by the drop policy. A source that
  /// is not real-time (a recording or the simulator at maximum speed) is waited for instead, so
  /// that nothing is lost.
  virtual bool realTime() const { return true; }
};

}  // namespace pipescan::source
