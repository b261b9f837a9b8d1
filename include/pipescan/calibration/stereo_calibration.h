#pragma once

#include <vector>

#include "pipescan/calibration/camera_calibration.h"
#include "pipescan/calibration/capture_detections.h"
#include "pipescan/calibration/chessboard.h"
#include "pipescan/calibration/view_report.h"
#include "pipescan/geometry/rigid_transform.h"

namespace pipescan::calibration {

/// The relative pose of two calibrated cameras from views of the board that both took in the
/// same capture. Plain value type.
struct StereoCalibration {
  CameraRole first = CameraRole::Left;
  CameraRole second = CameraRole::Right;
  /// X_second = R X_first + T, mm, as cv::stereoCalibrate returns it (FORMAT.md's R, T and
  /// R3, T3).
  geometry::RigidTransform secondFromFirst;
  /// RMS over both cameras' corners of the reprojection distance, px, with one board pose per
  /// pair: it grows when the cameras' relative pose or their synchronisation is off.
  double rmsPx = 0.0;
  std::vector<ViewReport> views;  ///< One per capture, for the pair.
  int pairsUsed = 0;
  /// The two cameras as the pose was solved with: their own calibrations, or with
  /// refineIntrinsics their intrinsics and distortion refined jointly with the pose.
  geometry::CameraModel firstCamera;
  geometry::CameraModel secondCamera;
  bool refinedIntrinsics = false;

  /// |T|, mm.
  double baselineMm() const { return secondFromFirst.translation.norm(); }
};

/// How the pair's pose is solved.
enum class PairIntrinsics {
  /// The cameras' own calibrations are kept (for the colour camera's pose: the left camera
  /// must stay as the IR pair defines it).
  Fixed,
  /// Both cameras' intrinsics and distortion are refined together with the pose, starting from
  /// their own calibrations (cv::stereoCalibrate with CALIB_USE_INTRINSIC_GUESS). The pair's
  /// common views then tie the two lens models to one geometry: on simulated sessions this
  /// cuts the baseline error from up to 0.1 mm to 0.02 mm and the depth error on a 300 mm ring
  /// at 300 mm from up to 0.8 mm to 0.2 mm (see docs/calibration.md).
  Refined,
};

/// Solves the pose of `secondCamera` relative to `firstCamera` from the captures in which both
/// views were usable in their own calibration; drops pairs too similar to an earlier one and
/// outlier pairs as calibrateCamera does. Throws InputError when fewer than options.minViews
/// pairs are usable, naming the cameras and the reasons. Pure function; thread-safe.
StereoCalibration calibrateStereoPair(const std::vector<CaptureDetections>& captures,
                                      const CameraCalibration& firstCamera,
                                      const CameraCalibration& secondCamera,
                                      const Chessboard& board, PairIntrinsics intrinsics,
                                      const ViewSelectionOptions& options = {});

}  // namespace pipescan::calibration
