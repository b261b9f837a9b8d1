#pragma once

#include <string>

#include <Eigen/Core>

#include "pipescan/calibration/rig_calibration.h"

namespace pipescan::calibration {

/// Yaw, pitch and roll (deg) of a rotation, as geometry::rotationFromYawPitchRoll composes them
/// (R = Ry(yaw) Rx(pitch) Rz(roll)); exact for |pitch| < 90 deg. Thread-safe.
Eigen::Vector3d yawPitchRollDeg(const Eigen::Matrix3d& rotation);

/// The calibration report for the user, as plain text: for each camera the views used and the
/// RMS reprojection error, the intrinsics with their 1-sigma uncertainties, the distortion, the
/// coverage of the image by corners (a map and a hint where more views are needed) and every
/// view with its error or why it was rejected; for each pair the views, the RMS error, the
/// baseline and the relative pose; then every problem, blocking ones first. Thread-safe.
std::string formatCalibrationReport(const RigCalibration& calibration);

}  // namespace pipescan::calibration
