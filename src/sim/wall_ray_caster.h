#pragma once

// Exact ray casting against the simulated pipe: the elliptic reference wall plus the defects'
// height field, and the water surface.

#include <optional>

#include <Eigen/Core>

#include "pipescan/sim/pipe_model.h"
#include "wall_hit.h"

namespace pipescan::sim::detail {

/// First intersections of rays (pipe frame, unit direction, origin inside the pipe) with the
/// wall of `pipe` and its water, in double precision. Where a ray's bracket between the
/// innermost and outermost possible wall meets a defect's support, the wall residual
/// rho - r_ref - h is marched in steps finer than the narrowest defect edge there and refined by
/// Illinois to 1e-7 mm; elsewhere the closed form with the ellipse is exact. Keeps a reference to
/// `pipe`, which must outlive it. Immutable; thread-safe.
class WallRayCaster {
 public:
  explicit WallRayCaster(const PipeModel& pipe);

  const PipeModel& pipe() const { return pipe_; }

  /// The first hit of origin + t dir (Surface::None if the ray leaves the pipe).
  Hit cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;

  /// True when the ray's bracket [tLo, tHi] around the wall may meet a defect; sets the bracket
  /// and (if given) lowers `minEdgeMm` to the narrowest edge of the defects there.
  bool touchesDefects(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double& tLo,
                      double& tHi, double* minEdgeMm = nullptr) const;

  /// cast() with the bracket of touchesDefects() already known (`nearDefect` its result).
  Hit castBracketed(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, bool nearDefect,
                    double tLo, double tHi, double minEdgeMm) const;

  /// The exact wall hit of a ray that the bulk pass flagged as maybe meeting a defect; nullopt
  /// when its bracket misses every defect or the ray ends on the water (the bulk pass's
  /// reference-wall or water hit then stands).
  std::optional<Hit> castNearDefect(const Eigen::Vector3d& origin,
                                    const Eigen::Vector3d& dir) const;

  /// Completes a wall hit whose pointPipe is set: clock, inward normal (tilted by the height
  /// field's slopes), dominant defect and its weight.
  void finishWallHit(Hit& hit) const;

 private:
  // Larger root of the ray with the reference ellipse grown by `grow` mm (inf if none).
  double ellipseHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double grow) const;
  // Polar radius of `point` minus the exact wall radius there (< 0 inside the wall).
  double wallResidual(const Eigen::Vector3d& point, double& clockRad) const;
  // The first sign change of the wall residual in [tLo, tHi], refined; `t` if none.
  double marchToWall(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tLo,
                     double tHi, double minEdgeMm, double t) const;

  const PipeModel& pipe_;
  double sinPhi_;  // of the ellipse's major-axis clock
  double cosPhi_;
  std::optional<double> waterY_;
};

}  // namespace pipescan::sim::detail
