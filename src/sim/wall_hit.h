#pragma once

// What a simulated camera ray meets first: plain data shared by the ray casters and the sensor
// models.

#include <cmath>
#include <numbers>

#include <Eigen/Core>

namespace pipescan::sim::detail {

/// The surface a ray ends on.
enum class Surface { None, Wall, Water, Debris };

/// A ray's first intersection (pipe frame). Plain value type.
struct Hit {
  Surface surface = Surface::None;
  double t = 0.0;  ///< Distance along the unit ray, mm.
  Eigen::Vector3d pointPipe = Eigen::Vector3d::Zero();
  Eigen::Vector3d normalPipe = Eigen::Vector3d::Zero();  ///< Unit, pointing into the pipe.
  double clockRad = 0.0;                                 ///< atan2(x, -y) of the point.
  int dominantDefect = -1;    ///< Index of the defect shaping the wall there, or -1.
  double defectWeight = 0.0;  ///< |deviation / peak| of the dominant defect, <= 1.
};

/// A clock angle in radians as turns in [0, 1): the wall textures' coordinate.
inline double clockTurns(double clockRad) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double turns = clockRad / kTwoPi;
  turns -= std::floor(turns);
  return turns;
}

}  // namespace pipescan::sim::detail
