#include "pipescan/wire/position_mark.h"

#include "pipescan/common/utf8_text.h"
#include "pipescan/wire/wire_error.h"
#include "pipescan/wire/wire_limits.h"
#include "wire/envelope.h"
#include "wire/field_checks.h"
#include "wire/pipescan.pb.h"

namespace pipescan::wire {

namespace {

// Everything docs/wire.md "Limits" says of a mark, in words, or nullopt.
std::optional<std::string> markProblem(const PositionMark& mark) {
  if (auto problem = detail::counterProblem("sequence", mark.sequence, kMaxCounter)) {
    return problem;
  }
  if (mark.timeNs < 0) {
    return "time_ns = " + std::to_string(mark.timeNs) +
           " is negative (the robot's CLOCK_MONOTONIC is not)";
  }
  if (const auto problem =
          detail::checkRange("distance_mm", mark.distanceMm, kDistanceRangeMm, "mm")) {
    return detail::describe(problem);
  }
  if (auto problem = markLabelProblem(mark.label)) return "label: " + *problem;
  return std::nullopt;
}

}  // namespace

std::optional<std::string> markLabelProblem(std::string_view label) {
  const std::string rule = "a MARK label is 1 to " + std::to_string(kMaxLabelLength) +
                           " printable characters, e.g. \"manhole 3\"";
  // Before looking at the characters: a label of 100 000 bytes is refused at once.
  if (label.size() > kMaxLabelBytes) {
    return "the MARK label has " + std::to_string(label.size()) +
           " bytes, more than any label of " + std::to_string(kMaxLabelLength) +
           " characters can have (" + std::to_string(kMaxLabelBytes) + "); " + rule;
  }
  if (label.find_first_not_of(' ') == std::string_view::npos) {
    return "MARK needs a label: " + rule;
  }
  std::size_t characters = 0;
  for (std::size_t i = 0; i < label.size();) {
    const std::size_t at = i;
    const std::optional<char32_t> codePoint = nextCodePoint(label, i);
    if (!codePoint) {
      return "the MARK label is not valid UTF-8 (at byte " + std::to_string(at) + "); " + rule;
    }
    if (isControlCharacter(*codePoint)) {
      return "the MARK label contains a control character (code " +
             std::to_string(static_cast<std::uint32_t>(*codePoint)) + ") at character " +
             std::to_string(characters + 1) + "; " + rule;
    }
    ++characters;
  }
  if (characters > kMaxLabelLength) {
    return "the MARK label has " + std::to_string(characters) + " characters, too long; " + rule;
  }
  return std::nullopt;
}

std::string encodeMark(const PositionMark& mark) {
  if (const auto problem = markProblem(mark)) {
    throw WireError("mark " + std::to_string(mark.sequence) + " cannot be sent: " + *problem +
                    " (docs/wire.md \"Limits\"; validate labels with validateControlRequest)");
  }
  Mark message;
  detail::stampVersion(*message.mutable_version());
  message.set_sequence(mark.sequence);
  message.set_time_ns(mark.timeNs);
  message.set_distance_mm(mark.distanceMm);
  message.set_label(mark.label);
  message.set_session_id(mark.sessionId);
  return message.SerializeAsString();
}

PositionMark decodeMark(std::string_view payload) {
  Mark message;
  detail::parseOrThrow(payload, message, "mark");
  detail::checkVersion(message.has_version(), message.version(), "mark");
  PositionMark mark;
  mark.sequence = message.sequence();
  mark.timeNs = message.time_ns();
  mark.distanceMm = message.distance_mm();
  mark.label = message.label();
  mark.sessionId = message.session_id();
  if (const auto problem = markProblem(mark)) {
    throw WireError("mark (sequence " + std::to_string(mark.sequence) + "): " + *problem +
                    "; the sender does not follow docs/wire.md \"Limits\"");
  }
  return mark;
}

}  // namespace pipescan::wire
