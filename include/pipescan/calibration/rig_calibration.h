#pragma once

#include <optional>
#include <string>
#include <vector>

#include "pipescan/calibration/camera_calibration.h"
#include "pipescan/calibration/capture_detections.h"
#include "pipescan/calibration/chessboard.h"
#include "pipescan/calibration/stereo_calibration.h"
#include "pipescan/geometry/rig.h"

namespace pipescan::calibration {

/// When a rig calibration is trusted. Plain value type; the defaults are what
/// `pipescan calibrate` uses.
struct RigCalibrationOptions {
  ViewSelectionOptions views;
  /// A camera or pair whose RMS reprojection error exceeds this is refused. Sharp views of a
  /// flat printed board give 0.05 to 0.3 px; 1 px means bad corners (blur, glare, a warped
  /// board) or a wrong model, and errors of that size reach the measurements.
  double maxRmsPx = 1.0;
  /// Fewer used views per camera, or pairs per stereo pair, is refused: 9 lens parameters and 6
  /// per view need many well-spread views to be determined to the 0.2 % the scan needs.
  int minViewsPerCamera = 10;
  int minPairs = 8;
  /// Below this share of the image covered by corners a warning (and a hint where) is given.
  double minCoveragePct = 50.0;
  /// When set (e.g. from the rig.yaml being replaced), a stereo baseline further than
  /// max(1 mm, 2 %) from it is refused: a rig does not change its baseline; a wrong --square
  /// scales it.
  std::optional<double> expectedBaselineMm;
};

/// Something the user must know about a calibration. Plain value type.
struct CalibrationProblem {
  bool blocking = false;  ///< true: the result is not written unless the user insists.
  std::string message;    ///< For the user: what is wrong, the numbers, what to do.
};

/// The calibration of the rig's cameras from one workshop session. Plain value type.
struct RigCalibration {
  Chessboard board;
  CameraCalibration left;  ///< Each camera on its own: views, errors, coverage, first intrinsics.
  CameraCalibration right;
  /// right relative to left: R, T, with both IR cameras' intrinsics refined jointly with them
  /// (stereo.firstCamera, stereo.secondCamera are the IR cameras that apply() writes).
  StereoCalibration stereo;
  std::optional<CameraCalibration> rgb;      ///< nullopt: no colour images were given.
  std::optional<StereoCalibration> rgbPose;  ///< colour relative to left: R3, T3.
  std::vector<CalibrationProblem> problems;  ///< Blocking ones first.

  /// True when no problem is blocking.
  bool acceptable() const;

  /// `base` (e.g. the rig.yaml being replaced) with the calibrated cameras and poses put in:
  /// M1 D1 M2 D2 (as refined with the pair) R T always, M3 D3 R3 T3 when the colour camera was
  /// calibrated; the image sizes with them. The encoder, laser plane and nominal diameter are
  /// kept from `base`.
  geometry::Rig apply(const geometry::Rig& base) const;
};

/// Calibrates the left and right IR cameras, their relative pose (refining both cameras'
/// intrinsics with it, PairIntrinsics::Refined) and, when the captures hold
/// colour images, the colour camera and its pose relative to the left camera; then judges the
/// result (RigCalibrationOptions) into `problems`. Throws InputError when the IR cameras or
/// their pair cannot be solved at all (too few usable views: the message says why the views
/// were rejected). A colour camera that cannot be solved is a blocking problem instead, so the
/// IR result is still reported. Pure function; thread-safe.
RigCalibration calibrateRig(const std::vector<CaptureDetections>& captures, const Chessboard& board,
                            const RigCalibrationOptions& options = {});

}  // namespace pipescan::calibration
