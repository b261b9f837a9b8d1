#include "pipescan/wire/raw_frame_set.h"

#include <cstring>

#include "pipescan/wire/wire_error.h"
#include "pipescan/wire/wire_limits.h"
#include "wire/envelope.h"
#include "wire/pipescan.pb.h"

namespace pipescan::wire {

namespace {

// Copies a continuous 8-bit image's bytes into `bytes` (reusing its capacity).
void assignPixels(const cv::Mat& image, std::string& bytes) {
  if (image.empty()) {
    bytes.clear();
    return;
  }
  const cv::Mat continuous = image.isContinuous() ? image : image.clone();
  bytes.assign(reinterpret_cast<const char*>(continuous.data),
               continuous.total() * continuous.elemSize());
}

cv::Mat imageFrom(const std::string& bytes, std::uint32_t width, std::uint32_t height, int type,
                  const char* name) {
  if (width == 0 && height == 0 && bytes.empty()) return {};
  const std::size_t channels = CV_MAT_CN(type);
  if (width == 0 || height == 0 || width > 16384 || height > 16384 ||
      bytes.size() != std::size_t{width} * height * channels) {
    throw WireError(std::string("raw frame set: the ") + name + " image has " +
                    std::to_string(bytes.size()) + " bytes for " + std::to_string(width) + "x" +
                    std::to_string(height) + " pixels");
  }
  cv::Mat image(static_cast<int>(height), static_cast<int>(width), type);
  std::memcpy(image.data, bytes.data(), bytes.size());
  return image;
}

// |rgb - frame| <= kMaxRgbTimestampOffsetNs, without overflowing on hostile values.
bool rgbTimeInRange(std::int64_t rgbNs, std::int64_t frameNs) {
  const long double offset = static_cast<long double>(rgbNs) - static_cast<long double>(frameNs);
  return offset >= -static_cast<long double>(kMaxRgbTimestampOffsetNs) &&
         offset <= static_cast<long double>(kMaxRgbTimestampOffsetNs);
}

}  // namespace

RawFrameEncoder::RawFrameEncoder() : message_(std::make_unique<RawFrameSet>()) {}
RawFrameEncoder::~RawFrameEncoder() = default;

const std::string& RawFrameEncoder::encode(const FrameSet& frame, std::uint64_t sessionId) {
  RawFrameSet& message = *message_;
  detail::stampVersion(*message.mutable_version());
  message.set_session_id(sessionId);
  message.set_frame_index(frame.index);
  message.set_timestamp_ns(frame.timestampNs);
  message.set_encoder_counts(frame.encoderCounts);
  message.set_ir_width(static_cast<std::uint32_t>(frame.left.cols));
  message.set_ir_height(static_cast<std::uint32_t>(frame.left.rows));
  assignPixels(frame.left, *message.mutable_left());
  assignPixels(frame.right, *message.mutable_right());
  message.set_rgb_width(static_cast<std::uint32_t>(frame.rgb.cols));
  message.set_rgb_height(static_cast<std::uint32_t>(frame.rgb.rows));
  assignPixels(frame.rgb, *message.mutable_rgb());
  // 0: the colour exposure is the frame set's own (or there is no colour image).
  const bool ownRgbTime =
      !frame.rgb.empty() && frame.rgbTimestampNs != 0 && frame.rgbTimestampNs != frame.timestampNs;
  if (ownRgbTime && !rgbTimeInRange(frame.rgbTimestampNs, frame.timestampNs)) {
    throw WireError("raw frame set " + std::to_string(frame.index) + ": the colour image's time " +
                    std::to_string(frame.rgbTimestampNs) +
                    " ns is more than 10 s from the frame "
                    "set's " +
                    std::to_string(frame.timestampNs) +
                    " ns (docs/wire.md \"Limits\"; a colour camera on a broken clock?)");
  }
  message.set_rgb_timestamp_ns(ownRgbTime ? frame.rgbTimestampNs : 0);
  message.SerializeToString(&payload_);
  return payload_;
}

void decodeRawFrameSet(std::string_view payload, FrameSet& frame, std::uint64_t& sessionId) {
  RawFrameSet message;
  detail::parseOrThrow(payload, message, "raw frame set");
  detail::checkVersion(message.has_version(), message.version(), "raw frame set");
  sessionId = message.session_id();
  frame.index = message.frame_index();
  frame.timestampNs = message.timestamp_ns();
  frame.encoderCounts = message.encoder_counts();
  const std::int64_t rgbNs = message.rgb_timestamp_ns();
  if (rgbNs != 0 && !rgbTimeInRange(rgbNs, frame.timestampNs)) {
    throw WireError("raw frame set " + std::to_string(frame.index) + ": rgb_timestamp_ns " +
                    std::to_string(rgbNs) + " is more than 10 s from timestamp_ns " +
                    std::to_string(frame.timestampNs) +
                    " (docs/wire.md \"Limits\"; the sender does not follow it)");
  }
  frame.rgbTimestampNs = rgbNs != 0 ? rgbNs : frame.timestampNs;
  frame.left = imageFrom(message.left(), message.ir_width(), message.ir_height(), CV_8UC1, "left");
  frame.right =
      imageFrom(message.right(), message.ir_width(), message.ir_height(), CV_8UC1, "right");
  frame.rgb =
      imageFrom(message.rgb(), message.rgb_width(), message.rgb_height(), CV_8UC3, "colour");
}

}  // namespace pipescan::wire
