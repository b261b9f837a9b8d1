#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "pipescan/common/frame_set.h"
#include "pipescan/geometry/rig.h"

namespace pipescan::io {

/// Writes a RUN directory (FORMAT.md): rig.yaml, frames.csv and the left/right/rgb PNGs.
/// Frames are appended one by one and frames.csv is flushed after each row, so an interrupted
/// recording keeps every complete frame: a frame's PNGs are written before its row. Images are
/// named after the frame index, zero-padded to 6 digits (more when the index needs them):
/// left/000012.png. Bound to one thread.
class RunWriter {
 public:
  /// Creates `directory` (and its subfolders) and writes rig.yaml. Throws InputError (via
  /// validateRig) when `rig` would not load back, and std::runtime_error naming the path when
  /// the directory cannot be created or written. An existing non-empty directory is refused
  /// unless `overwrite` is set; then its rig.yaml, frames.csv and the frame images (left/, right/,
  /// rgb/ files named <digits>.png) are deleted first, and nothing else in it is touched.
  /// With `colourTimestamps`, frames.csv gets the rgb_t_ns column after rgb (RunReader's
  /// kColourTimestampColumn): for recordings whose colour camera runs on its own clock. Without,
  /// exactly FORMAT.md's six columns.
  RunWriter(const std::filesystem::path& directory, const geometry::Rig& rig,
            bool overwrite = false, bool colourTimestamps = false);

  /// Appends one frame set; images must match the rig's sizes (8-bit grey IR, 8-bit BGR colour
  /// or empty), the index must be >= 0 and both index and timestamp must increase from frame to
  /// frame (what RunReader checks). `rgbTimestampNs`, only with colourTimestamps and a colour
  /// image, is that image's exposure time (default: the set's t_ns); it must increase from one
  /// colour image to the next. Throws InputError naming the frame for a frame that breaks
  /// this (nothing is written then), std::runtime_error naming the file on a write error.
  void write(const FrameSet& frame, std::optional<std::int64_t> rgbTimestampNs = std::nullopt);

  std::int64_t framesWritten() const { return framesWritten_; }
  const std::filesystem::path& directory() const { return directory_; }

 private:
  std::filesystem::path directory_;
  geometry::Rig rig_;
  std::ofstream index_;
  std::int64_t framesWritten_ = 0;
  std::optional<std::int64_t> lastIndex_;
  std::optional<std::int64_t> lastTimestampNs_;
  bool colourTimestamps_;
  std::optional<std::int64_t> lastRgbTimestampNs_;
};

}  // namespace pipescan::io
