#pragma once

#include <atomic>
#include <chrono>
#include <optional>
#include <string>
#include <string_view>

namespace pipescan::service {

/// What became of one notification.
enum class NotifyResult {
  Sent,             ///< systemd's notification socket accepted the datagram.
  NotUnderSystemd,  ///< NOTIFY_SOCKET was unset at construction: nothing was sent (by design).
  Failed            ///< NOTIFY_SOCKET was set but sending failed; see lastErrno().
};

/// Talks to systemd for a Type=notify service (sd_notify(3), sd_watchdog_enabled(3)): readiness,
/// status text, watchdog pets, stopping, start-up timeout extensions.
///
/// When NOTIFY_SOCKET is unset (the daemon was started by hand or by a test) every call is a
/// cheap no-op that returns NotifyResult::NotUnderSystemd; underSystemd() says so once, for the
/// daemon to log at start. The environment is read once, at construction, and left as it is
/// (unset_environment = 0), so construct it before anything that may change the environment.
///
/// Thread-safe: sd_notify opens a fresh socket per call and the only mutable state is atomic.
/// The daemon calls it from its main (supervising) thread only.
class ServiceNotifier {
 public:
  /// Reads NOTIFY_SOCKET, WATCHDOG_USEC and WATCHDOG_PID. Never throws for a missing
  /// NOTIFY_SOCKET; a watchdog setting that systemd would never write (WATCHDOG_USEC not a
  /// positive integer) is ignored and described by watchdogProblem().
  ServiceNotifier();

  /// True when NOTIFY_SOCKET was set: notifications go to systemd.
  bool underSystemd() const { return underSystemd_; }

  /// One line for the start-up log saying where notifications go, e.g. "systemd notifications
  /// to /run/systemd/notify, watchdog every 5.000 s (pet every 2.500 s)" or "NOTIFY_SOCKET not
  /// set: not running under systemd, readiness and watchdog notifications are off".
  std::string describe() const;

  /// READY=1: start-up is complete (config valid, devices open, threads running).
  NotifyResult ready();
  /// STOPPING=1: shutdown has begun (after SIGTERM or a STOP command).
  NotifyResult stopping();
  /// STATUS=<text>: one line shown by `systemctl status`. Newlines in `text` become spaces
  /// (the protocol is one KEY=VALUE per line).
  NotifyResult status(std::string_view text);
  /// WATCHDOG=1: the service is healthy. Send every watchdogPetInterval() while every stage
  /// progresses (StageSupervisor::check), never blindly from a timer.
  NotifyResult watchdog();
  /// EXTEND_TIMEOUT_USEC=<n>: asks systemd for `extension` more time for the current start-up
  /// (or shutdown) phase, counted from now; for a slow camera or a long self-check.
  NotifyResult extendTimeout(std::chrono::microseconds extension);

  /// The watchdog timeout systemd enforces (WatchdogSec=), or nullopt when the watchdog is off
  /// for this process (WATCHDOG_USEC unset, or WATCHDOG_PID names another process).
  std::optional<std::chrono::microseconds> watchdogInterval() const { return watchdogInterval_; }
  /// How often to pet: half the watchdog interval (systemd's advice), nullopt when it is off.
  std::optional<std::chrono::microseconds> watchdogPetInterval() const;
  /// Why a watchdog setting was ignored (empty when there was none to ignore).
  const std::string& watchdogProblem() const { return watchdogProblem_; }

  /// errno of the last failed send (0 if none failed) and the number of failed sends.
  int lastErrno() const { return lastErrno_.load(std::memory_order_relaxed); }
  long failedSends() const { return failedSends_.load(std::memory_order_relaxed); }

 private:
  // Sends one datagram of KEY=VALUE lines.
  NotifyResult send(const char* message);

  bool underSystemd_ = false;
  std::string socketPath_;
  std::optional<std::chrono::microseconds> watchdogInterval_;
  std::string watchdogProblem_;
  std::atomic<int> lastErrno_{0};
  std::atomic<long> failedSends_{0};
};

}  // namespace pipescan::service
