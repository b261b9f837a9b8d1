#include "pipescan/wire/daemon_status.h"

#include <cmath>

#include "pipescan/wire/wire_error.h"
#include "pipescan/wire/wire_limits.h"
#include "wire/envelope.h"
#include "wire/field_checks.h"
#include "wire/pipescan.pb.h"
#include "wire/status_convert.h"

namespace pipescan::wire {
namespace detail {

namespace {

// 0 (none yet / unknown) or a fitted diameter.
bool diameterOrNone(double value) {
  return value == 0.0 || kDiameterRangeMm.contains(value);
}

bool isUnit(const Eigen::Vector3d& vector) {
  return vector.allFinite() && std::abs(vector.norm() - 1.0) <= kUnitLengthTolerance;
}

[[noreturn]] void fail(std::string_view what, const DaemonStatus& status,
                       const std::string& problem) {
  throw WireError(std::string(what) + " (sequence " + std::to_string(status.sequence) +
                  "): " + problem + "; the sender does not follow docs/wire.md \"Limits\"");
}

void check(std::string_view what, const DaemonStatus& status, const detail::OutOfRange& problem,
           std::string_view prefix = {}) {
  if (problem) fail(what, status, detail::describe(problem, prefix));
}

void check(std::string_view what, const DaemonStatus& status,
           const std::optional<std::string>& problem) {
  if (problem) fail(what, status, *problem);
}

}  // namespace

void toMessage(const DaemonStatus& status, Status& message) {
  // Within docs/wire.md "Limits", so that every status decodes: a figure outside its range is
  // sent as 0 (none / unknown), a text cut to its limit with control characters replaced, a
  // laser plane that is not one as unknown. Counters are sent as they are (2^48 is years away).
  using detail::conformingText;
  using detail::inRangeOrZero;
  stampVersion(*message.mutable_version());
  message.set_sequence(status.sequence);
  message.set_time_ns(status.timeNs);
  message.set_uptime_s(inRangeOrZero(status.uptimeS, kUptimeRangeS));
  message.set_state(conformingText(status.state, kMaxTextBytes));
  message.set_health(conformingText(status.health, kMaxTextBytes));
  message.set_source(conformingText(status.source, kMaxTextBytes));
  message.clear_stages();
  for (const StageStatus& stage : status.stages) {
    if (static_cast<std::size_t>(message.stages_size()) == kMaxStages) break;
    StageCounters& counters = *message.add_stages();
    counters.set_name(conformingText(stage.name, kMaxStageNameBytes));
    counters.set_fps(inRangeOrZero(stage.fps, kRateRangePerS));
    counters.set_queue_depth(stage.queueDepth);
    counters.set_queue_capacity(stage.queueCapacity);
    counters.set_processed(stage.processed);
    counters.set_dropped(stage.dropped);
    counters.set_busy_pct(inRangeOrZero(stage.busyPct, kBusyRangePct));
    counters.set_last_progress_age_s(inRangeOrZero(stage.lastProgressAgeS, kProgressAgeRangeS));
  }
  message.set_frames_captured(status.framesCaptured);
  message.set_rings_published(status.ringsPublished);
  message.set_publish_dropped(status.publishDropped);
  message.set_distance_mm(inRangeOrZero(status.distanceMm, kDistanceRangeMm));
  const bool diameterKnown = diameterOrNone(status.diameterMm);
  message.set_diameter_mm(diameterKnown ? status.diameterMm : 0.0);
  message.set_ovality_pct(diameterKnown ? inRangeOrZero(status.ovalityPct, kPercentRange) : 0.0);
  message.set_nominal_diameter_mm(
      diameterOrNone(status.nominalDiameterMm) ? status.nominalDiameterMm : 0.0);
  const LaserPlaneStatus& laser = status.laserPlane;
  const bool planeKnown = laser.known && isUnit(laser.normal) &&
                          kPositionRangeMm.contains(laser.offsetMm) &&
                          kPointRadiusRangeMm.contains(laser.residualMm);
  LaserPlane& plane = *message.mutable_laser_plane();
  plane.set_known(planeKnown);
  const Eigen::Vector3d normal =
      planeKnown || laser.normal.allFinite() ? laser.normal : Eigen::Vector3d::UnitZ();
  plane.mutable_normal()->set_x(normal.x());
  plane.mutable_normal()->set_y(normal.y());
  plane.mutable_normal()->set_z(normal.z());
  plane.set_offset_mm(planeKnown ? laser.offsetMm : inRangeOrZero(laser.offsetMm, kFiniteRange));
  plane.set_residual_mm(planeKnown ? laser.residualMm
                                   : inRangeOrZero(laser.residualMm, kFiniteRange));
  RecorderStatus& recorder = *message.mutable_recorder();
  recorder.set_enabled(status.recorder.enabled);
  recorder.set_logging(status.recorder.logging);
  recorder.set_current_file(conformingText(status.recorder.currentFile, kMaxTextBytes));
  recorder.set_bytes_written(status.recorder.bytesWritten);
  recorder.set_messages_written(status.recorder.messagesWritten);
  recorder.set_files_written(status.recorder.filesWritten);
  recorder.set_stopped_reason(conformingText(status.recorder.stoppedReason, kMaxTextBytes));
  recorder.set_free_bytes(status.recorder.freeBytes);
  message.set_session_id(status.sessionId);
  message.set_last_ring_sequence(status.lastRingSequence);
  message.set_marks(status.marks);
}

void checkStatusLimits(const DaemonStatus& status, std::string_view what) {
  using detail::checkRange;
  using detail::counterProblem;
  using detail::textProblem;
  check(what, status, counterProblem("sequence", status.sequence, kMaxCounter));
  if (status.timeNs < 0) {
    fail(what, status,
         "time_ns = " + std::to_string(status.timeNs) +
             " is negative (the robot's CLOCK_MONOTONIC is not)");
  }
  check(what, status, checkRange("uptime_s", status.uptimeS, kUptimeRangeS, "s"));
  check(what, status, textProblem("state", status.state, kMaxTextBytes));
  check(what, status, textProblem("health", status.health, kMaxTextBytes));
  check(what, status, textProblem("source", status.source, kMaxTextBytes));
  if (status.stages.size() > kMaxStages) {
    fail(what, status,
         "stages has " + std::to_string(status.stages.size()) +
             " entries, more than the limit of " + std::to_string(kMaxStages));
  }
  for (std::size_t i = 0; i < status.stages.size(); ++i) {
    const StageStatus& stage = status.stages[i];
    const std::string prefix = "stages[" + std::to_string(i) + "].";
    check(what, status, textProblem(prefix + "name", stage.name, kMaxStageNameBytes));
    check(what, status, checkRange("fps", stage.fps, kRateRangePerS, "per s"), prefix);
    check(what, status, counterProblem(prefix + "processed", stage.processed, kMaxCounter));
    check(what, status, counterProblem(prefix + "dropped", stage.dropped, kMaxCounter));
    check(what, status, checkRange("busy_pct", stage.busyPct, kBusyRangePct, "%"), prefix);
    check(what, status,
          checkRange("last_progress_age_s", stage.lastProgressAgeS, kProgressAgeRangeS, "s"),
          prefix);
  }
  check(what, status, counterProblem("frames_captured", status.framesCaptured, kMaxCounter));
  check(what, status, counterProblem("rings_published", status.ringsPublished, kMaxCounter));
  check(what, status, counterProblem("publish_dropped", status.publishDropped, kMaxCounter));
  check(what, status, checkRange("distance_mm", status.distanceMm, kDistanceRangeMm, "mm"));
  if (!diameterOrNone(status.diameterMm)) {
    fail(what, status,
         detail::describe({"diameter_mm", status.diameterMm, kDiameterRangeMm, "mm", false}) +
             " and is not 0 (none yet)");
  }
  check(what, status, checkRange("ovality_pct", status.ovalityPct, kPercentRange, "%"));
  if (!diameterOrNone(status.nominalDiameterMm)) {
    fail(what, status,
         detail::describe(
             {"nominal_diameter_mm", status.nominalDiameterMm, kDiameterRangeMm, "mm", false}) +
             " and is not 0 (unknown)");
  }
  const LaserPlaneStatus& plane = status.laserPlane;
  if (plane.known) {
    if (!isUnit(plane.normal)) {
      fail(what, status,
           "laser_plane.normal has length " + numberForMessage(plane.normal.norm()) +
               ", not 1 (within " + numberForMessage(kUnitLengthTolerance) + ")");
    }
    check(what, status, checkRange("offset_mm", plane.offsetMm, kPositionRangeMm, "mm"),
          "laser_plane.");
    check(what, status, checkRange("residual_mm", plane.residualMm, kPointRadiusRangeMm, "mm"),
          "laser_plane.");
  } else {
    // Not known: the rest means nothing, but is still a number.
    for (int k = 0; k < 3; ++k) {
      check(what, status, checkRange("normal", plane.normal[k], detail::kFiniteRange),
            "laser_plane.");
    }
    check(what, status, checkRange("offset_mm", plane.offsetMm, detail::kFiniteRange),
          "laser_plane.");
    check(what, status, checkRange("residual_mm", plane.residualMm, detail::kFiniteRange),
          "laser_plane.");
  }
  const RecordingStatus& recorder = status.recorder;
  check(what, status, textProblem("recorder.current_file", recorder.currentFile, kMaxTextBytes));
  check(what, status,
        counterProblem("recorder.bytes_written", recorder.bytesWritten, kMaxByteCount));
  check(what, status,
        counterProblem("recorder.messages_written", recorder.messagesWritten, kMaxCounter));
  check(what, status,
        textProblem("recorder.stopped_reason", recorder.stoppedReason, kMaxTextBytes));
  check(what, status, counterProblem("recorder.free_bytes", recorder.freeBytes, kMaxByteCount));
  check(what, status, counterProblem("last_ring_sequence", status.lastRingSequence, kMaxCounter));
  check(what, status, counterProblem("marks", status.marks, kMaxCounter));
}

DaemonStatus fromMessage(const Status& message) {
  DaemonStatus status;
  status.sequence = message.sequence();
  status.timeNs = message.time_ns();
  status.uptimeS = message.uptime_s();
  status.state = message.state();
  status.health = message.health();
  status.source = message.source();
  status.stages.reserve(static_cast<std::size_t>(message.stages_size()));
  for (const StageCounters& counters : message.stages()) {
    StageStatus& stage = status.stages.emplace_back();
    stage.name = counters.name();
    stage.fps = counters.fps();
    stage.queueDepth = counters.queue_depth();
    stage.queueCapacity = counters.queue_capacity();
    stage.processed = counters.processed();
    stage.dropped = counters.dropped();
    stage.busyPct = counters.busy_pct();
    stage.lastProgressAgeS = counters.last_progress_age_s();
  }
  status.framesCaptured = message.frames_captured();
  status.ringsPublished = message.rings_published();
  status.publishDropped = message.publish_dropped();
  status.distanceMm = message.distance_mm();
  status.diameterMm = message.diameter_mm();
  status.ovalityPct = message.ovality_pct();
  status.nominalDiameterMm = message.nominal_diameter_mm();
  const LaserPlane& plane = message.laser_plane();
  status.laserPlane.known = plane.known();
  // An absent normal decodes as zeros; keep it as sent (known tells whether it means anything).
  status.laserPlane.normal = {plane.normal().x(), plane.normal().y(), plane.normal().z()};
  status.laserPlane.offsetMm = plane.offset_mm();
  status.laserPlane.residualMm = plane.residual_mm();
  const RecorderStatus& recorder = message.recorder();
  status.recorder.enabled = recorder.enabled();
  status.recorder.logging = recorder.logging();
  status.recorder.currentFile = recorder.current_file();
  status.recorder.bytesWritten = recorder.bytes_written();
  status.recorder.messagesWritten = recorder.messages_written();
  status.recorder.filesWritten = recorder.files_written();
  status.recorder.stoppedReason = recorder.stopped_reason();
  status.recorder.freeBytes = recorder.free_bytes();
  status.sessionId = message.session_id();
  status.lastRingSequence = message.last_ring_sequence();
  status.marks = message.marks();
  return status;
}

}  // namespace detail

std::string encodeStatus(const DaemonStatus& status) {
  Status message;
  detail::toMessage(status, message);
  return message.SerializeAsString();
}

DaemonStatus decodeStatus(std::string_view payload) {
  Status message;
  detail::parseOrThrow(payload, message, "status");
  detail::checkVersion(message.has_version(), message.version(), "status");
  DaemonStatus status = detail::fromMessage(message);
  detail::checkStatusLimits(status, "status");
  return status;
}

}  // namespace pipescan::wire
