#pragma once

// Test helpers: what a camera would put into its buffer for an 8-bit image (the inverse of the
// production FrameConverter), so that emulated cameras can deliver simulator frames.

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace pipescan::hardware::testing {

/// GREY: the rows, contiguous.
std::vector<std::uint8_t> encodeGrey(const cv::Mat& grey);
/// Y16 little-endian with the 8-bit value in bits [shift, shift + 8) and `lowBits` filling the
/// bits below (they must not survive the conversion).
std::vector<std::uint8_t> encodeY16(const cv::Mat& grey, int shift = 8,
                                    std::uint16_t lowBits = 0x5a);
/// YUYV from BGR with BT.601 limited-range coefficients (what cv::COLOR_YUV2BGR_YUYV inverts);
/// each pixel pair shares the mean chroma. A grey image gives U = V = 128.
std::vector<std::uint8_t> encodeYuyv(const cv::Mat& bgr);
/// MJPG: a baseline JPEG at `quality`.
std::vector<std::uint8_t> encodeMjpg(const cv::Mat& image, int quality = 95);
/// The side-by-side frame of a stereo device: left | right.
cv::Mat sideBySide(const cv::Mat& left, const cv::Mat& right);

}  // namespace pipescan::hardware::testing
