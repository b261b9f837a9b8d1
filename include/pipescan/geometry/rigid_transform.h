#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pipescan::geometry {

/// A rotation and translation mapping points of frame B into frame A: X_a = rotation * X_b +
/// translation. Name variables after the frames, e.g. `rightFromLeft`. Plain value type.
struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  /// Maps a point (mm) of the source frame into the target frame.
  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const {
    return rotation * point + translation;
  }
  /// Composition: (aFromB * bFromC) maps C into A.
  RigidTransform operator*(const RigidTransform& other) const {
    return {rotation * other.rotation, rotation * other.translation + translation};
  }
  /// The inverse mapping (target frame into source frame).
  RigidTransform inverse() const {
    const Eigen::Matrix3d inverseRotation = rotation.transpose();
    return {inverseRotation, -(inverseRotation * translation)};
  }
};

/// Rotation from yaw (about y, down), pitch (about x, right) and roll (about z, forward), in
/// degrees, applied roll first: R = Ry(yaw) * Rx(pitch) * Rz(roll). Camera convention (x right,
/// y down, z forward): positive yaw turns the z axis towards +x, positive pitch turns it towards
/// -y (up).
Eigen::Matrix3d rotationFromYawPitchRoll(double yawDeg, double pitchDeg, double rollDeg);

/// Orthogonality and determinant check of a rotation matrix: |R^T R - I| and |det R - 1| below
/// `tolerance`.
bool isRotation(const Eigen::Matrix3d& rotation, double tolerance = 1e-6);

}  // namespace pipescan::geometry
