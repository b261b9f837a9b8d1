#pragma once

#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "support/temp_dir.h"

namespace pipescan::testing {

/// One datagram received by a NotifySocket.
struct NotifyMessage {
  std::chrono::steady_clock::time_point receivedAt;  ///< When the receiver thread got it.
  pid_t senderPid = 0;  ///< From the kernel's SCM_CREDENTIALS (what NotifyAccess= checks).
  std::string text;     ///< The datagram as sent.
  std::vector<std::pair<std::string, std::string>> fields;  ///< Its KEY=VALUE lines, in order.

  /// The value of the last `key` line, if any.
  std::optional<std::string> value(std::string_view key) const;
  /// Whether a line reads exactly key=value.
  bool has(std::string_view key, std::string_view value) const;
};

/// Stands in for systemd's notification socket in tests: binds an AF_UNIX SOCK_DGRAM socket in
/// a fresh temporary directory and collects every datagram with its arrival time and sender,
/// on a receiver thread of its own. Point a process at it with NOTIFY_SOCKET=path().
///
/// Thread-safe: messages() and waitFor() may be called from any thread while senders send.
class NotifySocket {
 public:
  /// Binds the socket and starts the receiver. Throws std::system_error when it cannot.
  NotifySocket();
  ~NotifySocket();
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;

  /// The socket's file system path, for NOTIFY_SOCKET.
  const std::string& path() const { return path_; }

  /// Every message received so far, in arrival order.
  std::vector<NotifyMessage> messages() const;

  /// Waits until `done(messages so far)` is true or `timeout` passes; returns the last value
  /// of `done`. `done` runs with the socket's lock held, so it must not call back into it.
  bool waitFor(const std::function<bool(const std::vector<NotifyMessage>&)>& done,
               std::chrono::milliseconds timeout) const;
  /// Waits for a message with a line key=value; returns it, or nullopt after `timeout`.
  std::optional<NotifyMessage> waitForField(std::string_view key, std::string_view value,
                                            std::chrono::milliseconds timeout) const;

 private:
  void receive();

  TempDir directory_{"pipescan-notify"};
  std::string path_;
  int socket_ = -1;
  int stopPipe_[2] = {-1, -1};  // written by the destructor to stop the receiver
  mutable std::mutex mutex_;
  mutable std::condition_variable arrived_;
  std::vector<NotifyMessage> messages_;  // guarded by mutex_
  std::thread receiver_;
};

/// Parses a notification datagram into its KEY=VALUE lines (lines without '=' are skipped, as
/// systemd does).
std::vector<std::pair<std::string, std::string>> parseNotifyFields(std::string_view text);

}  // namespace pipescan::testing
