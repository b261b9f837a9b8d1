#include "pipescan/pipeline/tether_sink.h"
#include "pipescan/common/monotonic_clock.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <span>

#include "pipescan/wire/protocol.h"
#include "pipescan/wire/schema.h"
#include "pipescan/wire/wire_error.h"

namespace pipescan::pipeline {

namespace {

// MCAP log times are Unix-epoch nanoseconds (docs/wire.md).
std::uint64_t unixNs() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

std::span<const std::uint8_t> bytes(std::string_view text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

}  // namespace

void LatencyHistogram::add(std::int64_t nanoseconds) {
  const double micros = std::max(1.0, static_cast<double>(nanoseconds) / 1000.0);
  const int bucket = std::clamp(static_cast<int>(std::log2(micros) * 8.0), 0, kBuckets - 1);
  ++buckets_[static_cast<std::size_t>(bucket)];
  ++count_;
  maxNs_ = std::max(maxNs_, nanoseconds);
}

std::int64_t LatencyHistogram::quantileNs(double q) const {
  if (count_ == 0) return 0;
  const auto target = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (int bucket = 0; bucket < kBuckets; ++bucket) {
    seen += buckets_[static_cast<std::size_t>(bucket)];
    if (seen >= std::max<std::uint64_t>(target, 1)) {
      const double upperMicros = std::exp2(static_cast<double>(bucket + 1) / 8.0);
      return std::min(maxNs_, static_cast<std::int64_t>(upperMicros * 1000.0));
    }
  }
  return maxNs_;
}

TetherSink::TetherSink(tether::Publisher* publisher, record::Recorder* recorder,
                       const TetherSinkOptions& options)
    : publisher_(publisher), recorder_(recorder), options_(options) {
  if (recorder_) {
    const std::string schema = wire::schemaFileDescriptorSet();
    ringChannel_ = recorder_->registerChannel(wire::kRingTopic, wire::kRingSchemaName,
                                              wire::kMcapSchemaEncoding, bytes(schema),
                                              wire::kMcapMessageEncoding);
    statusChannel_ = recorder_->registerChannel(wire::kStatusTopic, wire::kStatusSchemaName,
                                                wire::kMcapSchemaEncoding, bytes(schema),
                                                wire::kMcapMessageEncoding);
    markChannel_ = recorder_->registerChannel(wire::kMarkTopic, wire::kMarkSchemaName,
                                              wire::kMcapSchemaEncoding, bytes(schema),
                                              wire::kMcapMessageEncoding);
  }
  lastStatusTime_ = std::chrono::steady_clock::now();
}

void TetherSink::publishRing(const profile::RingScan& ring, const RingTiming& timing,
                             const FrameSet* rawFrame) {
  wire::RingMeta meta;
  meta.sequence = ringsPublished_;
  meta.publishTimeNs = monotonicNs();
  meta.sessionId = options_.sessionId;
  const std::string* encoded = nullptr;
  try {
    encoded = &encoder_.encode(ring, meta);
  } catch (const wire::WireError& error) {
    // A ring the wire cannot carry (a broken odometry's distance, say: RingEncoder::encode's
    // preconditions) is counted and dropped, and the publish thread goes on; status says so.
    const std::lock_guard lock(mutex_);
    ++ringsNotEncoded_;
    lastEncodeError_ = error.what();
    return;
  }
  const std::string& payload = *encoded;
  if (publisher_ && tetherUp(meta.publishTimeNs)) publisher_->publish(wire::kRingTopic, payload);
  if (recorder_) {
    recorder_->write(ringChannel_, unixNs(), static_cast<std::uint64_t>(meta.publishTimeNs),
                     bytes(payload));
  }
  if (rawFrame && recorder_) {
    // Raw sets are recorded only: a few MB each would swamp the tether.
    if (framesChannel_ == 0) {
      const std::string schema = wire::schemaFileDescriptorSet();
      framesChannel_ = recorder_->registerChannel(wire::kFramesTopic, wire::kFramesSchemaName,
                                                  wire::kMcapSchemaEncoding, bytes(schema),
                                                  wire::kMcapMessageEncoding);
    }
    recorder_->write(framesChannel_, unixNs(), static_cast<std::uint64_t>(meta.publishTimeNs),
                     bytes(rawEncoder_.encode(*rawFrame, options_.sessionId)));
  }
  lastRingSequence_ = ringsPublished_++;
  const std::lock_guard lock(mutex_);
  latency_.add(meta.publishTimeNs - timing.captureNs);
  distanceMm_ = ring.distanceMm;
  if (ring.valid) {
    diameterMm_ = ring.diameterMm;
    ovalityPct_ = ring.ovalityPct;
  }
}

void TetherSink::tick() {
  if (publisher_) publisher_->pollSubscriptions();
  sendMarks();
  const auto now = std::chrono::steady_clock::now();
  if (now >= nextStatus_) {
    buildAndSendStatus();
    nextStatus_ =
        now + std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / options_.statusHz));
  }
}

void TetherSink::finish() {
  sendMarks();
  // The session's last status says why it ends, so a station knows the map is complete.
  if (pipeline_) setState(pipeline_->snapshot().sourceEnded ? "ended" : "stopping");
  buildAndSendStatus();
  if (recorder_) recorder_->close();
  const std::lock_guard lock(mutex_);
  finished_ = true;
}

double TetherSink::queueMark(const std::string& label) {
  const std::lock_guard lock(mutex_);
  wire::PositionMark mark;
  mark.sequence = markCount_++;
  mark.timeNs = monotonicNs();
  mark.distanceMm = distanceMm_;
  mark.label = label;
  mark.sessionId = options_.sessionId;
  marks_.push_back(mark);
  return mark.distanceMm;
}

