#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "pipescan/geometry/rigid_transform.h"

namespace pipescan::sim {

/// What really happened at one frame (truth.csv row). Plain value type.
struct FrameTruth {
  std::int64_t index = 0;
  std::int64_t timestampNs = 0;          ///< frame * 1e9 / fps: the left IR camera's exposure.
  double pathMm = 0.0;                   ///< True path length along the body axis since frame 0
                                         ///< (net: backing up shortens it).
  std::int64_t encoderCounts = 0;        ///< As recorded in frames.csv.
  geometry::RigidTransform pipeFromRig;  ///< Rig pose in the pipe frame (left exposure).
  double yawDeg = 0.0;                   ///< pipeFromRig.rotation as yaw/pitch/roll (MotionParams).
  double pitchDeg = 0.0;
  double rollDeg = 0.0;
  bool laserOn = true;
  double ringAxialMm = 0.0;     ///< Pipe-frame z where the true laser plane meets the axis.
  double distanceMm = 0.0;      ///< ringAxialMm minus that of frame 0 (profiles.csv distance).
  double meanDiameterMm = 0.0;  ///< Perpendicular section at ringAxialMm, no defects (what
                                ///< the processor's robust diameter estimates).
  double meanDiameterWithDefectsMm = 0.0;  ///< The same section including the height field.

  // The crawler's motion and the cameras' timing (truth.csv's extended columns).
  double speedMmPerS = 0.0;  ///< Signed true speed along the path at the frame (0: stopped).
  double sideSlipDeg = 0.0;  ///< The path's heading right of the body axis, degrees.
  double overRead = 0.0;     ///< Encoder over-read of the slip stretch the rig is in (0: none).
  std::int64_t rightTimestampNs = 0;            ///< The right IR camera's exposure.
  geometry::RigidTransform pipeFromRigAtRight;  ///< The rig's pose at that instant.
  bool rgbFresh = true;       ///< The set carries a colour image (timing: a new one; render_rgb).
  std::int64_t rgbFrame = 0;  ///< The colour camera's own frame number (when rgbFresh).
  std::int64_t rgbTimestampNs = 0;            ///< Its exposure (when rgbFresh).
  geometry::RigidTransform pipeFromRigAtRgb;  ///< The rig's pose then (when rgbFresh).
};

/// A stop or a reversal of the crawler as it happened (truth.yaml `motion_events`). Plain value
/// type.
struct MotionEventTruth {
  bool reversal = false;    ///< false: a stop.
  std::int64_t fromNs = 0;  ///< When it starts (the frame clock).
  std::int64_t toNs = 0;    ///< When the crawler drives on forward from atPathMm.
  double atPathMm = 0.0;    ///< Where (true path length).
  double backMm = 0.0;      ///< Reversals: how far it backed up.
};

/// A true point of the laser ring: the sheet's centre plane meets the wall. Plain value type.
struct TrueRingPoint {
  double clockDeg = 0.0;  ///< Pipe-frame clock about the axis, degrees.
  Eigen::Vector3d inRigMm = Eigen::Vector3d::Zero();
  Eigen::Vector3d inPipeMm = Eigen::Vector3d::Zero();
  double deviationMm = 0.0;  ///< Height-field deviation there.
  bool underWater = false;   ///< Below the water surface: the laser draws on the water.
  bool visibleLeft = false;  ///< Imaged by the left camera: in front, inside the image,
                             ///< not occluded by the wall, not under water.
  bool visibleRight = false;
  Eigen::Vector2d leftPixel = Eigen::Vector2d::Zero();   ///< Raw pixel in the left image.
  Eigen::Vector2d rightPixel = Eigen::Vector2d::Zero();  ///< Raw pixel in the right image, of
                                                         ///< the ring at the right's exposure.
  /// The point at the same pipe clock when the right camera exposes (inPipeMm unless
  /// timing.right_offset_ms moves the sheet in between).
  Eigen::Vector3d inPipeAtRightMm = Eigen::Vector3d::Zero();
};

}  // namespace pipescan::sim
