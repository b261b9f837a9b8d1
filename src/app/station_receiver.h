#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "pipescan/pipeline/tether_sink.h"
#include "pipescan/wire/daemon_status.h"

namespace pipescan::app {

/// What the station's receiver does. Plain value type.
struct ReceiverOptions {
  std::string endpoint;           ///< The daemon's publisher.
  std::string backfillEndpoint;   ///< The daemon's backfill channel; empty: no backfill.
  std::filesystem::path journal;  ///< Created; must not exist.
  /// Messages ZeroMQ may queue for the receiver: the most the live view can fall behind
  /// before the daemon refuses messages (which backfill then recovers).
  int receiveQueue = 300;
  std::chrono::milliseconds linkTimeout{3000};
  /// Test seam (PIPESCAN_FAULT_STATION_SLOW_MS): handling each message takes this long more.
  std::chrono::milliseconds slowdown{0};
};

/// The live picture of the link, the daemon and the newest ring: what the station shows.
/// Plain value type (a snapshot).
struct LiveState {
  bool linkUp = false;
  std::uint64_t linkDrops = 0;
  std::uint64_t sessions = 0;
  std::int64_t ringsLive = 0;        ///< Rings received on the live stream.
  std::int64_t ringsBackfilled = 0;  ///< Rings received by backfill.
  std::uint64_t refused = 0;         ///< Messages that did not decode (skipped).
  std::string lastRefusal;
  std::optional<wire::DaemonStatus> status;  ///< The newest status of the current session.
  bool ended = false;                        ///< The current session's source ended ("ended").
  // The newest live ring.
  bool hasRing = false;
  bool ringValid = false;
  double distanceMm = 0.0;
  double diameterMm = 0.0;
  double ovalityPct = 0.0;
  /// How old the newest message was when it arrived (its daemon stamp against the station's
  /// clock, offset estimated from the freshest messages of the session), s: ~0 while the
  /// station keeps up; a backlog shows here.
  double ageS = 0.0;
  pipeline::LatencyHistogram ringAges;  ///< Of every live ring at arrival.
  // Backfill.
  bool backfillEnabled = false;
  std::uint64_t backfillPending = 0;   ///< Rings missing that backfill may still bring.
  std::uint64_t ringsLostForGood = 0;  ///< Missing rings the daemon could not give.
  std::string backfillProblem;         ///< The last reason something could not be backfilled.
  // Journal.
  std::uint64_t journalMessages = 0;
  std::string journalError;  ///< Non-empty: the journal failed; the station must stop.
};

/// The station's receiving thread: takes every message off the tether as it comes (so the
/// live view is never behind while the station's computer keeps up), checks it decodes,
/// appends it to the journal (JournalWriter) and updates the LiveState; asks the daemon's
/// backfill channel for the rings that did not arrive, live messages first. The map is built
/// elsewhere, from the journal. start() once, stop() once; state() from any thread.
class StationReceiver {
 public:
  /// Connects (ZeroMQ connects lazily) and creates the journal. Throws std::runtime_error
  /// naming the endpoint or the file.
  explicit StationReceiver(ReceiverOptions options);
  ~StationReceiver();
  StationReceiver(const StationReceiver&) = delete;
  StationReceiver& operator=(const StationReceiver&) = delete;

  void start();
  /// Ends the thread and closes the journal properly.
  void stop();
  /// A snapshot. Thread-safe.
  LiveState state() const;

 private:
  struct Parts;
  void run();

  ReceiverOptions options_;
  std::unique_ptr<Parts> parts_;
  mutable std::mutex mutex_;
  LiveState shared_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace pipescan::app
