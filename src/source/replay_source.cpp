#include "pipescan/source/replay_source.h"

#include <thread>

namespace pipescan::source {

ReplayFrameSource::ReplayFrameSource(const std::filesystem::path& run,
                                     const ReplaySourceOptions& options)
    : run_(run),
      options_(options),
      reader_(std::make_unique<io::RunReader>(run, io::BadFramePolicy::SkipAndCount)) {
  health_.state = "streaming";
}

std::string ReplayFrameSource::description() const {
  return "replay " + run_.string() + (options_.realTime ? " (recorded speed)" : " (max speed)");
}

SourceStatus ReplayFrameSource::next(FrameSet& frame, std::chrono::nanoseconds timeout) {
  if (!pending_) {
    pending_ = reader_->next();
    if (!pending_ && options_.loop && lastIndex_ >= 0) {
      // Next lap: indices, times and counts continue from where this lap ended (the pipe
      // seems to repeat; 1 ms and no travel between the laps).
      reader_ = std::make_unique<io::RunReader>(run_, io::BadFramePolicy::SkipAndCount);
      pending_ = reader_->next();
      if (pending_) {
        lapIndexOffset_ = lastIndex_ + 1 - pending_->index;
        lapTimeOffsetNs_ = lastTimestampNs_ + 1'000'000 - pending_->timestampNs;
        lapCountOffset_ = lastCounts_ - pending_->encoderCounts;
      }
    }
    if (!pending_) {
      health_.state = "ended";
      return SourceStatus::End;
    }
    pending_->index += lapIndexOffset_;
    pending_->timestampNs += lapTimeOffsetNs_;
    pending_->encoderCounts += lapCountOffset_;
  }
  if (!started_) {
    started_ = true;
    start_ = std::chrono::steady_clock::now();
    firstTimestampNs_ = pending_->timestampNs;
  }
  if (options_.realTime) {
    const auto due = start_ + std::chrono::nanoseconds(pending_->timestampNs - firstTimestampNs_);
    const auto now = std::chrono::steady_clock::now();
    if (due > now) {
      if (due - now > timeout) {
        std::this_thread::sleep_for(timeout);
        return SourceStatus::Timeout;
      }
      std::this_thread::sleep_until(due);
    }
  }
  frame.index = pending_->index;
  frame.timestampNs = pending_->timestampNs;
  frame.encoderCounts = pending_->encoderCounts;
  pending_->left.copyTo(frame.left);
  pending_->right.copyTo(frame.right);
  if (pending_->rgb.empty()) {
    frame.rgb.release();
  } else {
    pending_->rgb.copyTo(frame.rgb);
  }
  frame.rgbTimestampNs = pending_->rgbTimestampNs;
  lastIndex_ = frame.index;
  lastTimestampNs_ = frame.timestampNs;
  lastCounts_ = frame.encoderCounts;
  pending_.reset();
  ++health_.framesDelivered;
  return SourceStatus::Frame;
}

SourceHealth ReplayFrameSource::health() const {
  SourceHealth health = health_;
  health.framesDropped = static_cast<std::uint64_t>(reader_->framesSkipped());
  return health;
}

}  // namespace pipescan::source
