#pragma once

#include <signal.h>

#include <chrono>
#include <optional>

namespace pipescan::service {

/// Turns SIGTERM (systemctl stop) and SIGINT (Ctrl-C) into something the main loop waits for,
/// instead of asynchronous handlers: the constructor blocks both in the calling thread, every
/// thread created afterwards inherits the mask, so the signals stay pending until wait()
/// takes them with sigtimedwait(2). No handler runs, so there is nothing async-signal-unsafe.
///
/// Construct it in main() before starting any thread (a thread started earlier keeps the
/// signals unblocked and may be the one the kernel kills). Bound to the main thread. The
/// destructor discards signals still pending and restores the previous mask.
class ShutdownSignals {
 public:
  /// Blocks SIGTERM and SIGINT in the calling thread. Throws std::system_error if the mask
  /// cannot be changed (never for valid signals).
  ShutdownSignals();
  ~ShutdownSignals();
  ShutdownSignals(const ShutdownSignals&) = delete;
  ShutdownSignals& operator=(const ShutdownSignals&) = delete;

  /// Waits up to `timeout` (>= 0; 0 = just poll) for SIGTERM or SIGINT sent to the process or
  /// to this thread and returns its number, or nullopt when none came in time. Other signals
  /// interrupting the wait are ignored (the wait goes on to the original deadline).
  std::optional<int> wait(std::chrono::nanoseconds timeout);

  /// The first shutdown signal wait() returned, if any (e.g. to log "SIGTERM: stopping").
  std::optional<int> received() const { return received_; }

 private:
  sigset_t signals_;
  sigset_t previousMask_;
  std::optional<int> received_;
};

}  // namespace pipescan::service
