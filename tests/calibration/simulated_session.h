#pragma once
// Test support for the calibration tests: a rig like the product's and a simulated workshop
// calibration session rendered through it, with the truth kept beside the detections.

#include <vector>

#include <Eigen/Core>

#include "pipescan/calibration/board_view_renderer.h"
#include "pipescan/calibration/capture_detections.h"
#include "pipescan/calibration/chessboard.h"
#include "pipescan/calibration/rig_calibration.h"
#include "pipescan/calibration/stereo_calibration.h"
#include "pipescan/geometry/rig.h"

namespace pipescan::testing {

/// A rig like the product's: IR 1280 x 720, fx ~ fy ~ 560 px, k1 -0.12, k2 0.02, k3 -0.002,
/// small p1 p2; right camera 60 mm to the right (T ~ (-60, 0, 0)) and turned by a fraction of
/// a degree; colour camera 960 x 540 between and below the pair.
geometry::Rig productLikeRig();

/// The printed board of the sessions: 9 x 6 inner corners, 30 mm squares.
calibration::Chessboard workshopBoard();

/// How a capture of the simulated session came about.
enum class CaptureKind {
  LeftOnly,        ///< Board swept over the left image (corners, edges): left image only.
  RightOnly,       ///< The same for the right camera.
  Pair,            ///< Board seen whole by both IR cameras (no colour image).
  AllCameras,      ///< Board seen whole by all three cameras.
  ColourOnly,      ///< Board swept over the colour image: colour image only.
  Blurred,         ///< A pair shot while the board moved: Gaussian blur sigma 3 px.
  Duplicate,       ///< The previous pose again, the board moved by 0.5 mm.
  BoardOutOfView,  ///< Left image with the board half outside it.
  Unsynchronised,  ///< A pair whose right image was taken after the board moved 4 mm.
};

/// One capture and its truth.
struct SimulatedCapture {
  CaptureKind kind = CaptureKind::Pair;
  geometry::RigidTransform rigFromBoard;    ///< The left image's board pose.
  std::vector<Eigen::Vector2d> truthPx[3];  ///< True corners, left / right / rgb (empty:
                                            ///< no image).
};

/// A simulated workshop session: 42 realistic captures (8 left-only, 8 right-only, 10 pairs,
/// 8 with all cameras, 4 colour-only, then one each of Blurred, Duplicate, BoardOutOfView,
/// Unsynchronised)
/// rendered with 0.7 px blur and 2 DN noise, detected, and calibrated with the default
/// options. Built once per process (about 5 s); thread-compatible.
struct SimulatedSession {
  geometry::Rig truth;
  calibration::Chessboard board;
  calibration::BoardAppearance appearance;
  std::vector<calibration::CaptureDetections> captures;
  std::vector<SimulatedCapture> simulated;
  calibration::RigCalibration calibration;
};
const SimulatedSession& workshopSession();

/// Indices of the session's captures of `kind`.
std::vector<std::size_t> capturesOfKind(const SimulatedSession& session, CaptureKind kind);

/// RMS distance of the detected corners from the true ones over the views that `calibration`
/// used for camera `role`, px: the corner noise the calibration saw.
double detectorRmsPx(const SimulatedSession& session, const calibration::CameraCalibration& camera);

/// The same over both cameras' corners of the pairs that `pair` used, px.
double detectorRmsPx(const SimulatedSession& session, const calibration::StereoCalibration& pair);

/// Points of a circle (a laser ring on a pipe wall): `count` points evenly spaced, radius
/// `radiusMm` about `centreMm` in the plane with unit normal `normal`, in the rig frame.
std::vector<Eigen::Vector3d> ringPointsMm(const Eigen::Vector3d& centreMm,
                                          const Eigen::Vector3d& normal, double radiusMm,
                                          int count);

}  // namespace pipescan::testing
