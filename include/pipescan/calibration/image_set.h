#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pipescan/calibration/board_detector.h"
#include "pipescan/calibration/capture_detections.h"

namespace pipescan::calibration {

/// The image files of one camera named by a command-line spec, sorted by name:
/// a directory: the image files in it (png, jpg, jpeg, bmp, tif, tiff, pgm, ppm; not recursive);
/// a pattern with *, ? or [...]: the files it matches (glob(3), e.g. "shots/left_*.png");
/// otherwise: that one file. Throws InputError naming `option` and the spec when the path does
/// not exist or nothing matches. Reads the file system; thread-safe.
std::vector<std::filesystem::path> listImages(const std::string& spec, const std::string& option);

/// How the cameras' files are grouped into synchronised captures.
enum class PairingMode {
  ByName,   ///< By the last number in the file name ("left_0012.png" with "right_12.png"), or
            ///< by the whole name (without extension) when it has no digits.
  ByIndex,  ///< The i-th file (by name) of each camera; the counts must agree.
};

/// "name" or "index"; throws InputError naming --pair otherwise.
PairingMode parsePairingMode(const std::string& text);

/// One capture's files. Plain value type.
struct CaptureFiles {
  std::string name;  ///< The first present file's name without extension (left, right, rgb).
  std::optional<std::filesystem::path> left;
  std::optional<std::filesystem::path> right;
  std::optional<std::filesystem::path> rgb;
};

/// Groups the cameras' files (`rgb` may be empty) into captures, ordered by their number (or
/// name). With ByName a capture may lack a camera's file; a camera with two files of the same
/// key is an InputError naming both. With ByIndex differing counts are an InputError.
/// Pure function; thread-safe.
std::vector<CaptureFiles> matchCaptures(const std::vector<std::filesystem::path>& left,
                                        const std::vector<std::filesystem::path>& right,
                                        const std::vector<std::filesystem::path>& rgb,
                                        PairingMode mode);

/// Reads each capture's images one at a time and detects the board in them; `progress`, when
/// set, is called after each capture with (captures done, total). Throws InputError naming the
/// file when an image cannot be read or is not 8-bit grey or colour. Thread-safe (progress is
/// called on the calling thread).
std::vector<CaptureDetections> detectCaptures(
    const std::vector<CaptureFiles>& captures, const BoardDetector& detector,
    const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace pipescan::calibration
