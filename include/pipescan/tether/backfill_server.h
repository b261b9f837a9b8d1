#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

namespace pipescan::tether {

/// What the backfill server does (tether.backfill_endpoint, recorder.directory). Plain value
/// type.
struct BackfillServerOptions {
  /// ROUTER socket to bind, e.g. "tcp://*:5562" or "ipc:///run/pipescan/backfill".
  std::string endpoint;
  /// The recorder's directory: rings are served from the MCAP files in it.
  std::filesystem::path recordingDirectory;
  /// Files last changed before this are not indexed (earlier runs). Default: all.
  std::filesystem::file_time_type since = std::filesystem::file_time_type::min();
  /// The most ring bytes in one reply; rings past it are reported missing with retry.
  std::size_t maxReplyBytes = 32u << 20;
};

/// Counters of the backfill server; a snapshot.
struct BackfillCounters {
  std::uint64_t requests = 0;  ///< Requests answered.
  std::uint64_t refused = 0;   ///< Requests that did not decode (answered with the reason).
  std::uint64_t ringsServed = 0;
  std::uint64_t ringsMissing = 0;  ///< Asked for, not (yet) in the recording.
};

/// The daemon's answer to a station's "rings I did not get" (docs/wire.md "Backfill"): a ZeroMQ
/// ROUTER socket on its own thread, serving the rings from the recorder's files, which it
/// indexes as they grow. It never touches the real-time pipeline: a slow disk or a large
/// request delays backfill, never the live stream. Thread-safe: the public calls may come from
/// any thread; the socket and the index live on the server's thread.
class BackfillServer {
 public:
  /// Binds the socket and starts the thread. Throws std::runtime_error naming the endpoint when
  /// it cannot be bound.
  explicit BackfillServer(BackfillServerOptions options);
  /// Stops the thread (within ~50 ms).
  ~BackfillServer();
  BackfillServer(const BackfillServer&) = delete;
  BackfillServer& operator=(const BackfillServer&) = delete;

  /// The endpoint actually bound.
  const std::string& boundEndpoint() const { return boundEndpoint_; }
  BackfillCounters counters() const;
  /// When the last request came (steady clock), or the epoch when none did: the daemon waits
  /// for a station still catching up before it exits at the end of a finite source.
  std::chrono::steady_clock::time_point lastRequest() const;

 private:
  struct State;
  void run();

  BackfillServerOptions options_;
  std::unique_ptr<State> state_;
  std::string boundEndpoint_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> requests_{0};
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<std::uint64_t> ringsServed_{0};
  std::atomic<std::uint64_t> ringsMissing_{0};
  std::atomic<std::int64_t> lastRequestNs_{0};
  std::thread thread_;
};

}  // namespace pipescan::tether
