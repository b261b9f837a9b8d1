#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace pipescan::wire {

/// A labelled position along the pipe, set by the operator (MARK command) and published on the
/// "mark" topic (message Mark). Plain value type.
struct PositionMark {
  std::uint64_t sequence = 0;   ///< Mark counter, from 0 per daemon start.
  std::int64_t timeNs = 0;      ///< When the mark was set, CLOCK_MONOTONIC of the robot, ns.
  double distanceMm = 0.0;      ///< Distance along the pipe marked (odometry), mm.
  std::string label;            ///< The operator's label, 1..64 printable characters.
  std::uint64_t sessionId = 0;  ///< Random per daemon start.
};

/// Encodes a mark into a Mark payload. Thread-safe.
std::string encodeMark(const PositionMark& mark);

/// Decodes a Mark payload; any minor version of major kVersionMajor. Throws WireError when the
/// payload is not a protobuf message, has no version or another major version. Thread-safe.
PositionMark decodeMark(std::string_view payload);

}  // namespace pipescan::wire