void TetherSink::sendMarks() {
  std::deque<wire::PositionMark> marks;
  {
    const std::lock_guard lock(mutex_);
    marks.swap(marks_);
  }
  for (const auto& mark : marks) {
    const std::string payload = wire::encodeMark(mark);
    if (publisher_ && tetherUp(monotonicNs())) publisher_->publish(wire::kMarkTopic, payload);
    if (recorder_) {
      recorder_->write(markChannel_, unixNs(), static_cast<std::uint64_t>(mark.timeNs),
                       bytes(payload));
    }
  }
}

void TetherSink::buildAndSendStatus() {
  wire::DaemonStatus status;
  status.sequence = statusSequence_++;
  status.timeNs = monotonicNs();
  status.uptimeS = static_cast<double>(status.timeNs - options_.startNs) * 1e-9;
  status.sessionId = options_.sessionId;
  status.ringsPublished = ringsPublished_;
  status.lastRingSequence = lastRingSequence_;
  if (publisher_) status.publishDropped = publisher_->dropped();
  const auto now = std::chrono::steady_clock::now();
  const double period =
      std::max(1e-3, std::chrono::duration<double>(now - lastStatusTime_).count());
  lastStatusTime_ = now;
  std::vector<std::string> problems;
  if (pipeline_) {
    status.nominalDiameterMm = pipeline_->rig().nominalDiameterMm.value_or(0.0);
    const PipelineSnapshot snapshot = pipeline_->snapshot();
    status.source = snapshot.sourceDescription;
    status.framesCaptured = snapshot.framesCaptured;
    lastStages_.resize(snapshot.stages.size());
    for (std::size_t i = 0; i < snapshot.stages.size(); ++i) {
      status.stages.push_back(
          toWireStatus(snapshot.stages[i], lastStages_[i], period, status.timeNs));
      lastStages_[i] = snapshot.stages[i];
    }
    if (snapshot.laserPlane) {
      status.laserPlane.known = true;
      status.laserPlane.normal = snapshot.laserPlane->normal;
      status.laserPlane.offsetMm = -snapshot.laserPlane->offset;  // wire: n . x = offset
      status.laserPlane.residualMm = snapshot.laserPlaneResidualMm;
    }
    if (snapshot.source.faulted) problems.push_back("source: " + snapshot.source.state);
  }
  if (recorder_) {
    const record::RecorderState state = recorder_->state();
    status.recorder.enabled = state.enabled;
    status.recorder.logging = state.logging;
    status.recorder.currentFile = state.currentFile.string();
    status.recorder.bytesWritten = state.bytesWritten;
    status.recorder.messagesWritten = state.messagesWritten;
    status.recorder.filesWritten = static_cast<std::uint32_t>(state.filesWritten);
    status.recorder.stoppedReason = state.stoppedReason;
    status.recorder.freeBytes = state.freeBytes.value_or(0);
    if (state.enabled && !state.logging) problems.push_back("recorder: " + state.stoppedReason);
  }
  {
    const std::lock_guard lock(mutex_);
    status.state = state_;
    status.distanceMm = distanceMm_;
    status.diameterMm = diameterMm_;
    status.ovalityPct = ovalityPct_;
    status.marks = markCount_;
    if (!healthProblem_.empty()) problems.insert(problems.begin(), healthProblem_);
    if (ringsNotEncoded_ > 0) {
      problems.push_back(
          "tether: " + std::to_string(ringsNotEncoded_) +
          " rings could not be encoded and were dropped, the last: " + lastEncodeError_);
    }
  }
  status.health = "ok";
  if (!problems.empty()) {
    status.health.clear();
    for (const auto& problem : problems) {
      if (!status.health.empty()) status.health += "; ";
      status.health += problem;
    }
  }
  const std::string payload = wire::encodeStatus(status);
  if (publisher_ && tetherUp(status.timeNs)) publisher_->publish(wire::kStatusTopic, payload);
  if (recorder_) {
    recorder_->write(statusChannel_, unixNs(), static_cast<std::uint64_t>(status.timeNs),
                     bytes(payload));
  }
  const std::lock_guard lock(mutex_);
  latest_ = std::move(status);
}

bool TetherSink::tetherUp(std::int64_t nowNs) const {
  return nowNs < options_.tetherOutageStartNs || nowNs >= options_.tetherOutageEndNs;
}

wire::DaemonStatus TetherSink::latestStatus() const {
  const std::lock_guard lock(mutex_);
  wire::DaemonStatus status = latest_;
  // What changed since it was built (a command the control channel just carried out).
  status.state = state_;
  status.distanceMm = distanceMm_;
  status.marks = markCount_;
  return status;
}

void TetherSink::setState(const std::string& state) {
  const std::lock_guard lock(mutex_);
  state_ = state;
}

void TetherSink::setHealthProblem(const std::string& problem) {
  const std::lock_guard lock(mutex_);
  healthProblem_ = problem;
}

LatencyHistogram TetherSink::latencies() const {
  const std::lock_guard lock(mutex_);
  return latency_;
}

void TetherSink::resetLatencies() {
  const std::lock_guard lock(mutex_);
  latency_ = {};
}

bool TetherSink::finished() const {
  const std::lock_guard lock(mutex_);
  return finished_;
}

std::uint64_t TetherSink::ringsNotEncoded() const {
  const std::lock_guard lock(mutex_);
  return ringsNotEncoded_;
}

}  // namespace pipescan::pipeline
