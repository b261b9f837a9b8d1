#include "progress_line.h"

#include <unistd.h>

namespace pipescan::app {

ProgressLine::ProgressLine(std::string label, std::int64_t total)
    : label_(std::move(label)), total_(total), terminal_(isatty(STDERR_FILENO) == 1) {}

void ProgressLine::update(std::int64_t done, const std::string& detail) {
  const auto now = std::chrono::steady_clock::now();
  const int percent = total_ > 0 ? static_cast<int>(100 * done / total_) : -1;
  if (terminal_) {
    if (printed_ && now - lastPrint_ < std::chrono::milliseconds(200) && done != total_) return;
    if (total_ > 0) {
      std::fprintf(stderr, "\r%s %lld/%lld (%3d%%) %s\033[K", label_.c_str(),
                   static_cast<long long>(done), static_cast<long long>(total_), percent,
                   detail.c_str());
    } else {
      std::fprintf(stderr, "\r%s %lld %s\033[K", label_.c_str(), static_cast<long long>(done),
                   detail.c_str());
    }
    std::fflush(stderr);
  } else {
    const int decile = total_ > 0 ? percent / 10 : static_cast<int>(done / 1000);
    if (decile == lastDecile_) return;
    lastDecile_ = decile;
    if (total_ > 0) {
      std::fprintf(stderr, "%s %lld/%lld (%d%%) %s\n", label_.c_str(), static_cast<long long>(done),
                   static_cast<long long>(total_), percent, detail.c_str());
    } else {
      std::fprintf(stderr, "%s %lld %s\n", label_.c_str(), static_cast<long long>(done),
                   detail.c_str());
    }
  }
  lastPrint_ = now;
  printed_ = true;
}

void ProgressLine::finish() {
  if (terminal_ && printed_) std::fputc('\n', stderr);
  printed_ = false;
}

}  // namespace pipescan::app
