#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "pipescan/wire/ring_codec.h"

namespace pipescan::wire {

/// The most rings one backfill request may ask for (docs/wire.md "Backfill"): a reply of 256
/// rings of 12000 coloured points stays below ~160 MB, and a usual one (3000 points) ~30 MB.
inline constexpr std::uint32_t kMaxBackfillCount = 256;

/// A station's request for rings `firstSequence .. firstSequence + count - 1` of session
/// `sessionId` (message BackfillRequest). Plain value type.
struct RingBackfillRequest {
  std::uint64_t sessionId = 0;
  std::uint64_t firstSequence = 0;
  std::uint32_t count = 0;  ///< 1 .. kMaxBackfillCount.
};

/// The header frame of the daemon's answer (message BackfillResponse); `found` ring frames follow
/// it. Plain value type.
struct RingBackfillReply {
  std::uint64_t sessionId = 0;
  std::uint64_t firstSequence = 0;
  std::uint32_t count = 0;
  std::uint32_t found = 0;
  std::uint32_t missing = 0;
  /// Asking again later may find the missing rings (not on disk yet, index still growing).
  bool retry = false;
  std::string problem;  ///< Empty when nothing is missing.
};

/// Encoders and decoders; the decoders throw WireError for a payload that is not such a
/// message, has no version or another major version, or asks for 0 or more than
/// kMaxBackfillCount rings. Thread-safe.
std::string encodeBackfillRequest(const RingBackfillRequest& request);
RingBackfillRequest decodeBackfillRequest(std::string_view payload);
std::string encodeBackfillReply(const RingBackfillReply& reply);
RingBackfillReply decodeBackfillReply(std::string_view payload);

/// The sequence, publish time and session of a RingScan payload without decoding its points:
/// a scan of the top-level fields only (microseconds for a 3000-point ring), for indexing a
/// recording and routing a backfilled ring. Throws WireError when the bytes are not a
/// well-formed protobuf message or lack a version of this major. Thread-safe.
RingMeta peekRingMeta(std::string_view payload);

}  // namespace pipescan::wire
