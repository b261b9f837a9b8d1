#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace pipescan::wire {

/// The wire format's version (docs/wire.md "Versioning"). Every message carries it; a decoder
/// rejects another major version and accepts any minor version of its own major (it ignores
/// fields it does not know). Compatible additions raise the minor, anything else the major.
inline constexpr std::uint32_t kVersionMajor = 1;
/// 1.1: Status.nominal_diameter_mm; 1.2: RawFrameSet; 1.3: BackfillRequest and BackfillResponse;
/// 1.4: RingScan.reason_runs and wall_share_pct (and encoder_distance_mm, slipping),
/// RawFrameSet.rgb_timestamp_ns.
inline constexpr std::uint32_t kVersionMinor = 4;

/// ZeroMQ PUB topics, the first frame of each multipart [topic][payload] message and the MCAP
/// channel topics. ZeroMQ subscriptions match by prefix, so no topic is a prefix of another
/// (tests/wire checks it): subscribing to "ring" never delivers "status".
inline constexpr std::string_view kRingTopic = "ring";      ///< RingScan, one per measured frame.
inline constexpr std::string_view kStatusTopic = "status";  ///< Status, once per status period.
inline constexpr std::string_view kMarkTopic = "mark";      ///< Mark, one per position mark.
/// RawFrameSet, every Nth frame set: recorded only, never published on the tether.
inline constexpr std::string_view kFramesTopic = "frames";

/// Fully qualified protobuf message names, the MCAP schema names of the channels above.
inline constexpr std::string_view kRingSchemaName = "pipescan.wire.RingScan";
inline constexpr std::string_view kStatusSchemaName = "pipescan.wire.Status";
inline constexpr std::string_view kMarkSchemaName = "pipescan.wire.Mark";
inline constexpr std::string_view kFramesSchemaName = "pipescan.wire.RawFrameSet";
/// MCAP schema encoding (schema data = FileDescriptorSet) and channel message encoding.
inline constexpr std::string_view kMcapSchemaEncoding = "protobuf";
inline constexpr std::string_view kMcapMessageEncoding = "protobuf";

/// The most rays (point slots) a ring scan may have: the scan core's limit (1000..12000).
inline constexpr std::uint32_t kMaxRayCount = 12000;
/// The longest MARK label, in characters (Unicode code points).
inline constexpr std::size_t kMaxLabelLength = 64;

}  // namespace pipescan::wire
