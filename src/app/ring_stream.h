#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "pipescan/pipeline/sequence_gaps.h"
#include "pipescan/profile/ring_scan.h"
#include "pipescan/report/scan_output.h"
#include "pipescan/wire/daemon_status.h"
#include "pipescan/wire/ring_codec.h"

namespace pipescan::app {

/// Turns the daemon's message stream (live from the tether, or read back from an MCAP
/// recording) into an OUT directory with the same writer as `pipescan process`: decodes each
/// message by topic, tracks sessions (a new session id = the daemon restarted: its distances
/// are shifted to continue the map where the last session ended) and sequence gaps (rings lost
/// on the way), and writes the position marks to OUT/marks.csv. Bound to one thread.
class RingStream {
 public:
  /// `out`: the OUT directory; `nominalDiameterMm` if known before the first status.
  RingStream(const std::filesystem::path& out, bool overwrite,
             std::optional<double> nominalDiameterMm = std::nullopt);

  /// One message; `topic` "ring", "status" or "mark" (others are ignored). Throws
  /// wire::WireError for a payload that does not decode (the caller counts and skips it).
  void add(std::string_view topic, std::string_view payload);

  /// Writes every file from what has arrived (the run goes on).
  void snapshot(const std::string& source, double wallSeconds);
  /// Ends the run and writes every file.
  void finish(const std::string& source, double wallSeconds);

  std::int64_t rings() const { return rings_; }
  std::int64_t validRings() const { return validRings_; }
  std::uint64_t ringsLost() const { return ringsLost_; }
  std::uint64_t sessions() const { return sessions_; }
  std::uint64_t marks() const { return marks_; }
  /// The last status received (of the current session), if any.
  const std::optional<wire::DaemonStatus>& lastStatus() const { return lastStatus_; }
  /// Frames the daemon dropped (by its drop policy) and messages its tether refused, summed
  /// over the sessions.
  std::uint64_t daemonDrops() const;
  const profile::RingScan& lastRing() const { return ring_; }
  /// True once the daemon said its source ended ("ended"): the map is complete.
  bool ended() const { return ended_; }
  /// The writer (created with the first message); null before.
  const report::ScanOutput* output() const { return output_.get(); }

 private:
  void ensureOutput(std::optional<double> nominalDiameterMm);
  report::RunStats stats(const std::string& source, double wallSeconds) const;
  void startSession(std::uint64_t sessionId);

  std::filesystem::path out_;
  std::optional<double> nominalDiameterMm_;
  std::unique_ptr<report::ScanOutput> output_;
  wire::RingDecoder decoder_;
  profile::RingScan ring_;
  std::ofstream marksFile_;
  std::optional<std::uint64_t> sessionId_;
  pipeline::SequenceGaps ringGaps_;
  double distanceOffsetMm_ = 0.0;  // added to this session's distances
  double lastDistanceMm_ = 0.0;    // the map's last distance (after the offset)
  std::optional<wire::DaemonStatus> lastStatus_;
  std::uint64_t dropsOfEndedSessions_ = 0;
  std::int64_t rings_ = 0;
  std::int64_t validRings_ = 0;
  std::uint64_t ringsLost_ = 0;
  std::uint64_t sessions_ = 0;
  std::uint64_t marks_ = 0;
  double fps_ = 0.0;
  bool ended_ = false;
};

}  // namespace pipescan::app
