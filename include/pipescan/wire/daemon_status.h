#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace pipescan::wire {

/// One pipeline stage's counters (message StageCounters). Plain value type.
struct StageStatus {
  std::string name;                 ///< capture, stereo, fusion, publish, ...
  double fps = 0.0;                 ///< Items per second over the last status period.
  std::uint32_t queueDepth = 0;     ///< Items waiting in the stage's input queue now.
  std::uint32_t queueCapacity = 0;  ///< Size of that queue.
  std::uint64_t processed = 0;      ///< Items finished since start.
  std::uint64_t dropped = 0;        ///< Items this stage dropped since start (queue full/policy).
  double busyPct = 0.0;             ///< Share of the period spent working, %.
  double lastProgressAgeS = 0.0;    ///< Seconds since the stage last finished an item.
};

/// The laser plane the daemon measures with (message LaserPlane). Plain value type.
struct LaserPlaneStatus {
  bool known = false;                                 ///< False: not estimated/given yet.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< Unit normal, rig frame.
  double offsetMm = 0.0;    ///< normal . x = offsetMm for x on the plane (rig frame, mm).
  double residualMm = 0.0;  ///< Robust RMS residual of the stereo points about it.
};

/// The recorder's state (message RecorderStatus). Plain value type.
struct RecordingStatus {
  bool enabled = false;            ///< Recording configured.
  bool logging = false;            ///< False: stopped (see stoppedReason), measuring goes on.
  std::string currentFile;         ///< Path on the robot of the file being written.
  std::uint64_t bytesWritten = 0;  ///< All files of this daemon run.
  std::uint64_t messagesWritten = 0;
  std::uint32_t filesWritten = 0;
  std::string stoppedReason;    ///< e.g. "disk space below 500 MB on /var/lib/pipescan".
  std::uint64_t freeBytes = 0;  ///< Free space on the recording's file system.
};

/// The daemon's health, published once per status period (message Status, "status" topic) and
/// carried in every control reply. Plain value type.
struct DaemonStatus {
  std::uint64_t sequence = 0;       ///< Status counter, from 0 per daemon start.
  std::int64_t timeNs = 0;          ///< CLOCK_MONOTONIC of the robot, ns.
  double uptimeS = 0.0;             ///< Seconds since the daemon started.
  std::string state;                ///< "scanning", "stopped", "source-fault", ...
  std::string health;               ///< "ok" or what is wrong, in words.
  std::string source;               ///< What frames come from, e.g. "sim defects_300".
  std::vector<StageStatus> stages;  ///< In pipeline order.
  std::uint64_t framesCaptured = 0;
  std::uint64_t ringsPublished = 0;
  std::uint64_t publishDropped = 0;  ///< Messages ZeroMQ refused (subscriber slow/absent: HWM).
  double distanceMm = 0.0;           ///< Current distance along the pipe (odometry).
  double diameterMm = 0.0;           ///< Of the last valid ring; 0 if none yet.
  double ovalityPct = 0.0;           ///< Of the last valid ring.
  double nominalDiameterMm = 0.0;    ///< The rig's nominal pipe diameter; 0: unknown (wire 1.1).
  LaserPlaneStatus laserPlane;
  RecordingStatus recorder;
  std::uint64_t sessionId = 0;         ///< Random per daemon start (same as the rings').
  std::uint64_t lastRingSequence = 0;  ///< Sequence of the last ring published.
  std::uint64_t marks = 0;             ///< Position marks set so far.
};

/// Encodes a status into a Status payload within docs/wire.md "Limits", so that it always
/// decodes: a figure outside its range (wire_limits.h) is sent as 0, its "none / unknown"
/// (a NaN fps, a diameter of 20 m, a nominal diameter of 0.1 mm); a known laser plane whose
/// normal is not a unit vector, or whose offset or residual is out of range, as unknown; a
/// text longer than its limit is cut at a character boundary, its control characters and bytes
/// that are not UTF-8 become U+FFFD; stages beyond kMaxStages are left out. Counters and times
/// are sent as they are: a negative time_ns or a counter at 2^48 is a programming error.
/// Allocates (1 Hz, not a hot path). Thread-safe.
std::string encodeStatus(const DaemonStatus& status);

/// Decodes a Status payload; any minor version of major kVersionMajor. Throws WireError when
/// the payload is not a protobuf message, has no version or another major version, or when a
/// field is outside docs/wire.md "Limits" (wire_limits.h), naming the field, the value and the
/// valid range: sequences and counters below 2^48 (byte counts 2^56), time_ns >= 0, uptime,
/// rates, busy shares and ages in range, texts within their byte limits and free of control
/// characters, at most kMaxStages stages, distance in kDistanceRangeMm, diameter and nominal
/// diameter 0 or in kDiameterRangeMm, ovality in [0, 100] %, a known laser plane with a unit
/// normal and its offset and residual in range (an unknown one: finite numbers).
/// Thread-safe.
DaemonStatus decodeStatus(std::string_view payload);

}  // namespace pipescan::wire
