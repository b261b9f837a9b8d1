#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pipescan::hardware {

/// The encoder count at a given time.
struct EncoderSample {
  double counts = 0.0;        ///< Interpolated count.
  bool withinHistory = true;  ///< False when the time lies before the oldest event kept (the
                              ///< oldest count is returned) - the history ring is too short.
};

/// The encoder's recent history: (timestamp, count) after each decoded edge in a bounded ring
/// allocated at construction (no allocation per event). countsAt(t) interpolates linearly
/// between the edges around t: the wheel crossed each edge at its timestamp and moved evenly in
/// between. After the newest edge the count holds (no edge means the wheel has not yet moved a
/// whole count, error < 1 count); before the first edge it is the start count.
/// Thread-compatible (EncoderReader guards it with its mutex).
class EncoderTrack {
 public:
  /// Keeps the last `capacity` (>= 2) edges; `mmPerCount` from rig.yaml (Rig::mmPerCount()).
  EncoderTrack(std::size_t capacity, double mmPerCount);

  /// Sets the count before any edge (at start, from the decoder's count).
  void start(std::int64_t counts);
  /// An edge at `timestampNs` left the count at `counts`. Timestamps must not decrease; an older
  /// one (a clock glitch) is clamped to the newest and counted.
  void record(std::int64_t timestampNs, std::int64_t counts);

  EncoderSample countsAt(std::int64_t timestampNs) const;
  double distanceMmAt(std::int64_t timestampNs) const {
    return countsAt(timestampNs).counts * mmPerCount_;
  }
  double mmPerCount() const { return mmPerCount_; }
  std::int64_t latestCounts() const;
  std::size_t size() const { return size_; }
  std::uint64_t outOfOrder() const { return outOfOrder_; }

 private:
  struct Entry {
    std::int64_t timestampNs;
    std::int64_t counts;
  };
  const Entry& at(std::size_t logical) const;  // 0 = oldest

  std::vector<Entry> ring_;
  std::size_t head_ = 0;  // next write position
  std::size_t size_ = 0;
  double mmPerCount_;
  std::int64_t startCounts_ = 0;
  std::uint64_t outOfOrder_ = 0;
};

}  // namespace pipescan::hardware
