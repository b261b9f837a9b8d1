#include "pipescan/wire/control.h"

#include <cstddef>

#include "pipescan/wire/protocol.h"
#include "wire/envelope.h"
#include "wire/pipescan.pb.h"
#include "wire/status_convert.h"

namespace pipescan::wire {
namespace {

// Checks a MARK label: UTF-8, no control characters (C0, DEL, C1), 1..kMaxLabelLength code
// points, not blank. Returns the problem or nullopt.
std::optional<std::string> labelProblem(std::string_view label) {
  const std::string rule = "a MARK label is 1 to " + std::to_string(kMaxLabelLength) +
                           " printable characters, e.g. \"manhole 3\"";
  if (label.find_first_not_of(' ') == std::string_view::npos) {
    return "MARK needs a label: " + rule;
  }
  std::size_t characters = 0;
  for (std::size_t i = 0; i < label.size();) {
    const auto lead = static_cast<unsigned char>(label[i]);
    std::size_t length = 0;
    char32_t codePoint = 0;
    if (lead < 0x80) {
      length = 1;
      codePoint = lead;
    } else if ((lead & 0xE0u) == 0xC0u) {
      length = 2;
      codePoint = lead & 0x1Fu;
    } else if ((lead & 0xF0u) == 0xE0u) {
      length = 3;
      codePoint = lead & 0x0Fu;
    } else if ((lead & 0xF8u) == 0xF0u) {
      length = 4;
      codePoint = lead & 0x07u;
    }
    bool wellFormed = length != 0 && i + length <= label.size();
    for (std::size_t k = 1; wellFormed && k < length; ++k) {
      const auto next = static_cast<unsigned char>(label[i + k]);
      wellFormed = (next & 0xC0u) == 0x80u;
      codePoint = (codePoint << 6) | (next & 0x3Fu);
    }
    // Overlong forms, surrogates and values above U+10FFFF are not UTF-8 either.
    static constexpr char32_t kSmallest[] = {0, 0, 0x80, 0x800, 0x10000};
    wellFormed = wellFormed && codePoint >= kSmallest[length] && codePoint <= 0x10FFFF &&
                 !(codePoint >= 0xD800 && codePoint <= 0xDFFF);
    if (!wellFormed) {
      return "the MARK label is not valid UTF-8 (at byte " + std::to_string(i) + "); " + rule;
    }
    if (codePoint < 0x20 || (codePoint >= 0x7F && codePoint <= 0x9F)) {
      return "the MARK label contains a control character (code " +
             std::to_string(static_cast<std::uint32_t>(codePoint)) + ") at character " +
             std::to_string(characters + 1) + "; " + rule;
    }
    ++characters;
    i += length;
  }
  if (characters > kMaxLabelLength) {
    return "the MARK label has " + std::to_string(characters) + " characters, too long; " + rule;
  }
  return std::nullopt;
}

}  // namespace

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
      return labelProblem(request.label);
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
  ControlRequest request;
  request.command = static_cast<Command>(static_cast<std::uint32_t>(message.command()));
  request.label = message.label();
  return request;
}

std::string encodeControlReply(const ControlReply& reply) {
  ControlResponse message;
  detail::stampVersion(*message.mutable_version());
  message.set_ok(reply.ok);
  message.set_message(reply.message);
  if (reply.status) detail::toMessage(*reply.status, *message.mutable_status());
  message.set_mark_distance_mm(reply.markDistanceMm);
  return message.SerializeAsString();
}

ControlReply decodeControlReply(std::string_view payload) {
  ControlResponse message;
  detail::parseOrThrow(payload, message, "control reply");
  detail::checkVersion(message.has_version(), message.version(), "control reply");
  ControlReply reply;
  reply.ok = message.ok();
  reply.message = message.message();
  if (message.has_status()) {
    detail::checkVersion(message.status().has_version(), message.status().version(),
                         "control reply's status");
    reply.status = detail::fromMessage(message.status());
  }
  reply.markDistanceMm = message.mark_distance_mm();
  return reply;
}

}  // namespace pipescan::wire
