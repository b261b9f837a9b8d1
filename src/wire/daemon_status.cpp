#include "pipescan/wire/daemon_status.h"

#include "wire/envelope.h"
#include "wire/pipescan.pb.h"
#include "wire/status_convert.h"

namespace pipescan::wire {
namespace detail {

void toMessage(const DaemonStatus& status, Status& message) {
  stampVersion(*message.mutable_version());
  message.set_sequence(status.sequence);
  message.set_time_ns(status.timeNs);
  message.set_uptime_s(status.uptimeS);
  message.set_state(status.state);
  message.set_health(status.health);
  message.set_source(status.source);
  message.clear_stages();
  for (const StageStatus& stage : status.stages) {
    StageCounters& counters = *message.add_stages();
    counters.set_name(stage.name);
    counters.set_fps(stage.fps);
    counters.set_queue_depth(stage.queueDepth);
    counters.set_queue_capacity(stage.queueCapacity);
    counters.set_processed(stage.processed);
    counters.set_dropped(stage.dropped);
    counters.set_busy_pct(stage.busyPct);
    counters.set_last_progress_age_s(stage.lastProgressAgeS);
  }
  message.set_frames_captured(status.framesCaptured);
  message.set_rings_published(status.ringsPublished);
  message.set_publish_dropped(status.publishDropped);
  message.set_distance_mm(status.distanceMm);
  message.set_diameter_mm(status.diameterMm);
  message.set_ovality_pct(status.ovalityPct);
  message.set_nominal_diameter_mm(status.nominalDiameterMm);
  LaserPlane& plane = *message.mutable_laser_plane();
  plane.set_known(status.laserPlane.known);
  plane.mutable_normal()->set_x(status.laserPlane.normal.x());
  plane.mutable_normal()->set_y(status.laserPlane.normal.y());
  plane.mutable_normal()->set_z(status.laserPlane.normal.z());
  plane.set_offset_mm(status.laserPlane.offsetMm);
  plane.set_residual_mm(status.laserPlane.residualMm);
  RecorderStatus& recorder = *message.mutable_recorder();
  recorder.set_enabled(status.recorder.enabled);
  recorder.set_logging(status.recorder.logging);
  recorder.set_current_file(status.recorder.currentFile);
  recorder.set_bytes_written(status.recorder.bytesWritten);
  recorder.set_messages_written(status.recorder.messagesWritten);
  recorder.set_files_written(status.recorder.filesWritten);
  recorder.set_stopped_reason(status.recorder.stoppedReason);
  recorder.set_free_bytes(status.recorder.freeBytes);
  message.set_session_id(status.sessionId);
  message.set_last_ring_sequence(status.lastRingSequence);
  message.set_marks(status.marks);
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
  return detail::fromMessage(message);
}

}  // namespace pipescan::wire
