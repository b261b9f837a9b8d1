#include "pipescan/hardware/encoder_track.h"

#include <algorithm>

namespace pipescan::hardware {

EncoderTrack::EncoderTrack(std::size_t capacity, double mmPerCount)
    : ring_(std::max<std::size_t>(2, capacity)), mmPerCount_(mmPerCount) {}

void EncoderTrack::start(std::int64_t counts) {
  startCounts_ = counts;
  size_ = 0;
  head_ = 0;
}

const EncoderTrack::Entry& EncoderTrack::at(std::size_t logical) const {
  return ring_[(head_ + ring_.size() - size_ + logical) % ring_.size()];
}

std::int64_t EncoderTrack::latestCounts() const {
  return size_ == 0 ? startCounts_ : at(size_ - 1).counts;
}

void EncoderTrack::record(std::int64_t timestampNs, std::int64_t counts) {
  if (size_ > 0 && timestampNs < at(size_ - 1).timestampNs) {
    timestampNs = at(size_ - 1).timestampNs;
    ++outOfOrder_;
  }
  ring_[head_] = Entry{timestampNs, counts};
  head_ = (head_ + 1) % ring_.size();
  size_ = std::min(size_ + 1, ring_.size());
}

EncoderSample EncoderTrack::countsAt(std::int64_t timestampNs) const {
  if (size_ == 0) return {static_cast<double>(startCounts_), true};
  const Entry& oldest = at(0);
  if (timestampNs < oldest.timestampNs) {
    // Full ring: older edges were overwritten, so the true count is unknown. Not full: before
    // the first edge the wheel stood at the start count.
    if (size_ == ring_.size()) return {static_cast<double>(oldest.counts), false};
    return {static_cast<double>(startCounts_), true};
  }
  const Entry& newest = at(size_ - 1);
  if (timestampNs >= newest.timestampNs) return {static_cast<double>(newest.counts), true};
  // Binary search for the last edge at or before the time.
  std::size_t low = 0, high = size_ - 1;  // at(low) <= t < at(high)
  while (high - low > 1) {
    const std::size_t middle = (low + high) / 2;
    if (at(middle).timestampNs <= timestampNs) {
      low = middle;
    } else {
      high = middle;
    }
  }
  const Entry& before = at(low);
  const Entry& after = at(high);
  const double span = static_cast<double>(after.timestampNs - before.timestampNs);
  const double fraction =
      span <= 0.0 ? 1.0 : static_cast<double>(timestampNs - before.timestampNs) / span;
  return {static_cast<double>(before.counts) +
              fraction * static_cast<double>(after.counts - before.counts),
          true};
}

}  // namespace pipescan::hardware
