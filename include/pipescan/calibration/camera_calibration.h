#pragma once

#include <array>
#include <string>
#include <vector>

#include "pipescan/calibration/capture_detections.h"
#include "pipescan/calibration/chessboard.h"
#include "pipescan/calibration/corner_coverage.h"
#include "pipescan/calibration/view_report.h"
#include "pipescan/geometry/camera_model.h"
#include "pipescan/geometry/rigid_transform.h"

namespace pipescan::calibration {

/// How views are chosen and solutions checked, for one camera or one pair. Plain value type.
struct ViewSelectionOptions {
  /// A view whose corners moved on average less than this share of the image diagonal from an
  /// earlier used view's is TooSimilar (0.4 %: 5.9 px on 1280 x 720; a board held still
  /// between shots, or a video frame after the last, moves them ~1 px; a new pose by a hand,
  /// tens of pixels).
  double minViewSeparation = 0.004;
  /// A view is an Outlier when its RMS reprojection error exceeds both outlierFactor times the
  /// median view's and outlierFloorPx. Good views differ by well under 2x (their errors are
  /// sub-pixel noise and small detector bias); one corner misplaced by 3 px among 54 lifts a
  /// view's RMS to 0.4 px.
  double outlierFactor = 3.0;
  double outlierFloorPx = 0.2;
  /// Fewer usable views than this is an InputError (the solution is not determined).
  int minViews = 4;
};

/// One camera's calibration from chessboard views. Plain value type.
struct CameraCalibration {
  CameraRole role = CameraRole::Left;
  geometry::CameraModel camera;  ///< Intrinsics and distortion (k1 k2 p1 p2 k3), image size.
  /// RMS over the used views' corners of the reprojection distance, px.
  double rmsPx = 0.0;
  /// 1-sigma uncertainties of fx, fy, cx, cy (px) and k1, k2, p1, p2, k3, from the solution's
  /// covariance scaled by its residual (cv::calibrateCamera's stdDeviationsIntrinsics).
  std::array<double, 9> sigma{};
  std::vector<ViewReport> views;  ///< One per capture, in capture order.
  /// Board pose in the camera frame of each capture whose view was used (others: identity).
  std::vector<geometry::RigidTransform> cameraFromBoard;
  CornerCoverage coverage;  ///< Of the used views' corners.
  int viewsUsed = 0;
  int cornersUsed = 0;
};

/// Calibrates the camera `role` from its detections in `captures`: drops views that are not
/// found, blurred or too similar to an earlier one, solves with cv::calibrateCamera (pinhole,
/// k1 k2 p1 p2 k3), then drops outlier views and solves again until none is left (at most four
/// rounds, and never below options.minViews views).
/// Throws InputError when the images of this camera differ in size (naming the capture) or
/// fewer than options.minViews views are usable (with the count of each rejection reason).
/// Pure function; thread-safe.
CameraCalibration calibrateCamera(const std::vector<CaptureDetections>& captures, CameraRole role,
                                  const Chessboard& board,
                                  const ViewSelectionOptions& options = {});

/// Mean distance between corresponding corners of two detections of the same board, px.
double meanCornerDistancePx(const BoardDetection& a, const BoardDetection& b);

}  // namespace pipescan::calibration
