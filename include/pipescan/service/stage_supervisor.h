#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pipescan/service/stage_heartbeat.h"

namespace pipescan::service {

/// One stage found stalled by StageSupervisor::check.
struct StageStall {
  std::string stage;                       ///< The name it was registered with.
  std::chrono::nanoseconds stalledFor{0};  ///< Since its count last changed (or work appeared).
  std::uint32_t waiting = 0;               ///< Items waiting for it at the check.
  std::uint64_t processed = 0;             ///< Its count, unchanged for stalledFor.
  /// For logs and STATUS=, e.g. "stage 'fusion' made no progress for 2.4 s with 3 items
  /// waiting".
  std::string message;
};

/// The verdict of one check: healthy when no stage is stalled.
struct SupervisorVerdict {
  std::vector<StageStall> stalled;  ///< In registration order; empty when healthy.
  bool healthy() const { return stalled.empty(); }
  /// The stalls' messages joined by "; " (empty when healthy).
  std::string describe() const;
};

/// Decides whether the pipeline is alive, for the watchdog: the daemon sends WATCHDOG=1 only
/// while check() is healthy, so a hung stage makes systemd restart the service.
///
/// A stage is stalled when it has work waiting and its processed count has not changed for
/// stallTimeout. An idle stage (nothing waiting) is healthy however long it idles: a paused
/// scan or a stopped source must not trip the watchdog. Pure logic: the clock is passed to
/// check(), heartbeats are sampled there, and the stall time runs from the check that last saw
/// the stage progress or idle. So it is accurate to one check period: check several times per
/// stallTimeout (the daemon's main loop checks every 100 ms or so).
///
/// Thread-safety: registerStage(), watchStage() and check() are bound to one thread (the
/// daemon's main thread), and all stages are registered before the stage threads start. Each
/// StageHeartbeat is written by its stage's thread concurrently with check() (lock-free).
class StageSupervisor {
 public:
  using Clock = std::chrono::steady_clock;

  struct Options {
    /// How long a stage with work waiting may go without progress; > 0.
    std::chrono::nanoseconds stallTimeout = std::chrono::seconds(2);
  };

  /// Throws std::invalid_argument when options.stallTimeout is not positive (the config loader
  /// validates the user's stall_timeout_s before this).
  explicit StageSupervisor(Options options);

  /// Adds a stage and returns the heartbeat its thread writes; the reference stays valid for
  /// the supervisor's lifetime. Throws std::invalid_argument for an empty or duplicate name.
  StageHeartbeat& registerStage(const std::string& name);
  /// Adds a stage whose heartbeat lives elsewhere (the pipeline's stages own theirs): check()
  /// reads `heartbeat`, which must outlive the supervisor. Throws std::invalid_argument for an
  /// empty or duplicate name.
  void watchStage(const std::string& name, const StageHeartbeat& heartbeat);

  /// Samples every heartbeat at `now` (monotonic, non-decreasing from call to call) and
  /// returns the stalled stages. The first check starts every stage's timer.
  SupervisorVerdict check(Clock::time_point now);

  /// Names of the registered stages, in registration order.
  std::vector<std::string> stageNames() const;
  const Options& options() const { return options_; }

 private:
  struct Stage {
    std::string name;
    StageHeartbeat ownHeartbeat;                // registerStage()'s
    const StageHeartbeat* heartbeat = nullptr;  // the one check() reads
    std::uint64_t lastProcessed = 0;
    std::optional<Clock::time_point> lastProgressAt;  // or when work appeared; unset until seen
  };

  Stage& addStage(const std::string& name);

  Options options_;
  std::vector<std::unique_ptr<Stage>> stages_;  // unique_ptr: heartbeats never move
};

}  // namespace pipescan::service
