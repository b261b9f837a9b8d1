#pragma once

// The ranges the decoders accept (docs/wire.md "Limits"). They come from the physics of the
// robot and the pipes it inspects, not from today's data: a value outside them is not a
// measurement, and a decoder refuses the message with a WireError that names the field, the
// value and the range. Our encoders never send what the decoders refuse (see each encoder).

#include <cstddef>
#include <cstdint>

#include "pipescan/wire/protocol.h"

namespace pipescan::wire {

/// A closed range [min, max] of a double field; NaN is in no range.
struct ValueRange {
  double min;
  double max;
  constexpr bool contains(double value) const { return value >= min && value <= max; }
};

/// Pipes pipescan inspects: 50 to 3000 mm inside diameter.
inline constexpr double kSmallestPipeMm = 50.0;
inline constexpr double kLargestPipeMm = 3000.0;

/// Odometry distance (RingScan, Status, Mark, ControlResponse), mm: within 100 km of the
/// session's start either way, ten times the longest tether. Further is a broken odometry.
inline constexpr ValueRange kDistanceRangeMm{-1e8, 1e8};
/// A fitted diameter (RingScan.diameter_mm, max_diameter_mm; Status.diameter_mm and
/// nominal_diameter_mm when not 0), mm: a fifth of the smallest pipe to twice the largest.
inline constexpr ValueRange kDiameterRangeMm{10.0, 6000.0};
/// RingScan.min_diameter_mm, mm: as kDiameterRangeMm but down to 0 (an extremely oval fit).
inline constexpr ValueRange kMinDiameterRangeMm{0.0, 6000.0};
/// Percentages of a whole: ovality_pct (ASTM F1216, (max - mean) / mean <= 1), coverage_pct.
inline constexpr ValueRange kPercentRange{0.0, 100.0};
/// RingScan.fit_rms_mm and water_depth_mm, mm: at most the largest fitted diameter.
inline constexpr ValueRange kFitRmsRangeMm{0.0, 6000.0};
inline constexpr ValueRange kWaterDepthRangeMm{0.0, 6000.0};
/// RobotPose offsets, mm: the rig is inside the pipe, within half the largest diameter of its
/// axis. Yaw and pitch, deg: what atan2 gives.
inline constexpr ValueRange kPoseOffsetRangeMm{-3000.0, 3000.0};
inline constexpr ValueRange kAngleRangeDeg{-180.0, 180.0};
/// Rig-frame positions (RingScan.center_mm, x_mm/y_mm/z_mm, LaserPlane.offset_mm), mm: within
/// 100 m of the camera, beyond what its stereo pair can triangulate (f B / 0.5 px = 67 m for
/// the 60 mm baseline and f = 560 px) and 30 times the largest pipe.
inline constexpr ValueRange kPositionRangeMm{-1e5, 1e5};
/// Point radius_mm, sigma_mm and LaserPlane.residual_mm (>= 0) and deviations (signed), mm:
/// bounded by the position range.
inline constexpr ValueRange kPointRadiusRangeMm{0.0, 1e5};
inline constexpr ValueRange kDeviationRangeMm{-1e5, 1e5};
/// Point quality: a share.
inline constexpr ValueRange kQualityRange{0.0, 1.0};
/// Point clock_deg: [0, 360) — 360 itself is refused (it is 0).
inline constexpr ValueRange kClockRangeDeg{0.0, 360.0};
/// A unit vector (RingScan.axis of a valid ring, LaserPlane.normal when known) has this length
/// within kUnitLengthTolerance; our fits normalise in double precision.
inline constexpr double kUnitLengthTolerance = 1e-3;

/// Sequences and counters (sequence, last_ring_sequence, frames_captured, rings_published,
/// publish_dropped, marks, stage processed/dropped, messages_written) are below 2^48: nine
/// years at a million a second. Sums of a few such counters cannot overflow 64 bits, and each
/// is exact as a double (JSON).
inline constexpr std::uint64_t kMaxCounter = std::uint64_t{1} << 48;
/// Byte counts (RecorderStatus bytes_written, free_bytes): below 2^56 (64 PiB).
inline constexpr std::uint64_t kMaxByteCount = std::uint64_t{1} << 56;
/// Status rates, s^-1 (StageCounters.fps): a stage handles at most a million items a second.
inline constexpr ValueRange kRateRangePerS{0.0, 1e6};
/// StageCounters.busy_pct: >= 0; above 100 when an item that began in an earlier period ends
/// in this one (a stall), bounded by a stall of about three hours in a one-second period.
inline constexpr ValueRange kBusyRangePct{0.0, 1e6};
/// Status.uptime_s, s: up to 31 years.
inline constexpr ValueRange kUptimeRangeS{0.0, 1e9};
/// StageCounters.last_progress_age_s, s: slightly negative when the stage finished an item
/// after the status took its time (the two clocks reads race), else up to kUptimeRangeS.
inline constexpr ValueRange kProgressAgeRangeS{-1.0, 1e9};
/// Status.stages: at most this many (the pipeline has a handful).
inline constexpr std::size_t kMaxStages = 64;
/// Stage names, bytes.
inline constexpr std::size_t kMaxStageNameBytes = 64;
/// Other texts (Status state, health, source, RecorderStatus current_file and stopped_reason,
/// ControlResponse.message), bytes: room for a file path (PATH_MAX) and a sentence.
inline constexpr std::size_t kMaxTextBytes = 8192;
/// A MARK label: at most kMaxLabelLength (64) characters, so at most 256 bytes of UTF-8.
inline constexpr std::size_t kMaxLabelBytes = 4 * kMaxLabelLength;

/// RingScan.wall_share_pct (since 1.4): each share a percentage; the shares sum to 100 within
/// this (float rounding of up to 12000 slots is far below it).
inline constexpr double kWallShareSumTolerancePct = 0.5;
/// RingScan.reason_runs (since 1.4): (run_length << kReasonRunShift) | reason.
inline constexpr std::uint32_t kReasonRunShift = 4;
/// RawFrameSet.rgb_timestamp_ns (since 1.4), when not 0: within this of timestamp_ns, ns (a
/// colour frame older than that is not the frame set's).
inline constexpr std::int64_t kMaxRgbTimestampOffsetNs = 10'000'000'000;

}  // namespace pipescan::wire
