#pragma once

#include <optional>

#include "pipescan/geometry/camera_model.h"
#include "pipescan/geometry/plane.h"
#include "pipescan/geometry/rigid_transform.h"

namespace pipescan::geometry {

/// The sensor head: a horizontal IR stereo pair, a colour camera, the laser ring projector and
/// the odometry wheel. The rig frame is the left IR camera frame (FORMAT.md). Plain value type;
/// loaded and saved as rig.yaml by io::loadRig / io::saveRig.
struct Rig {
  CameraModel left;                 ///< Left IR camera (M1, D1); defines the rig frame.
  CameraModel right;                ///< Right IR camera (M2, D2).
  CameraModel rgb;                  ///< Colour camera (M3, D3).
  RigidTransform rightFromLeft;     ///< X_right = R X_left + T (R, T), mm.
  RigidTransform rgbFromLeft;       ///< X_rgb = R3 X_left + T3 (R3, T3), mm.
  std::optional<Plane> laserPlane;  ///< Calibrated laser plane in the rig frame, if known.
  int encoderCountsPerRev = 0;      ///< Decoded encoder counts per wheel revolution.
  double wheelCircumferenceMm = 0.0;
  std::optional<double> nominalDiameterMm;  ///< The pipe's nominal inside diameter, if known.

  /// Distance travelled per encoder count, mm.
  double mmPerCount() const { return wheelCircumferenceMm / encoderCountsPerRev; }
  /// Stereo baseline |T|, mm.
  double baselineMm() const { return rightFromLeft.translation.norm(); }
};

}  // namespace pipescan::geometry
