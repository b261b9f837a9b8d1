#include "ring_stream.h"

#include <cstdio>
#include <stdexcept>

#include "pipescan/common/finite_number.h"
#include "pipescan/pipeline/stage_table.h"
#include "pipescan/wire/position_mark.h"

namespace pipescan::app {

namespace {

std::uint64_t drops(const wire::DaemonStatus& status) {
  std::uint64_t total = status.publishDropped;
  for (const auto& stage : status.stages) total += stage.dropped;
  return total;
}

report::ScanOutputOptions outputOptions(bool overwrite, std::optional<double> nominal) {
  report::ScanOutputOptions options;
  options.overwrite = overwrite;
  options.nominalDiameterMm = nominal;
  return options;
}

}  // namespace

RingStream::RingStream(const std::filesystem::path& out, bool overwrite,
                       std::optional<double> nominalDiameterMm)
    : out_(out), nominalDiameterMm_(nominalDiameterMm) {
  // Refuse an occupied OUT now, not when the first message arrives.
  report::ScanOutput probe(out, outputOptions(overwrite, nominalDiameterMm));
}

void RingStream::ensureOutput(std::optional<double> nominalDiameterMm) {
  if (output_) return;
  // The daemon's first status says the rig's nominal diameter (for the capacity loss).
  if (nominalDiameterMm && !nominalDiameterMm_) nominalDiameterMm_ = nominalDiameterMm;
  output_ = std::make_unique<report::ScanOutput>(out_, outputOptions(true, nominalDiameterMm_));
  const auto marksPath = out_ / "marks.csv";
  marksFile_.open(marksPath, std::ios::trunc);
  if (!marksFile_) throw std::runtime_error("cannot write " + marksPath.string());
  marksFile_ << "session,sequence,distance_mm,label\n";
  marksFile_.flush();
}

void RingStream::startSession(std::uint64_t sessionId) {
  if (sessionId_ && *sessionId_ == sessionId) return;
  if (sessionId_) {
    // The daemon restarted: its odometry starts at 0 again; continue the map after the last ring.
    distanceOffsetMm_ = lastDistanceMm_;
    if (lastStatus_) dropsOfEndedSessions_ += drops(*lastStatus_);
    lastStatus_.reset();
    ended_ = false;
  }
  sessionId_ = sessionId;
  ringGaps_ = {};
  ++sessions_;
}

void RingStream::add(std::string_view topic, std::string_view payload) {
  if (topic == "ring") {
    ensureOutput(std::nullopt);
    wire::RingMeta meta;
    decoder_.decode(payload, ring_, meta);
    startSession(meta.sessionId);
    // The first ring of a session tells how many of that session's rings never arrived.
    if (!ringGaps_.started()) ringsLost_ += meta.sequence;
    ringsLost_ += ringGaps_.observe(meta.sequence);
    ring_.distanceMm += distanceOffsetMm_;
    lastDistanceMm_ = ring_.distanceMm;
    output_->addRing(ring_);
    ++rings_;
    if (ring_.valid) ++validRings_;
  } else if (topic == "status") {
    wire::DaemonStatus status = wire::decodeStatus(payload);
    ensureOutput(status.nominalDiameterMm > 0.0 ? std::optional(status.nominalDiameterMm)
                                                : std::nullopt);
    startSession(status.sessionId);
    for (const auto& stage : status.stages) {
      if (stage.name == pipeline::stageName(pipeline::StageId::Fusion)) fps_ = stage.fps;
    }
    ended_ = status.state == "ended";
    lastStatus_ = std::move(status);
  } else if (topic == "mark") {
    const wire::PositionMark mark = wire::decodeMark(payload);
    ensureOutput(std::nullopt);
    startSession(mark.sessionId);
    // Labels may hold commas or quotes: quote the field, doubling quotes (RFC 4180).
    std::string label;
    for (const char c : mark.label) {
      if (c == '"') label += '"';
      label += c;
    }
    const std::string distance =
        finiteNumberText(mark.distanceMm + distanceOffsetMm_, 3).value_or("");
    marksFile_ << sessions_ << ',' << mark.sequence << ',' << distance << ",\"" << label << "\"\n";
    marksFile_.flush();
    ++marks_;
  }
}

std::uint64_t RingStream::daemonDrops() const {
  return dropsOfEndedSessions_ + (lastStatus_ ? drops(*lastStatus_) : 0);
}

report::RunStats RingStream::stats(const std::string& source, double wallSeconds) const {
  report::RunStats stats;
  stats.source = source;
  stats.frames = rings_;
  stats.framesDropped = static_cast<std::int64_t>(ringsLost_ + daemonDrops());
  stats.fps = fps_;
  stats.wallTimeS = wallSeconds;
  return stats;
}

void RingStream::snapshot(const std::string& source, double wallSeconds) {
  ensureOutput(std::nullopt);
  output_->writeSnapshot(stats(source, wallSeconds), report::ScanOutput::MapSnapshot::Skip);
}

void RingStream::finish(const std::string& source, double wallSeconds) {
  ensureOutput(std::nullopt);
  output_->finish(stats(source, wallSeconds));
}

}  // namespace pipescan::app
