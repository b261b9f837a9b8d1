#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pipescan::service {

/// A stage to hang, for tests of the watchdog path: "stage sleeps forever `after` arming".
struct StallFault {
  std::string stage;                  ///< Stage name as registered with StageSupervisor.
  std::chrono::nanoseconds after{0};  ///< Delay from arming, >= 0.
};

/// Parses "STAGE@SECONDS" (e.g. "fusion@2.0": the fusion stage stalls 2 s after arming).
/// STAGE is letters, digits, '_' or '-'; SECONDS a finite decimal >= 0. `source` names where
/// the text came from in messages (e.g. "PIPESCAN_FAULT_STALL"). Throws InputError naming the
/// source, the text and the expected form.
StallFault parseStallFault(std::string_view text, std::string_view source);

/// Fault injection for tests of the real daemon: makes one named stage block forever from a
/// given time on, so that the supervisor sees it stall and the watchdog fires; release() lets
/// it go at shutdown so SIGTERM still stops the daemon within TimeoutStopSec.
///
/// Stages call maybeStall(name) once per item. Unarmed (production) this costs one atomic load
/// and a predictable branch. Thread-safety: arm()/armFromEnvironment()/validateStage() are
/// called by the main thread before the stage threads start; maybeStall() by any stage thread;
/// release() and stalledThreads() by any thread at any time.
class StallInjector {
 public:
  using Clock = std::chrono::steady_clock;

  /// The environment variable armFromEnvironment() reads.
  static constexpr const char* kEnvironmentVariable = "PIPESCAN_FAULT_STALL";

  /// Unarmed: maybeStall() never blocks.
  StallInjector() = default;
  StallInjector(const StallInjector&) = delete;
  StallInjector& operator=(const StallInjector&) = delete;

  /// Arms `fault`, counting its delay from `armedAt`.
  void arm(StallFault fault, Clock::time_point armedAt);
  /// Arms from PIPESCAN_FAULT_STALL when it is set and not empty (delay counted from
  /// `armedAt`), else stays unarmed. Returns whether it armed. Throws InputError for a
  /// malformed value.
  bool armFromEnvironment(Clock::time_point armedAt);
  /// Throws InputError when armed for a stage that is not in `stageNames` (a typo would
  /// otherwise silently inject nothing), listing the known stages.
  void validateStage(const std::vector<std::string>& stageNames) const;

  bool armed() const { return armed_.load(std::memory_order_acquire); }
  /// The armed fault, if any.
  const std::optional<StallFault>& fault() const { return fault_; }

  /// Called by `stage` once per item. Returns false at once unless the injector is armed for
  /// this stage, its time has come and release() has not been called; otherwise blocks until
  /// release() and returns true (the stage should then finish its loop as on shutdown).
  bool maybeStall(std::string_view stage);

  /// Wakes every stalled stage and disarms for good; call first on shutdown.
  void release();
  /// Stage threads blocked in maybeStall() now.
  int stalledThreads() const;

 private:
  // Acquire/release pairs arm() with maybeStall() so fault_ and deadline_ are visible even to
  // a thread started before arming; on x86 and ARMv8 this is as cheap as a relaxed load.
  std::atomic<bool> armed_{false};
  std::optional<StallFault> fault_;
  Clock::time_point deadline_{};
  std::string variableText_;  // the environment value, for messages
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool released_ = false;  // guarded by mutex_
  int stalled_ = 0;        // guarded by mutex_
};

}  // namespace pipescan::service
