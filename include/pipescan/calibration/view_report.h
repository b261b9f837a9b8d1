#pragma once

#include <string>

namespace pipescan::calibration {

/// What calibration did with one capture's view (one camera's image, or a stereo pair).
enum class ViewStatus {
  Used,           ///< Part of the solution; rmsPx is its reprojection error.
  NoImage,        ///< The capture has no image from this camera (or from one of the pair).
  BoardNotFound,  ///< The whole board was not found in the image (or in one of the pair).
  Blurred,        ///< The board's edges are too soft (BoardDetectorOptions::maxEdgeWidthPx).
  TooSimilar,     ///< Nearly the same corners as an earlier used view: adds weight, not
                  ///< information.
  Outlier,        ///< Reprojection error far above the other views' (a misdetection, a moved
                  ///< board, an unsynchronised pair); left out and the solution recomputed.
};

/// "used", "no image", "board not found", "blurred", "too similar", "outlier".
const char* toString(ViewStatus status);

/// One view's line in the calibration report. Plain value type.
struct ViewReport {
  std::string name;  ///< The capture's name.
  ViewStatus status = ViewStatus::NoImage;
  double rmsPx = 0.0;  ///< Used or Outlier: RMS corner reprojection distance of the view, px.
  std::string detail;  ///< Why it was left out, with the numbers (empty when used).
};

}  // namespace pipescan::calibration
