#include "pipescan/wire/position_mark.h"

#include "wire/envelope.h"
#include "wire/pipescan.pb.h"

namespace pipescan::wire {

std::string encodeMark(const PositionMark& mark) {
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
  return mark;
}

}  // namespace pipescan::wire
