#pragma once

#include <optional>

#include <Eigen/Core>

namespace pipescan::geometry {

/// A plane n.X + d = 0 with unit normal n (FORMAT.md `laser_plane`). Plain value type.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< Unit normal.
  double offset = 0.0;                                ///< d in n.X + d = 0, mm.

  /// Signed distance (mm) of `point` from the plane, positive on the side the normal points to.
  double signedDistance(const Eigen::Vector3d& point) const { return normal.dot(point) + offset; }

  /// Parameter t > 0 where origin + t * direction meets the plane; nullopt when the ray is
  /// parallel to it (|cos| < 1e-9) or the plane lies behind the origin.
  std::optional<double> intersectRay(const Eigen::Vector3d& origin,
                                     const Eigen::Vector3d& direction) const {
    const double cosine = normal.dot(direction);
    if (cosine > -1e-9 && cosine < 1e-9) return std::nullopt;
    const double t = -signedDistance(origin) / cosine;
    if (!(t > 0.0)) return std::nullopt;
    return t;
  }

  /// The same plane with a unit normal; `normal` must be non-zero.
  static Plane fromCoefficients(double a, double b, double c, double d) {
    const Eigen::Vector3d n(a, b, c);
    const double norm = n.norm();
    return {n / norm, d / norm};
  }
};

}  // namespace pipescan::geometry
