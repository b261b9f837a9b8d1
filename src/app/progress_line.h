#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace pipescan::app {

/// Progress of a long job on stderr: a line rewritten in place on a terminal (at most 5 times a
/// second), or a plain line every 10 % when stderr is a file or pipe. Bound to one thread.
class ProgressLine {
 public:
  /// `total` <= 0: unknown (no percentage).
  ProgressLine(std::string label, std::int64_t total);
  /// Reports `done` items with a free-form `detail` (e.g. the current diameter).
  void update(std::int64_t done, const std::string& detail);
  /// Ends the line (on a terminal) so later output starts on a fresh line.
  void finish();

 private:
  std::string label_;
  std::int64_t total_;
  bool terminal_;
  int lastDecile_ = -1;
  std::chrono::steady_clock::time_point lastPrint_{};
  bool printed_ = false;
};

}  // namespace pipescan::app
