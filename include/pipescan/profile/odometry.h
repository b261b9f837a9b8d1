#pragma once

#include <cstdint>
#include <optional>

namespace pipescan::profile {

/// Encoder counts -> distance along the pipe, zero at the first frame of the run.
/// Thread-compatible value type.
class Odometry {
 public:
  explicit Odometry(double mmPerCount) : mmPerCount_(mmPerCount) {}

  /// Distance (mm) at a frame with cumulative signed count `counts`; the first call sets zero.
  double distanceMm(std::int64_t counts) {
    if (!firstCounts_) firstCounts_ = counts;
    return static_cast<double>(counts - *firstCounts_) * mmPerCount_;
  }
  void reset() { firstCounts_.reset(); }
  double mmPerCount() const { return mmPerCount_; }

 private:
  double mmPerCount_;
  std::optional<std::int64_t> firstCounts_;
};

}  // namespace pipescan::profile
