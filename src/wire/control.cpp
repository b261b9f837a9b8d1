#include "pipescan/wire/control.h"

#include <cstddef>

#include "pipescan/wire/position_mark.h"
#include "pipescan/wire/protocol.h"
#include "pipescan/wire/wire_error.h"
#include "pipescan/wire/wire_limits.h"
#include "wire/envelope.h"
#include "wire/field_checks.h"
#include "wire/pipescan.pb.h"
#include "wire/status_convert.h"

namespace pipescan::wire {
std::string commandName(Command command) {
  switch (command) {
    case Command::Unspecified:
      return "COMMAND_UNSPECIFIED";
    case Command::Start:
      return "START";
    case Command::Stop:
      return "STOP";
    case Command::Mark:
      return "MARK";
    case Command::Status:
      return "STATUS";
  }
  return "UNKNOWN(" + std::to_string(static_cast<std::uint32_t>(command)) + ")";
}

std::optional<std::string> validateControlRequest(const ControlRequest& request) {
  switch (request.command) {
    case Command::Unspecified:
      return std::string("no command given: send START, STOP, MARK or STATUS");
    case Command::Mark:
      return markLabelProblem(request.label);
    case Command::Start:
    case Command::Stop:
    case Command::Status:
      if (!request.label.empty()) {
        return commandName(request.command) + " takes no label (got one of " +
               std::to_string(request.label.size()) + " bytes); only MARK does";
      }
      return std::nullopt;
  }
  return "unknown command " + std::to_string(static_cast<std::uint32_t>(request.command)) +
         ": this daemon knows START, STOP, MARK and STATUS (is the client newer? update "
         "pipescan)";
}

std::string encodeControlRequest(const ControlRequest& request) {
  ControlCommand message;
  detail::stampVersion(*message.mutable_version());
  // Open enum: a value this build has no name for still goes on the wire unchanged.
  message.set_command(static_cast<ControlCommand::Command>(request.command));
  message.set_label(request.label);
  return message.SerializeAsString();
}

ControlRequest decodeControlRequest(std::string_view payload) {
  ControlCommand message;
  detail::parseOrThrow(payload, message, "control request");
  detail::checkVersion(message.has_version(), message.version(), "control request");
  // The label's rules are validateControlRequest's (the daemon answers with its reason); a
  // label no rule could accept is not even carried further.
  if (message.label().size() > kMaxLabelBytes) {
    throw WireError("control request: label has " + std::to_string(message.label().size()) +
                    " bytes, more than the limit of " + std::to_string(kMaxLabelBytes) + " (" +
                    std::to_string(kMaxLabelLength) + " characters; docs/wire.md \"Limits\")");
  }
  ControlRequest request;
  request.command = static_cast<Command>(static_cast<std::uint32_t>(message.command()));
  request.label = message.label();
  return request;
}

std::string encodeControlReply(const ControlReply& reply) {
  ControlResponse message;
  detail::stampVersion(*message.mutable_version());
  message.set_ok(reply.ok);
  // Within docs/wire.md "Limits", so that every reply decodes (the message may quote anything).
  message.set_message(detail::conformingText(reply.message, kMaxTextBytes));
  if (reply.status) detail::toMessage(*reply.status, *message.mutable_status());
  message.set_mark_distance_mm(detail::inRangeOrZero(reply.markDistanceMm, kDistanceRangeMm));
  return message.SerializeAsString();
}

ControlReply decodeControlReply(std::string_view payload) {
  ControlResponse message;
  detail::parseOrThrow(payload, message, "control reply");
  detail::checkVersion(message.has_version(), message.version(), "control reply");
  ControlReply reply;
  reply.ok = message.ok();
  reply.message = message.message();
  if (const auto problem = detail::textProblem("message", reply.message, kMaxTextBytes)) {
    throw WireError("control reply: " + *problem +
                    "; the sender does not follow docs/wire.md \"Limits\"");
  }
  reply.markDistanceMm = message.mark_distance_mm();
  if (const auto problem =
          detail::checkRange("mark_distance_mm", reply.markDistanceMm, kDistanceRangeMm, "mm")) {
    throw WireError("control reply: " + detail::describe(problem) +
                    "; the sender does not follow docs/wire.md \"Limits\"");
  }
  if (message.has_status()) {
    detail::checkVersion(message.status().has_version(), message.status().version(),
                         "control reply's status");
    reply.status = detail::fromMessage(message.status());
    detail::checkStatusLimits(*reply.status, "control reply's status");
  }
  return reply;
}

}  // namespace pipescan::wire
