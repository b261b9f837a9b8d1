#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>

#include "pipescan/pipeline/pipeline.h"
#include "pipescan/record/recorder.h"
#include "pipescan/tether/publisher.h"
#include "pipescan/wire/daemon_status.h"
#include "pipescan/wire/position_mark.h"
#include "pipescan/wire/raw_frame_set.h"
#include "pipescan/wire/ring_codec.h"

namespace pipescan::pipeline {

/// Capture-to-publish latencies in fixed logarithmic buckets (1 us .. ~17 s, 8 per octave):
/// percentiles without storing samples or allocating. Bound to one writer thread; copy it to
/// read elsewhere.
class LatencyHistogram {
 public:
  void add(std::int64_t nanoseconds);
  std::uint64_t count() const { return count_; }
  /// The q-quantile (0..1), upper edge of its bucket (at most 9 % high), ns; 0 when empty.
  std::int64_t quantileNs(double q) const;
  std::int64_t maxNs() const { return maxNs_; }

 private:
  static constexpr int kBuckets = 8 * 25;
  std::array<std::uint64_t, kBuckets> buckets_{};
  std::uint64_t count_ = 0;
  std::int64_t maxNs_ = 0;
};

/// What the daemon's sink is for: the tether and the recorder.
struct TetherSinkOptions {
  double statusHz = 1.0;
  std::uint64_t sessionId = 0;  ///< Random per daemon start (wire: session_id).
  std::int64_t startNs = 0;     ///< CLOCK_MONOTONIC at daemon start (uptime).
  /// Fault injection (tests): nothing goes on the tether while CLOCK_MONOTONIC is in
  /// [tetherOutageStartNs, tetherOutageEndNs), as in a tether outage; the recorder still gets
  /// everything. Both 0: no outage.
  std::int64_t tetherOutageStartNs = 0;
  std::int64_t tetherOutageEndNs = 0;
};

/// The daemon's RingSink (on the publish thread): encodes every ring (wire format), publishes it
/// on the tether without ever waiting (drops counted by the Publisher) and records it; every
/// 1/statusHz it builds the status from the pipeline's counters, publishes and records it;
/// it publishes and records the position marks the control channel queues. Either end may be
/// absent (no tether: bench of the recorder; no recorder: recorder disabled).
class TetherSink final : public RingSink {
 public:
  TetherSink(tether::Publisher* publisher, record::Recorder* recorder,
             const TetherSinkOptions& options);

  /// The pipeline whose counters go into status; set before the pipeline starts.
  void attach(const Pipeline* pipeline) { pipeline_ = pipeline; }

  void publishRing(const profile::RingScan& ring, const RingTiming& timing,
                   const FrameSet* rawFrame) override;
  void tick() override;
  void finish() override;

  /// Any thread: queues a position mark at the current distance; returns that distance.
  double queueMark(const std::string& label);
  /// Any thread: the last status built, with the state, marks and distance as they are now (what
  /// the control channel returns: a reply to STOP says "paused").
  wire::DaemonStatus latestStatus() const;
  /// Any thread: what the daemon is doing ("scanning", "paused", ...); goes into status.
  void setState(const std::string& state);
  /// Any thread: extra health problems from the main thread (watchdog verdict), "" when none.
  void setHealthProblem(const std::string& problem);
  /// Any thread: capture-to-publish latencies so far.
  LatencyHistogram latencies() const;
  /// Any thread: forgets the latencies so far (e.g. after a warm-up: the first frames acquire
  /// the ring with a whole-image search).
  void resetLatencies();
  bool finished() const;
  /// Any thread: rings dropped because the wire could not carry them (RingEncoder::encode
  /// refused them); named in status's health while not 0.
  std::uint64_t ringsNotEncoded() const;

 private:
  void buildAndSendStatus();
  void sendMarks();
  bool tetherUp(std::int64_t nowNs) const;

  tether::Publisher* publisher_;
  record::Recorder* recorder_;
  TetherSinkOptions options_;
  const Pipeline* pipeline_ = nullptr;
  wire::RingEncoder encoder_;
  wire::RawFrameEncoder rawEncoder_;
  std::uint16_t framesChannel_ = 0;
  std::uint16_t ringChannel_ = 0;
  std::uint16_t statusChannel_ = 0;
  std::uint16_t markChannel_ = 0;
  std::uint64_t ringsPublished_ = 0;
  std::uint64_t lastRingSequence_ = 0;
  std::uint64_t statusSequence_ = 0;
  std::chrono::steady_clock::time_point nextStatus_{};
  std::chrono::steady_clock::time_point lastStatusTime_{};
  std::vector<StageSnapshot> lastStages_;  // at the last status, for the rates

  mutable std::mutex mutex_;  // guards what other threads read or write below
  double distanceMm_ = 0.0;
  double diameterMm_ = 0.0;
  double ovalityPct_ = 0.0;
  std::string state_ = "scanning";
  std::string healthProblem_;
  std::deque<wire::PositionMark> marks_;
  std::uint64_t markCount_ = 0;
  std::uint64_t ringsNotEncoded_ = 0;
  std::string lastEncodeError_;
  wire::DaemonStatus latest_;
  LatencyHistogram latency_;
  bool finished_ = false;
};

}  // namespace pipescan::pipeline
