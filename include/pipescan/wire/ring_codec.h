#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "pipescan/profile/ring_scan.h"

namespace pipescan::wire {

class RingScan;  // The generated protobuf message (src/wire/pipescan.proto), kept out of users.

/// What the publisher adds to a ring scan on the wire (docs/wire.md "Sequence and session").
struct RingMeta {
  std::uint64_t sequence = 0;      ///< Publisher's ring counter, from 0 per daemon start; a gap
                                   ///< between two received rings = rings lost on the way.
  std::int64_t publishTimeNs = 0;  ///< When the ring was handed to the tether, CLOCK_MONOTONIC ns.
  std::uint64_t sessionId = 0;     ///< Random per daemon start: a new value = daemon restarted.
};

/// Encodes profile::RingScan into the wire's RingScan payload (the "ring" topic and MCAP
/// channel). Only valid points go on the wire, as parallel arrays; ray_index gives each point's
/// slot. The colour array is left out when no valid point carries colour or RGB bytes.
///
/// What it sends always decodes (docs/wire.md "Limits", wire_limits.h): a valid point with a
/// field outside the limits (a NaN, a position 100 m away) is withheld, its slot without a
/// point (pointsWithheld()); a valid ring whose fitted fields 8-17 are outside their physical
/// ranges (a diameter of 20 m) goes out as invalid (ringsInvalidated()), and an invalid ring's
/// fields 8-17 that are not numbers go out as 0. Within the limits a ring goes out unchanged.
///
/// No heap allocation per call in steady state: the protobuf message and the output buffer are
/// kept and reused, so they grow only while rings get more points than ever before.
/// Thread-compatible: one encoder per publishing thread.
class RingEncoder {
 public:
  RingEncoder();
  ~RingEncoder();
  RingEncoder(const RingEncoder&) = delete;
  RingEncoder& operator=(const RingEncoder&) = delete;

  /// Encodes `ring` with `meta` and returns the payload, a buffer owned by the encoder that
  /// stays valid (and unchanged) until the next encode() or the encoder's destruction.
  /// Preconditions, each a programming or hardware error that throws WireError (decoders would
  /// reject the ring): ring.points.size() <= kMaxRayCount (the scan core's limit); frameIndex
  /// >= 0; distanceMm in kDistanceRangeMm (a broken odometry otherwise); coveragePct in
  /// [0, 100]; meta.sequence below kMaxCounter; meta.publishTimeNs >= 0.
  const std::string& encode(const profile::RingScan& ring, const RingMeta& meta);

  /// Valid points withheld so far because a field was outside the limits.
  std::uint64_t pointsWithheld() const { return pointsWithheld_; }
  /// Valid rings sent as invalid so far because a fitted field was outside the limits.
  std::uint64_t ringsInvalidated() const { return ringsInvalidated_; }

 private:
  std::unique_ptr<RingScan> message_;
  std::string payload_;
  std::uint64_t pointsWithheld_ = 0;
  std::uint64_t ringsInvalidated_ = 0;
};

/// Decodes RingScan payloads into profile::RingScan, reusing its message between calls, so that
/// a subscriber decoding every ring allocates only a few small objects per ring (protobuf
/// reallocates sub-messages when parsing). Thread-compatible: one decoder per thread.
class RingDecoder {
 public:
  RingDecoder();
  ~RingDecoder();
  RingDecoder(const RingDecoder&) = delete;
  RingDecoder& operator=(const RingDecoder&) = delete;

  /// See decodeRing(). `ring` and `meta` are overwritten completely; on WireError their content
  /// is unspecified.
  void decode(std::string_view payload, profile::RingScan& ring, RingMeta& meta);

 private:
  std::unique_ptr<RingScan> message_;
};

/// The exact inverse of RingEncoder::encode for rings within the limits: ring.points is
/// resized to ray_count; listed slots are valid with every field restored bit-exactly, other
/// slots are RingPoint{} (valid false); hasColour comes from the colour's alpha byte (0: none).
/// Any minor version of major kVersionMajor decodes (unknown fields are ignored).
/// Throws WireError naming the problem: not a protobuf message, no version, another major
/// version, ray_count above kMaxRayCount or 0 with points, point arrays of different lengths,
/// ray_index out of range or not strictly increasing, an unknown method byte; or a field
/// outside docs/wire.md "Limits" (wire_limits.h), naming the field, its value and the valid
/// range: sequence at or above 2^48, a negative frame_index or publish_time_ns, distance_mm or
/// coverage_pct out of range (any ring); fields 8-17 out of their physical ranges (a valid
/// ring) or not numbers (an invalid ring); a point's position, clock, radius, deviations,
/// sigma or quality out of range or not a number. capture_time_ns is not checked (a replay
/// carries the recording's times).
/// Thread-safe (uses no shared state; allocates a message per call, see RingDecoder).
void decodeRing(std::string_view payload, profile::RingScan& ring, RingMeta& meta);

}  // namespace pipescan::wire
