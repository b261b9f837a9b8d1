#pragma once

#include <cstdint>

#include <opencv2/core/mat.hpp>

namespace pipescan {

/// One synchronised set of sensor samples: both IR images, the colour image and the encoder
/// count at the frame's timestamp. Emitted alike by the simulator, the recording reader and the
/// camera drivers. Plain value type; cv::Mat members share pixel buffers on copy.
struct FrameSet {
  std::int64_t index = 0;          ///< Frame number within the run, from 0, increasing.
  std::int64_t timestampNs = 0;    ///< Capture time of the set, monotonic clock, ns.
  std::int64_t encoderCounts = 0;  ///< Signed cumulative decoded encoder count at timestampNs.
  cv::Mat left;                    ///< CV_8UC1, raw (distorted) left IR image.
  cv::Mat right;                   ///< CV_8UC1, raw right IR image.
  cv::Mat rgb;                     ///< CV_8UC3 BGR raw colour image; empty when absent.
  /// Exposure time of `rgb` (monotonic clock, ns): timestampNs for a colour camera triggered
  /// with the IR pair, its own time for one on its own clock. Meaningless when rgb is empty.
  std::int64_t rgbTimestampNs = 0;
};

}  // namespace pipescan
