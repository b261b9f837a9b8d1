#pragma once

#include <string>

#include <opencv2/core/mat.hpp>

namespace pipescan::io {

/// A user-facing description of an image's size and pixel type, e.g. "640x480 8-bit 3-channel",
/// for error messages about images of the wrong kind. Thread-safe.
std::string describeImage(const cv::Mat& image);

}  // namespace pipescan::io
