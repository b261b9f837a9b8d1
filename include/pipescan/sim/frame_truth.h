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

/// A point of the mirror ring (Simulator::mirrorRing): where a ray of the sheet mirrors on a wet
/// wall or water and where it lands on the wall. Pipe frame. Plain value type.
struct MirrorRingPoint {
  Eigen::Vector3d reflectedAtMm = Eigen::Vector3d::Zero();
  Eigen::Vector3d landsAtMm = Eigen::Vector3d::Zero();
  double fresnel = 0.0;  ///< Share of the sheet mirrored there (Fresnel x the wet taper).
  double peakDn = 0.0;   ///< The mirror light's peak at the landing point before its surface's
                         ///< reflectance, DN (as TrueRingPoint::laserPeakDn).
};

/// A wet patch of the wall that glares (truth.yaml glare_patches). Plain value type.
struct GlarePatch {
  double clockDeg = 0.0;  ///< Centre, pipe-frame clock.
  double axialMm = 0.0;   ///< Centre, pipe-frame z.
  double radiusMm = 0.0;  ///< Arc length at the nominal radius to where the film ends.
};

/// A stone or lump of deposit on the invert (truth.yaml debris): a sphere resting on the wall,
/// partly sunk into it. Pipe frame. Plain value type.
struct DebrisStone {
  Eigen::Vector3d centreMm = Eigen::Vector3d::Zero();
  double radiusMm = 0.0;
  double clockDeg = 0.0;  ///< Where it rests, pipe-frame clock.
};

/// Where the sheet's centre plane meets standing water: a straight chord at the surface,
/// between its ends on the wall. Plain value type.
struct WaterLine {
  double surfaceYMm = 0.0;                               ///< Pipe-frame y (down) of the surface.
  Eigen::Vector3d fromPipeMm = Eigen::Vector3d::Zero();  ///< End at the wall, left (-x) side.
  Eigen::Vector3d toPipeMm = Eigen::Vector3d::Zero();    ///< End at the wall, right side.
  Eigen::Vector3d fromRigMm = Eigen::Vector3d::Zero();
  Eigen::Vector3d toRigMm = Eigen::Vector3d::Zero();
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
  /// The sheet's peak radiance there before blur, speckle and noise (the projector's profile x
  /// R / distance from the emitter x the cosine x the reflectance), DN.
  double laserPeakDn = 0.0;
  /// The stripe clips there (its peak plus the wall's radiance reaches 255 DN or the full
  /// well), or the blooming of a clipped stretch reaches it in either image.
  bool saturated = false;
  /// A reflection of the sheet (the mirror ring) lies within reach of the point on the wall.
  bool reflected = false;
  /// Debris on the invert stands between the emitter and the point: the sheet does not light it.
  bool shadowed = false;
  /// Another surface the sheet lights lies within reach of the point (the water's chord near
  /// where it meets the wall, a stone beside it): its light falls within the stripe's window.
  bool crowded = false;
};

}  // namespace pipescan::sim
