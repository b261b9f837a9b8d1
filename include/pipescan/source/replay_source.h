#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "pipescan/io/run_reader.h"
#include "pipescan/source/frame_source.h"

namespace pipescan::source {

struct ReplaySourceOptions {
  bool realTime = false;  ///< At the recorded timestamps; false: as fast as the pipeline takes.
  bool loop = false;      ///< Start again at the end (indices and times go on increasing).
};

/// A RUN directory (FORMAT.md) as a frame source: the daemon on a recording. Bad rows are
/// skipped and counted (health().framesDropped) instead of stopping the daemon. PNG decoding
/// allocates per frame (this is not the robot's path); the decoded images are copied into the
/// pool's buffers. Bound to the capture thread.
class ReplayFrameSource final : public FrameSource {
 public:
  /// Throws InputError naming the file when RUN, its rig.yaml or frames.csv is unusable.
  ReplayFrameSource(const std::filesystem::path& run, const ReplaySourceOptions& options);

  std::string description() const override;
  const geometry::Rig& rig() const override { return reader_->rig(); }
  SourceStatus next(FrameSet& frame, std::chrono::nanoseconds timeout) override;
  SourceHealth health() const override;
  bool realTime() const override { return options_.realTime; }

 private:
  std::filesystem::path run_;
  ReplaySourceOptions options_;
  std::unique_ptr<io::RunReader> reader_;
  std::optional<FrameSet> pending_;  // read but not yet due (real-time)
  std::chrono::steady_clock::time_point start_{};
  std::int64_t firstTimestampNs_ = 0;
  std::int64_t lapIndexOffset_ = 0;
  std::int64_t lapTimeOffsetNs_ = 0;
  std::int64_t lapCountOffset_ = 0;
  std::int64_t lastIndex_ = -1;
  std::int64_t lastTimestampNs_ = 0;
  std::int64_t lastCounts_ = 0;
  bool started_ = false;
  SourceHealth health_;
};

}  // namespace pipescan::source
