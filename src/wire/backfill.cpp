#include "pipescan/wire/backfill.h"

#include "pipescan/wire/protocol.h"
#include "pipescan/wire/wire_error.h"
#include "wire/envelope.h"
#include "wire/pipescan.pb.h"

namespace pipescan::wire {

namespace {

void checkCount(std::uint32_t count, std::string_view what) {
  if (count == 0 || count > kMaxBackfillCount) {
    throw WireError(std::string(what) + ": count must be 1.." + std::to_string(kMaxBackfillCount) +
                    ", got " + std::to_string(count));
  }
}

// Protobuf's wire encoding, as much of it as a scan of the top-level fields needs
// (https://protobuf.dev/programming-guides/encoding/).
class FieldScanner {
 public:
  explicit FieldScanner(std::string_view bytes) : bytes_(bytes) {}
  bool atEnd() const { return at_ == bytes_.size(); }

  std::uint64_t varint() {
    std::uint64_t value = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (at_ >= bytes_.size()) fail("ends inside a varint");
      const auto byte = static_cast<std::uint8_t>(bytes_[at_++]);
      value |= static_cast<std::uint64_t>(byte & 0x7f) << shift;
      if ((byte & 0x80) == 0) return value;
    }
    fail("holds a varint longer than 10 bytes");
  }
  std::string_view lengthDelimited() {
    const std::uint64_t length = varint();
    if (length > bytes_.size() - at_) fail("holds a field longer than the payload");
    const std::string_view field = bytes_.substr(at_, static_cast<std::size_t>(length));
    at_ += static_cast<std::size_t>(length);
    return field;
  }
  void skip(std::uint32_t wireType) {
    switch (wireType) {
      case 0:
        varint();
        return;
      case 1:
        advance(8);
        return;
      case 2:
        lengthDelimited();
        return;
      case 5:
        advance(4);
        return;
      default:
        fail("holds wire type " + std::to_string(wireType) + ", which no pipescan message uses");
    }
  }

 private:
  void advance(std::size_t count) {
    if (count > bytes_.size() - at_) fail("ends inside a fixed-size field");
    at_ += count;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw WireError("ring scan: payload of " + std::to_string(bytes_.size()) + " bytes " + what +
                    " at byte " + std::to_string(at_) + " (truncated or corrupted)");
  }

  std::string_view bytes_;
  std::size_t at_ = 0;
};

}  // namespace

std::string encodeBackfillRequest(const RingBackfillRequest& request) {
  wire::BackfillRequest message;
  detail::stampVersion(*message.mutable_version());
  message.set_session_id(request.sessionId);
  message.set_first_sequence(request.firstSequence);
  message.set_count(request.count);
  return message.SerializeAsString();
}

RingBackfillRequest decodeBackfillRequest(std::string_view payload) {
  wire::BackfillRequest message;
  detail::parseOrThrow(payload, message, "backfill request");
  detail::checkVersion(message.has_version(), message.version(), "backfill request");
  checkCount(message.count(), "backfill request");
  return {.sessionId = message.session_id(),
          .firstSequence = message.first_sequence(),
          .count = message.count()};
}

std::string encodeBackfillReply(const RingBackfillReply& reply) {
  wire::BackfillResponse message;
  detail::stampVersion(*message.mutable_version());
  message.set_session_id(reply.sessionId);
  message.set_first_sequence(reply.firstSequence);
  message.set_count(reply.count);
  message.set_found(reply.found);
  message.set_missing(reply.missing);
  message.set_retry(reply.retry);
  message.set_problem(reply.problem);
  return message.SerializeAsString();
}

RingBackfillReply decodeBackfillReply(std::string_view payload) {
  wire::BackfillResponse message;
  detail::parseOrThrow(payload, message, "backfill reply");
  detail::checkVersion(message.has_version(), message.version(), "backfill reply");
  checkCount(message.count(), "backfill reply");
  if (static_cast<std::uint64_t>(message.found()) + message.missing() > message.count()) {
    throw WireError("backfill reply: found " + std::to_string(message.found()) + " + missing " +
                    std::to_string(message.missing()) + " exceeds the count " +
                    std::to_string(message.count()));
  }
  return {.sessionId = message.session_id(),
          .firstSequence = message.first_sequence(),
          .count = message.count(),
          .found = message.found(),
          .missing = message.missing(),
          .retry = message.retry(),
          .problem = message.problem()};
}

RingMeta peekRingMeta(std::string_view payload) {
  // Field numbers of message RingScan (pipescan.proto).
  constexpr std::uint32_t kVersionField = 1;
  constexpr std::uint32_t kSequenceField = 2;
  constexpr std::uint32_t kPublishTimeField = 5;
  constexpr std::uint32_t kSessionField = 31;
  FieldScanner scanner(payload);
  RingMeta meta;
  bool hasVersion = false;
  Version version;
  while (!scanner.atEnd()) {
    const std::uint64_t key = scanner.varint();
    const auto field = static_cast<std::uint32_t>(key >> 3);
    const auto wireType = static_cast<std::uint32_t>(key & 7);
    if (field == kVersionField && wireType == 2) {
      const std::string_view bytes = scanner.lengthDelimited();
      if (!version.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
        throw WireError("ring scan: its version field is not a valid Version message");
      }
      hasVersion = true;
    } else if (field == kSequenceField && wireType == 0) {
      meta.sequence = scanner.varint();
    } else if (field == kPublishTimeField && wireType == 0) {
      meta.publishTimeNs = static_cast<std::int64_t>(scanner.varint());
    } else if (field == kSessionField && wireType == 0) {
      meta.sessionId = scanner.varint();
    } else {
      scanner.skip(wireType);
    }
  }
  detail::checkVersion(hasVersion, version, "ring scan");
  return meta;
}

}  // namespace pipescan::wire
