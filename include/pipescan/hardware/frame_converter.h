#pragma once

#include <cstddef>
#include <cstdint>

#include <opencv2/core/mat.hpp>

namespace pipescan::hardware {

/// The pixel formats the cameras may deliver.
enum class PixelFormat {
  Grey,  ///< V4L2_PIX_FMT_GREY: 8-bit luma.
  Y16,   ///< V4L2_PIX_FMT_Y16: 16-bit little-endian luma (often 10 or 12 significant bits).
  Yuyv,  ///< V4L2_PIX_FMT_YUYV: 4:2:2 packed Y0 U Y1 V.
  Mjpg,  ///< V4L2_PIX_FMT_MJPEG: one JPEG per frame.
};

/// What FrameSet wants from a device.
enum class ImageTarget {
  Grey,  ///< CV_8UC1 (the IR images).
  Bgr,   ///< CV_8UC3 BGR (the colour image).
};

/// The negotiated layout of a device's frames (from VIDIOC_S_FMT).
struct RawFrameLayout {
  PixelFormat format = PixelFormat::Grey;
  int width = 0;  ///< Pixels of the whole frame (both halves when side by side).
  int height = 0;
  int bytesPerLine = 0;  ///< Stride (0 for MJPG).
};

/// Converts one device frame into FrameSet's 8-bit images, copying the pixels exactly once from
/// the driver's buffer into the caller's images, so the buffer can be requeued at once.
///   GREY -> copy; Y16 -> value >> y16ShiftBits, saturated to 255 (8 takes the high byte: right
///   for MSB-aligned data; a 10-bit sensor delivering 0..1023 needs 2); YUYV -> cv::cvtColor
///   (YUV2BGR_YUYV, or YUV2GRAY_YUYV for a grey target); MJPG -> cv::imdecode into a reused
///   buffer (then one more copy for a side-by-side split).
/// Side by side: the left half of the frame goes to `first`, the right half to `second`.
/// The output images are reallocated only when their size or type differ, so steady-state
/// conversion allocates nothing (MJPG: as far as cv::imdecode reuses its output). Bound to one
/// thread (scratch buffer).
class FrameConverter {
 public:
  FrameConverter(RawFrameLayout layout, ImageTarget target, bool sideBySide, int y16ShiftBits);

  /// Converts `bytesUsed` bytes at `data`. Returns false (outputs untouched or partly written)
  /// when the frame is shorter than the layout needs or a JPEG does not decode to the size.
  bool convert(const std::uint8_t* data, std::size_t bytesUsed, cv::Mat& first, cv::Mat* second);

  /// Size of each output image (half the width when side by side).
  int outputWidth() const { return sideBySide_ ? layout_.width / 2 : layout_.width; }
  int outputHeight() const { return layout_.height; }
  const RawFrameLayout& layout() const { return layout_; }
  /// Bytes a complete uncompressed frame occupies (0 for MJPG).
  std::size_t minimumBytes() const;

 private:
  bool convertRegion(const cv::Mat& raw, cv::Mat& out);
  RawFrameLayout layout_;
  ImageTarget target_;
  bool sideBySide_;
  int y16ShiftBits_;
  cv::Mat decoded_;  // MJPG scratch
};

}  // namespace pipescan::hardware
