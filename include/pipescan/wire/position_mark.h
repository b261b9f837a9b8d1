#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace pipescan::wire {

/// A labelled position along the pipe, set by the operator (MARK command) and published on the
/// "mark" topic (message Mark). Plain value type.
struct PositionMark {
  std::uint64_t sequence = 0;   ///< Mark counter, from 0 per daemon start.
  std::int64_t timeNs = 0;      ///< When the mark was set, CLOCK_MONOTONIC of the robot, ns.
  double distanceMm = 0.0;      ///< Distance along the pipe marked (odometry), mm.
  std::string label;            ///< The operator's label (markLabelProblem accepts it).
  std::uint64_t sessionId = 0;  ///< Random per daemon start.
};

/// Why `label` cannot be a MARK label, in words for the operator, or std::nullopt: longer than
/// kMaxLabelBytes bytes (checked first, so a huge label costs nothing), empty or blank, not
/// UTF-8, a control character (C0, DEL, C1), more than kMaxLabelLength characters (code
/// points). Thread-safe.
std::optional<std::string> markLabelProblem(std::string_view label);

/// Encodes a mark into a Mark payload. Precondition (a programming error otherwise, thrown as
/// WireError): the mark is within docs/wire.md "Limits" — sequence below kMaxCounter, time_ns
/// >= 0, distance_mm in kDistanceRangeMm, a label markLabelProblem accepts (the daemon takes
/// labels only through validateControlRequest). Thread-safe.
std::string encodeMark(const PositionMark& mark);

/// Decodes a Mark payload; any minor version of major kVersionMajor. Throws WireError when the
/// payload is not a protobuf message, has no version or another major version, or when a field
/// is outside docs/wire.md "Limits" (sequence, time_ns, distance_mm, label as in
/// markLabelProblem), naming the field, the value and the valid range. Thread-safe.
PositionMark decodeMark(std::string_view payload);

}  // namespace pipescan::wire
