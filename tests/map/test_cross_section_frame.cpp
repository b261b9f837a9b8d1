#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include "pipescan/map/cross_section_frame.h"

using pipescan::map::CrossSectionFrame;

namespace {

Eigen::Vector3d tiltedAxis(double yawDeg, double pitchDeg) {
  const double yaw = yawDeg * std::numbers::pi / 180.0;
  const double pitch = pitchDeg * std::numbers::pi / 180.0;
  return {std::sin(yaw) * std::cos(pitch), -std::sin(pitch), std::cos(yaw) * std::cos(pitch)};
}

}  // namespace

TEST_CASE("clock positions follow FORMAT.md: 0 at the top, 90 at the right", "[map][frame]") {
  const Eigen::Vector3d centre(5.0, -2.0, 240.0);
  const CrossSectionFrame frame(centre, Eigen::Vector3d::UnitZ());
  auto clockOf = [&](const Eigen::Vector3d& offset) {
    const Eigen::Vector3f s = frame.toSection((centre + offset).cast<float>());
    return CrossSectionFrame::clockDeg(s.x(), s.y());
  };
  CHECK(clockOf({0.0, -150.0, 0.0}) == Approx(0.0).margin(1e-4));    // up is -y
  CHECK(clockOf({150.0, 0.0, 0.0}) == Approx(90.0).margin(1e-4));    // right
  CHECK(clockOf({0.0, 150.0, 0.0}) == Approx(180.0).margin(1e-4));   // down
  CHECK(clockOf({-150.0, 0.0, 0.0}) == Approx(270.0).margin(1e-4));  // left
  CHECK(clockOf({-1e-3, -150.0, 0.0}) < 360.0f);                     // just left of the top
  CHECK(clockOf({-1e-3, -150.0, 0.0}) > 359.9f);
}

TEST_CASE("a tilted axis keeps distances to the axis and measures along it", "[map][frame]") {
  const Eigen::Vector3d centre(-8.0, 6.0, 230.0);
  const Eigen::Vector3d axis = tiltedAxis(5.0, -3.0);
  const CrossSectionFrame frame(centre, 3.0 * axis);  // any length
  // A point 150 mm from the axis, in the cross-section plane, at an arbitrary direction, and
  // displaced 12 mm along the axis.
  const Eigen::Vector3d perpendicular = axis.unitOrthogonal();
  const Eigen::Vector3d other = axis.cross(perpendicular);
  for (double angle = 0.0; angle < 360.0; angle += 30.0) {
    const double a = angle * std::numbers::pi / 180.0;
    const Eigen::Vector3d radial = std::cos(a) * perpendicular + std::sin(a) * other;
    const Eigen::Vector3f s =
        frame.toSection((centre + 150.0 * radial + 12.0 * axis).cast<float>());
    CHECK(std::hypot(s.x(), s.y()) == Approx(150.0).margin(1e-3));
    CHECK(s.z() == Approx(12.0).margin(1e-3));
  }
  // "Right" is the rig's +x made perpendicular to the axis, at exactly 3 o'clock (the scan
  // core's convention); the rig's up carried into the plane is at 12 o'clock up to a second
  // order term in the tilt, tan(yaw) sin(pitch) = 0.26 deg here.
  const Eigen::Vector3d right = (Eigen::Vector3d::UnitX() - axis * axis.x()).normalized();
  const Eigen::Vector3f side = frame.toSection((centre + 150.0 * right).cast<float>());
  CHECK(CrossSectionFrame::clockDeg(side.x(), side.y()) == Approx(90.0).margin(1e-3));
  const Eigen::Vector3d up = (-Eigen::Vector3d::UnitY() + axis * axis.y()).normalized();
  const Eigen::Vector3f top = frame.toSection((centre + 150.0 * up).cast<float>());
  const float clock = CrossSectionFrame::clockDeg(top.x(), top.y());
  const double secondOrderDeg = std::tan(5.0 * std::numbers::pi / 180.0) *
                                std::sin(3.0 * std::numbers::pi / 180.0) * 180.0 / std::numbers::pi;
  CHECK(static_cast<double>(std::min(clock, 360.0f - clock)) < 1.1 * secondOrderDeg);
}

TEST_CASE("a backwards or degenerate axis is handled", "[map][frame]") {
  const Eigen::Vector3d centre(0.0, 0.0, 100.0);
  const CrossSectionFrame forward(centre, Eigen::Vector3d::UnitZ());
  const CrossSectionFrame backward(centre, -Eigen::Vector3d::UnitZ());
  const CrossSectionFrame zero(centre, Eigen::Vector3d::Zero());
  const Eigen::Vector3f point(30.0f, -40.0f, 110.0f);
  CHECK((forward.toSection(point) - backward.toSection(point)).norm() < 1e-4f);
  CHECK((forward.toSection(point) - zero.toSection(point)).norm() < 1e-4f);
}
