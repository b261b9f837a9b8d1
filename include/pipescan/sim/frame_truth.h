#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "pipescan/geometry/rigid_transform.h"

namespace pipescan::sim {

/// What really happened at one frame (truth.csv row). Plain value type.
struct FrameTruth {
  std::int64_t index = 0;
  std::int64_t timestampNs = 0;    ///< frame * 1e9 / fps.
  double pathMm = 0.0;             ///< True distance travelled along the body axis since frame 0.
  std::int64_t encoderCounts = 0;  ///< As recorded in frames.csv.
  geometry::RigidTransform pipeFromRig;  ///< Rig pose in the pipe frame.
  double yawDeg = 0.0;                   ///< pipeFromRig.rotation as yaw/pitch/roll (MotionParams).
  double pitchDeg = 0.0;
  double rollDeg = 0.0;
  bool laserOn = true;
  double ringAxialMm = 0.0;     ///< Pipe-frame z where the true laser plane meets the axis.
  double distanceMm = 0.0;      ///< ringAxialMm minus that of frame 0 (profiles.csv distance).
  double meanDiameterMm = 0.0;  ///< Perpendicular section at ringAxialMm, no defects (what
                                ///< the processor's robust diameter estimates).
  double meanDiameterWithDefectsMm = 0.0;  ///< The same section including the height field.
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
  Eigen::Vector2d rightPixel = Eigen::Vector2d::Zero();  ///< Raw pixel in the right image.
};

}  // namespace pipescan::sim
