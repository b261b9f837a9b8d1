#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "pipescan/calibration/chessboard.h"

namespace pipescan::calibration {

/// Outcome of looking for the board in one image.
enum class DetectionStatus {
  Found,     ///< Every inner corner was found; the view is sharp enough to use.
  NotFound,  ///< The whole board was not found (absent, partly outside, glare, too small).
  Blurred,   ///< Found, but its edges are too soft for accurate corners (see edgeWidthPx).
};

/// The board's corners in one image. Plain value type.
struct BoardDetection {
  DetectionStatus status = DetectionStatus::NotFound;
  int imageWidthPx = 0;  ///< Size of the image searched.
  int imageHeightPx = 0;
  /// Found or Blurred: every inner corner, raw (distorted) sub-pixel position, in the board's
  /// corner index order (Chessboard), the same order in every camera. Empty when NotFound.
  std::vector<Eigen::Vector2d> cornersPx;
  /// Mean width of the dark-to-light transition across the squares' edges, 10 % to 90 % of the
  /// step, px (cv::estimateChessboardSharpness); about 2.6 sigma of a Gaussian blur, plus the
  /// pixel's own width. 0 when NotFound.
  double edgeWidthPx = 0.0;
};

/// Detector options. Plain value type.
struct BoardDetectorOptions {
  /// Views whose edge width exceeds this are Blurred. 4.5 px is a Gaussian blur of sigma ~1.6
  /// px; blur lowers the edges' gradient, so the noise's effect on the corners grows with it:
  /// on a board of 170 DN contrast with 5 DN noise the corner error is 0.05 px at sigma 0.7
  /// (2.8 px edges), 0.09 px at sigma 1.5 (4.7 px) and 0.12 px at sigma 2 (6 px). Motion blur,
  /// the common cause in a workshop, also biases the corners along the motion.
  double maxEdgeWidthPx = 4.5;
};

/// Finds a chessboard's inner corners with sub-pixel accuracy (OpenCV's quad detector, falling
/// back to its sector-based one, then cv::cornerSubPix with a window sized to the squares: 0.03
/// to 0.05 px RMS on a sharp view with 2 DN of noise, see the tests), puts them in the board's
/// canonical order (by handedness and the square colours, so that all cameras agree even when
/// the board is turned upside down) and rates the view's sharpness. About 10 ms for a 1280 x 720
/// view where the quad detector succeeds, 0.3 to 0.5 s where it does not.
/// Immutable; detect() is const and thread-safe.
class BoardDetector {
 public:
  /// Throws InputError when `board` is not valid (Chessboard::validate).
  explicit BoardDetector(const Chessboard& board, const BoardDetectorOptions& options = {});

  /// Looks for the board in an 8-bit grey (CV_8UC1) or BGR (CV_8UC3) image. Never throws on
  /// image content; throws std::invalid_argument for an empty image or another pixel type.
  BoardDetection detect(const cv::Mat& image) const;

  const Chessboard& board() const { return board_; }
  const BoardDetectorOptions& options() const { return options_; }

 private:
  Chessboard board_;
  BoardDetectorOptions options_;
};

}  // namespace pipescan::calibration
