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
  std::string label;  ///< MARK only: 1..kMaxLabelLength printable characters (UTF-8).
};

/// The daemon's answer to every request (message ControlResponse). Plain value type.
struct ControlReply {
  bool ok = false;                     ///< False: refused, see message.
  std::string message;                 ///< What happened, or why the request was refused.
  std::optional<DaemonStatus> status;  ///< For STATUS (and after every command when present).
  double markDistanceMm = 0.0;         ///< MARK: the distance marked, mm.
};

/// Returns why `request` cannot be executed, in words for the operator, or std::nullopt when it
/// is valid: the command is unspecified or unknown; a MARK label is empty, longer than
/// kMaxLabelLength characters, not UTF-8 or contains control characters; another command
/// carries a label. Thread-safe.
std::optional<std::string> validateControlRequest(const ControlRequest& request);

/// Encodes a request (not validated: a client may send anything). Thread-safe.
std::string encodeControlRequest(const ControlRequest& request);
/// Decodes a request; any minor version of major kVersionMajor; an unknown command number is
/// kept (validate next). Throws WireError when the payload is not a protobuf message, has no
/// version or another major version. Thread-safe.
ControlRequest decodeControlRequest(std::string_view payload);

/// Encodes a reply. Thread-safe.
std::string encodeControlReply(const ControlReply& reply);
/// Decodes a reply, same rules as decodeControlRequest. Thread-safe.
ControlReply decodeControlReply(std::string_view payload);

}  // namespace pipescan::wire
