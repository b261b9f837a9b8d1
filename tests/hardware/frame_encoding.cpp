#include "frame_encoding.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace pipescan::hardware::testing {

std::vector<std::uint8_t> encodeGrey(const cv::Mat& grey) {
  std::vector<std::uint8_t> bytes;
  bytes.reserve(grey.total());
  for (int row = 0; row < grey.rows; ++row) {
    const std::uint8_t* in = grey.ptr<std::uint8_t>(row);
    bytes.insert(bytes.end(), in, in + grey.cols);
  }
  return bytes;
}

std::vector<std::uint8_t> encodeY16(const cv::Mat& grey, int shift, std::uint16_t lowBits) {
  std::vector<std::uint8_t> bytes;
  bytes.reserve(grey.total() * 2);
  const std::uint16_t lowMask = static_cast<std::uint16_t>((1u << shift) - 1u);
  for (int row = 0; row < grey.rows; ++row) {
    const std::uint8_t* in = grey.ptr<std::uint8_t>(row);
    for (int col = 0; col < grey.cols; ++col) {
      const std::uint16_t value =
          static_cast<std::uint16_t>((in[col] << shift) | (lowBits & lowMask));
      bytes.push_back(static_cast<std::uint8_t>(value & 0xff));
      bytes.push_back(static_cast<std::uint8_t>(value >> 8));
    }
  }
  return bytes;
}

std::vector<std::uint8_t> encodeYuyv(const cv::Mat& bgr) {
  std::vector<std::uint8_t> bytes;
  bytes.reserve(bgr.total() * 2);
  const auto clamp8 = [](double value) {
    return static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
  };
  for (int row = 0; row < bgr.rows; ++row) {
    const cv::Vec3b* in = bgr.ptr<cv::Vec3b>(row);
    for (int col = 0; col + 1 < bgr.cols; col += 2) {
      double y[2], u = 0.0, v = 0.0;
      for (int k = 0; k < 2; ++k) {
        const double b = in[col + k][0], g = in[col + k][1], r = in[col + k][2];
        y[k] = 16.0 + 0.2568 * r + 0.5041 * g + 0.0979 * b;
        u += 0.5 * (128.0 - 0.1482 * r - 0.2910 * g + 0.4392 * b);
        v += 0.5 * (128.0 + 0.4392 * r - 0.3678 * g - 0.0714 * b);
      }
      bytes.push_back(clamp8(y[0]));
      bytes.push_back(clamp8(u));
      bytes.push_back(clamp8(y[1]));
      bytes.push_back(clamp8(v));
    }
  }
  return bytes;
}

std::vector<std::uint8_t> encodeMjpg(const cv::Mat& image, int quality) {
  std::vector<std::uint8_t> bytes;
  cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, quality});
  return bytes;
}

cv::Mat sideBySide(const cv::Mat& left, const cv::Mat& right) {
  cv::Mat both;
  cv::hconcat(left, right, both);
  return both;
}

}  // namespace pipescan::hardware::testing
