#pragma once

#include <cstdint>
#include <string>

#include "pipescan/hardware/encoder_track.h"

namespace pipescan::hardware {

/// The encoder's state and counters, for the daemon's status. Plain value type.
struct EncoderHealth {
  std::string state = "starting";  ///< In words: "counting", "reconnecting: ...".
  bool faulted = false;
  std::int64_t counts = 0;               ///< Latest decoded count.
  std::uint64_t edges = 0;               ///< Edges decoded.
  std::uint64_t illegalTransitions = 0;  ///< Missed edges / both lines at once (noise).
  std::uint64_t faults = 0;
  std::uint64_t reconnects = 0;
};

/// Where a frame's encoder count comes from (the role interface of the wheel encoder).
/// Implementations are thread-safe: the capture thread asks while a reader thread records.
class EncoderSource {
 public:
  virtual ~EncoderSource() = default;
  /// The count at `timestampNs` (CLOCK_MONOTONIC), interpolated between edges.
  virtual EncoderSample countsAt(std::int64_t timestampNs) const = 0;
  virtual EncoderHealth health() const = 0;
};

}  // namespace pipescan::hardware
