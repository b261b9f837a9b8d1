#include "pipescan/map/cross_section_frame.h"

#include <cmath>

#include <Eigen/Geometry>

namespace pipescan::map {

CrossSectionFrame::CrossSectionFrame(const Eigen::Vector3d& centerMm, const Eigen::Vector3d& axis)
    : centerMm_(centerMm.cast<float>()) {
  Eigen::Vector3d direction = axis;
  const double length = direction.norm();
  if (!(length > 1e-12) || !direction.allFinite()) {
    direction = Eigen::Vector3d::UnitZ();
  } else {
    direction /= length;
  }
  if (direction.z() < 0.0) direction = -direction;
  Eigen::Vector3d right = Eigen::Vector3d::UnitX() - direction.x() * direction;
  if (right.norm() < 1e-9) right = Eigen::Vector3d::UnitY().cross(direction);  // axis along x
  right.normalize();
  const Eigen::Vector3d down = direction.cross(right);
  Eigen::Matrix3d sectionFromRig;
  sectionFromRig.row(0) = right.transpose();
  sectionFromRig.row(1) = down.transpose();
  sectionFromRig.row(2) = direction.transpose();
  sectionFromRig_ = sectionFromRig.cast<float>();
}

float CrossSectionFrame::clockDeg(float x, float y) {
  constexpr float kDegPerRad = 57.295779513082323f;
  float clock = std::atan2(x, -y) * kDegPerRad;
  if (clock < 0.0f) clock += 360.0f;
  if (clock >= 360.0f) clock -= 360.0f;
  return clock;
}

}  // namespace pipescan::map
