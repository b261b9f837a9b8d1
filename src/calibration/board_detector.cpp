#include "pipescan/calibration/board_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace pipescan::calibration {

namespace {

// Grey level at a sub-pixel point, clamped to the image.
double greyAt(const cv::Mat& grey, const cv::Point2f& point) {
  const int u = std::clamp(static_cast<int>(std::lround(point.x)), 0, grey.cols - 1);
  const int v = std::clamp(static_cast<int>(std::lround(point.y)), 0, grey.rows - 1);
  return grey.at<std::uint8_t>(v, u);
}

// Puts OpenCV's corners into the board's canonical order (Chessboard): corner 0 at the top-left
// of a dark square, rows along the board's x axis, the grid's handedness that of the printed
// face. OpenCV may start from any of the pattern's extreme corners.
void canonicalise(const cv::Mat& grey, int columns, int rows, std::vector<cv::Point2f>& corners) {
  const auto at = [&](int column, int row) -> cv::Point2f& {
    return corners[static_cast<std::size_t>(row * columns + column)];
  };
  // Handedness: board x right and y down seen from the front traverse the outer corners
  // clockwise on screen, a positive shoelace sum in y-down image coordinates.
  const cv::Point2f outline[4] = {at(0, 0), at(columns - 1, 0), at(columns - 1, rows - 1),
                                  at(0, rows - 1)};
  double twiceArea = 0.0;
  for (int i = 0; i < 4; ++i) {
    const cv::Point2f& a = outline[i];
    const cv::Point2f& b = outline[(i + 1) % 4];
    twiceArea += static_cast<double>(a.x) * static_cast<double>(b.y) -
                 static_cast<double>(b.x) * static_cast<double>(a.y);
  }
  if (twiceArea < 0.0) {
    for (int row = 0; row < rows; ++row) {
      std::reverse(corners.begin() + row * columns, corners.begin() + (row + 1) * columns);
    }
  }
  // Colour: square (i, j), between corners (i, j) and (i + 1, j + 1), is dark when i + j is
  // even. With columns + rows odd a half turn swaps the colours, so the sign of this sum
  // decides between the two remaining orders.
  double evenMinusOdd = 0.0;
  for (int j = 0; j + 1 < rows; ++j) {
    for (int i = 0; i + 1 < columns; ++i) {
      const cv::Point2f centre =
          (at(i, j) + at(i + 1, j) + at(i, j + 1) + at(i + 1, j + 1)) * 0.25f;
      evenMinusOdd += ((i + j) % 2 == 0 ? 1.0 : -1.0) * greyAt(grey, centre);
    }
  }
  if (evenMinusOdd > 0.0) std::reverse(corners.begin(), corners.end());
}

// Sub-pixel refinement. cornerSubPix's window must stay inside the four squares around a corner
// (a window reaching a neighbouring corner pulls the estimate away), so its half-size follows
// the smallest corner spacing in the view: 0.35 of it, between 2 and 15 px.
void refineCorners(const cv::Mat& grey, int columns, int rows, std::vector<cv::Point2f>& corners) {
  double minSpacingPx = std::numeric_limits<double>::infinity();
  for (int row = 0; row < rows; ++row) {
    for (int column = 0; column < columns; ++column) {
      const cv::Point2f& corner = corners[static_cast<std::size_t>(row * columns + column)];
      if (column + 1 < columns) {
        minSpacingPx = std::min(
            minSpacingPx,
            cv::norm(corner - corners[static_cast<std::size_t>(row * columns + column + 1)]));
      }
      if (row + 1 < rows) {
        minSpacingPx = std::min(
            minSpacingPx,
            cv::norm(corner - corners[static_cast<std::size_t>((row + 1) * columns + column)]));
      }
    }
  }
  const int halfWindow = std::clamp(static_cast<int>(0.35 * minSpacingPx), 2, 15);
  cv::cornerSubPix(grey, corners, cv::Size(halfWindow, halfWindow), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 60, 5e-4));
}

}  // namespace

BoardDetector::BoardDetector(const Chessboard& board, const BoardDetectorOptions& options)
    : board_(board), options_(options) {
  board_.validate();
}

BoardDetection BoardDetector::detect(const cv::Mat& image) const {
  if (image.empty()) throw std::invalid_argument("BoardDetector::detect: empty image");
  cv::Mat grey;
  if (image.type() == CV_8UC3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else if (image.type() == CV_8UC1) {
    grey = image;
  } else {
    throw std::invalid_argument("BoardDetector::detect: image must be CV_8UC1 or CV_8UC3");
  }
  BoardDetection detection;
  detection.imageWidthPx = grey.cols;
  detection.imageHeightPx = grey.rows;
  const cv::Size pattern(board_.columns, board_.rows);
  std::vector<cv::Point2f> corners;
  bool found = false;
  try {
    // The quad-based detector without adaptive thresholding takes ~10 ms on a 1280 x 720 view;
    // the sector-based one (~0.4 s) still finds boards under uneven light or strong blur.
    found = cv::findChessboardCorners(grey, pattern, corners,
                                      cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
    if (!found)
      found = cv::findChessboardCornersSB(grey, pattern, corners, cv::CALIB_CB_NORMALIZE_IMAGE);
  } catch (const cv::Exception&) {
    found = false;  // OpenCV reports some degenerate grids by throwing; to the user: not found
  }
  if (!found || corners.size() != static_cast<std::size_t>(board_.cornerCount())) return detection;
  refineCorners(grey, board_.columns, board_.rows, corners);
  canonicalise(grey, board_.columns, board_.rows, corners);
  double edgeWidthPx = 0.0;
  try {
    edgeWidthPx = cv::estimateChessboardSharpness(grey, pattern, corners)[0];
  } catch (const cv::Exception&) {
    edgeWidthPx = 0.0;
  }
  detection.edgeWidthPx = edgeWidthPx;
  detection.cornersPx.reserve(corners.size());
  for (const cv::Point2f& corner : corners) detection.cornersPx.emplace_back(corner.x, corner.y);
  detection.status =
      edgeWidthPx > options_.maxEdgeWidthPx ? DetectionStatus::Blurred : DetectionStatus::Found;
  return detection;
}

}  // namespace pipescan::calibration
