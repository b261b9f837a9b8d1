#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace pipescan::testing {

/// A program the test runs (pipescand, pipescan station ...), with its output in a file.
/// Killed (SIGKILL) on destruction if still running.
class ChildProcess {
 public:
  /// Starts `program` with `arguments`; `environment` adds or replaces variables; stdout and
  /// stderr go to `logFile`. Throws std::runtime_error when it cannot start.
  ChildProcess(const std::filesystem::path& program, const std::vector<std::string>& arguments,
               const std::vector<std::pair<std::string, std::string>>& environment,
               const std::filesystem::path& logFile);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  void signal(int number) const;
  /// Waits up to `timeout` for the exit; returns the exit status (128 + signal when killed by
  /// one), or nullopt when it still runs.
  std::optional<int> wait(std::chrono::milliseconds timeout);
  /// What it printed so far.
  std::string log() const;

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
  std::filesystem::path logFile_;
};

/// The build's binary `relative` (e.g. "src/daemon/pipescand"), from PIPESCAN_BINARY_DIR.
std::filesystem::path builtProgram(const std::string& relative);

}  // namespace pipescan::testing
