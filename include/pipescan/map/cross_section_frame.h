#pragma once

#include <Eigen/Core>

namespace pipescan::map {

/// Coordinates of the pipe cross-section at one ring: origin at the ring's fitted centre, x and y
/// in the plane perpendicular to the pipe axis, the third coordinate along the axis.
///
/// Axis tilt: "right" is the rig's x axis made perpendicular to the pipe axis, "down" completes
/// the right-handed basis (right x down = axis), exactly as the scan core's cross-section fitter
/// defines it, so that clock positions here and in RingPoint::clockDeg agree. With the axis along
/// z this is the rig's own x and y; when the robot yaws or pitches the basis tilts with the axis
/// and keeps "up" as the robot's up (there is no gravity reference on the robot, so clock
/// positions are relative to the robot's roll). An axis pointing backwards (z < 0) is flipped.
/// Clock convention (FORMAT.md): clockDeg = atan2(x, -y) mod 360, 0 at the top (-y), 90 at the
/// right (+x). Immutable value type; thread-safe.
class CrossSectionFrame {
 public:
  /// `centerMm`: ring centre in the rig frame; `axis`: pipe axis direction in the rig frame (any
  /// non-zero length; a zero or non-finite axis is taken as the rig's z axis).
  CrossSectionFrame(const Eigen::Vector3d& centerMm, const Eigen::Vector3d& axis);

  /// A rig-frame point (mm) as (x, y, axial) in the cross-section frame, mm.
  Eigen::Vector3f toSection(const Eigen::Vector3f& pointInRig) const {
    return sectionFromRig_ * (pointInRig - centerMm_);
  }

  /// Clock position (deg, [0, 360)) of cross-section coordinates (x, y).
  static float clockDeg(float x, float y);

  /// Rows: the section's x, y and axis directions expressed in the rig frame.
  const Eigen::Matrix3f& sectionFromRig() const { return sectionFromRig_; }
  const Eigen::Vector3f& centerMm() const { return centerMm_; }  ///< Origin, rig frame, mm.

 private:
  Eigen::Matrix3f sectionFromRig_;
  Eigen::Vector3f centerMm_;
};

}  // namespace pipescan::map
