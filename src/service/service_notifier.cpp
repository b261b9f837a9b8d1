#include "pipescan/service/service_notifier.h"

#include <systemd/sd-daemon.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace pipescan::service {

namespace {

std::string formatSeconds(std::chrono::microseconds duration) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f s", static_cast<double>(duration.count()) / 1e6);
  return text;
}

}  // namespace

ServiceNotifier::ServiceNotifier() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  underSystemd_ = socket != nullptr && socket[0] != '\0';
  if (underSystemd_) socketPath_ = socket;

  std::uint64_t usec = 0;
  const int watchdog = sd_watchdog_enabled(0, &usec);
  if (watchdog > 0 && usec > 0) {
    watchdogInterval_ = std::chrono::microseconds(static_cast<std::int64_t>(usec));
  } else if (watchdog < 0) {
    const char* usecText = std::getenv("WATCHDOG_USEC");
    const char* pidText = std::getenv("WATCHDOG_PID");
    watchdogProblem_ = std::string("ignoring the watchdog setting WATCHDOG_USEC='") +
                       (usecText ? usecText : "") + "' WATCHDOG_PID='" + (pidText ? pidText : "") +
                       "' (" + std::strerror(-watchdog) +
                       "): systemd writes a positive number of microseconds and a process id; "
                       "set WatchdogSec= in the unit instead of these variables";
  }
}

std::string ServiceNotifier::describe() const {
  if (!underSystemd_) {
    return "NOTIFY_SOCKET not set: not running under systemd, readiness and watchdog "
           "notifications are off";
  }
  std::string text = "systemd notifications to " + socketPath_;
  if (watchdogInterval_) {
    text += ", watchdog every " + formatSeconds(*watchdogInterval_) + " (pet every " +
            formatSeconds(*watchdogPetInterval()) + ")";
  } else {
    text += ", watchdog off";
  }
  return text;
}

std::optional<std::chrono::microseconds> ServiceNotifier::watchdogPetInterval() const {
  if (!watchdogInterval_) return std::nullopt;
  return *watchdogInterval_ / 2;
}

NotifyResult ServiceNotifier::ready() {
  return send("READY=1");
}

NotifyResult ServiceNotifier::stopping() {
  return send("STOPPING=1");
}

NotifyResult ServiceNotifier::watchdog() {
  return send("WATCHDOG=1");
}

NotifyResult ServiceNotifier::status(std::string_view text) {
  if (!underSystemd_) return NotifyResult::NotUnderSystemd;
  std::string message = "STATUS=";
  message.reserve(message.size() + text.size());
  for (const char c : text) message += (c == '\n' || c == '\r') ? ' ' : c;
  return send(message.c_str());
}

NotifyResult ServiceNotifier::extendTimeout(std::chrono::microseconds extension) {
  if (!underSystemd_) return NotifyResult::NotUnderSystemd;
  char message[64];
  std::snprintf(message, sizeof message, "EXTEND_TIMEOUT_USEC=%lld",
                static_cast<long long>(extension.count() > 0 ? extension.count() : 0));
  return send(message);
}

NotifyResult ServiceNotifier::send(const char* message) {
  if (!underSystemd_) return NotifyResult::NotUnderSystemd;
  // sd_notify returns 0 only when NOTIFY_SOCKET is unset, which underSystemd_ excludes, unless
  // something unset it since construction: report that as a failure rather than success.
  const int result = sd_notify(0, message);
  if (result > 0) return NotifyResult::Sent;
  lastErrno_.store(result < 0 ? -result : ENOENT, std::memory_order_relaxed);
  failedSends_.fetch_add(1, std::memory_order_relaxed);
  return NotifyResult::Failed;
}

}  // namespace pipescan::service
