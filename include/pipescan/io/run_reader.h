#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>

#include "pipescan/common/frame_set.h"
#include "pipescan/geometry/rig.h"

namespace pipescan::io {

/// frames.csv's optional seventh column, after `rgb` (an addition to FORMAT.md documented in
/// docs/simulator.md, "Colour timestamps"): the colour image's own exposure time (ns, same clock
/// as t_ns) for recordings whose colour camera is not synchronised with the IR pair; empty in
/// rows without a colour image.
inline constexpr std::string_view kColourTimestampColumn = "rgb_t_ns";

/// What a RunReader does with a frame it cannot use.
enum class BadFramePolicy {
  Throw,        ///< Offline processing: stop with an InputError naming the file and row.
  SkipAndCount  ///< Live use (replay source): skip the frame, count it, remember the reason.
};

/// Streams the frames of a RUN directory (FORMAT.md) in order, reading one frame set at a time
/// (never the whole run). Validates every row: malformed CSV, missing image, wrong size or type,
/// non-increasing index or timestamp. Bound to one thread.
///
/// Row rules: exactly 6 comma-separated fields (no quoting), 7 when the header ends with
/// `,rgb_t_ns`; index, t_ns and encoder_counts are base-10 integers filling their field (index
/// >= 0); index and t_ns strictly increase from one accepted frame to the next; left and right
/// name existing PNGs relative to RUN, rgb names one or is empty; rgb_t_ns is an integer where
/// rgb is given (strictly increasing from one colour image to the next) and empty where not. IR
/// images must decode as 8-bit single-channel of the rig's IR size, colour images as 8-bit
/// 3-channel of its colour size; nothing is converted. Lenient where files written by other tools
/// differ harmlessly: CRLF line ends, a UTF-8 byte-order mark before the header, and blank lines
/// (not frames, not counted, but counted in row numbers so that "row N" is line N+1).
class RunReader {
 public:
  /// Opens RUN: loads rig.yaml and checks frames.csv's header. Throws InputError naming the
  /// file when the directory, rig.yaml or frames.csv is missing or malformed (also with
  /// BadFramePolicy::SkipAndCount: only rows are skipped).
  explicit RunReader(const std::filesystem::path& directory,
                     BadFramePolicy policy = BadFramePolicy::Throw);

  const geometry::Rig& rig() const { return rig_; }
  const std::filesystem::path& directory() const { return directory_; }

  /// The next valid frame set, or nullopt at the end of the run (and on every call after). With
  /// BadFramePolicy::Throw a bad row throws InputError("RUN/frames.csv row N: ..."), and the
  /// following call goes on with row N+1; with SkipAndCount it is skipped and counted.
  std::optional<FrameSet> next();

  /// Number of data rows in frames.csv (counted once at open, for progress display; blank lines
  /// excluded, bad rows included).
  std::int64_t frameCount() const { return frameCount_; }
  std::int64_t framesSkipped() const { return framesSkipped_; }
  /// True when frames.csv has the rgb_t_ns column.
  bool hasColourTimestamps() const { return colourTimestamps_; }
  /// Exposure time (ns) of the colour image of the frame set next() returned last: its rgb_t_ns,
  /// or its t_ns in a RUN without that column (FORMAT.md v1: colour taken with the set);
  /// nullopt when that set has no colour image (or none was returned yet).
  std::optional<std::int64_t> rgbTimestampNs() const { return rgbTimestampNs_; }
  /// Why the last frame was skipped (empty if none was).
  const std::string& lastSkipReason() const { return lastSkipReason_; }

 private:
  // Parses and loads the row in line_; on failure returns nullopt and sets `problem`. The
  // colour timestamp goes to `rgbTimestampNs` (nullopt without a colour image).
  std::optional<FrameSet> readRow(std::string& problem,
                                  std::optional<std::int64_t>& rgbTimestampNs) const;
  // Loads the image a row's `column` field names; false (and `problem`) when it is unusable.
  bool loadImage(std::string_view field, const char* column, int type,
                 const geometry::CameraModel& camera, cv::Mat& image, std::string& problem) const;

  std::filesystem::path directory_;
  BadFramePolicy policy_;
  geometry::Rig rig_;
  std::ifstream index_;
  std::string indexName_;  // frames.csv's path as messages name it
  std::string line_;       // the line being parsed, reused from row to row
  std::int64_t row_ = 0;   // 1-based data row of the last line read
  std::int64_t frameCount_ = 0;
  std::int64_t framesSkipped_ = 0;
  std::optional<std::int64_t> lastIndex_;
  std::optional<std::int64_t> lastTimestampNs_;
  bool colourTimestamps_ = false;
  std::optional<std::int64_t> rgbTimestampNs_;      // of the frame set returned last
  std::optional<std::int64_t> lastRgbTimestampNs_;  // of the last accepted colour image
  std::string lastSkipReason_;
};

}  // namespace pipescan::io
