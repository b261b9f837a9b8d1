#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "pipescan/wire/daemon_status.h"

namespace pipescan::wire {

/// What a control request asks the daemon to do (enum ControlCommand.Command; same numbers).
/// A decoded request may carry a number this build does not know (a newer client):
/// validateControlRequest refuses it.
enum class Command : std::uint32_t {
  Unspecified = 0,  ///< Not set: refused.
  Start = 1,        ///< Start (or resume) measuring.
  Stop = 2,         ///< Stop measuring; the daemon keeps running.
  Mark = 3,         ///< Mark the current position with a label.
  Status = 4,       ///< Reply with the current status.
};

/// The command's name as in the .proto ("START"), or "UNKNOWN(<n>)".
std::string commandName(Command command);

/// One request on the REQ/REP control channel (message ControlCommand). Plain value type.
struct ControlRequest {
  Command command = Command::Unspecified;
  std::string label;  ///< MARK only: what markLabelProblem accepts (1..64 printable characters).
};

/// The daemon's answer to every request (message ControlResponse). Plain value type.
struct ControlReply {
  bool ok = false;                     ///< False: refused, see message.
  std::string message;                 ///< What happened, or why the request was refused.
  std::optional<DaemonStatus> status;  ///< For STATUS (and after every command when present).
  double markDistanceMm = 0.0;         ///< MARK: the distance marked, mm.
};

/// Returns why `request` cannot be executed, in words for the operator, or std::nullopt when it
/// is valid: the command is unspecified or unknown; a MARK label is refused by
/// markLabelProblem (longer than kMaxLabelBytes bytes or kMaxLabelLength characters, empty or
/// blank, not UTF-8, a control character); another command carries a label. Thread-safe.
std::optional<std::string> validateControlRequest(const ControlRequest& request);

/// Encodes a request (not validated: a client may send anything). Thread-safe.
std::string encodeControlRequest(const ControlRequest& request);
/// Decodes a request; any minor version of major kVersionMajor; an unknown command number and
/// the label are kept as sent for validateControlRequest to judge, except that a label longer
/// than kMaxLabelBytes is refused here. Throws WireError when the payload is not a protobuf
/// message, has no version or another major version, or the label is that long. Thread-safe.
ControlRequest decodeControlRequest(std::string_view payload);

/// Encodes a reply within docs/wire.md "Limits", so that it always decodes: a message longer
/// than kMaxTextBytes is cut (at a character boundary), its control characters and bytes that
/// are not UTF-8 become U+FFFD; markDistanceMm outside kDistanceRangeMm is sent as 0; the
/// status as encodeStatus sends it. Thread-safe.
std::string encodeControlReply(const ControlReply& reply);
/// Decodes a reply; version rules as decodeControlRequest. Throws WireError when the payload
/// does not decode, or when the message (kMaxTextBytes, no control characters), the mark
/// distance (kDistanceRangeMm) or the status (as decodeStatus) is outside docs/wire.md
/// "Limits", naming the field, the value and the valid range. Thread-safe.
ControlReply decodeControlReply(std::string_view payload);

}  // namespace pipescan::wire
