#include "pipescan/geometry/rigid_transform.h"

#include <cmath>
#include <numbers>

namespace pipescan::geometry {

Eigen::Matrix3d rotationFromYawPitchRoll(double yawDeg, double pitchDeg, double rollDeg) {
  constexpr double kRadPerDeg = std::numbers::pi / 180.0;
  const Eigen::Matrix3d yaw =
      Eigen::AngleAxisd(yawDeg * kRadPerDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
  // Positive pitch lifts the optical axis (towards -y); about +x that is a positive angle.
  const Eigen::Matrix3d pitch =
      Eigen::AngleAxisd(pitchDeg * kRadPerDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d roll =
      Eigen::AngleAxisd(rollDeg * kRadPerDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return yaw * pitch * roll;
}

bool isRotation(const Eigen::Matrix3d& rotation, double tolerance) {
  if (!rotation.allFinite()) return false;
  const double orthogonality =
      (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return orthogonality < tolerance && std::abs(rotation.determinant() - 1.0) < tolerance;
}

}  // namespace pipescan::geometry
