#pragma once

#include <cstdint>
#include <vector>

#include "pipescan/geometry/rigid_transform.h"
#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim {

/// Orientation of the rig relative to the pipe at one point of the path, degrees
/// (pipe_from_rig rotation = geometry::rotationFromYawPitchRoll(yawDeg, pitchDeg, rollDeg)).
struct Attitude {
  double yawDeg = 0.0;
  double pitchDeg = 0.0;
  double rollDeg = 0.0;
};

/// The crawler's kinematics: rolling along its body axis, the heading a slow drift around its
/// initial value (MotionParams), the path turned from the heading by the side-slip angle
/// (horizontally). The pose is a pure function of the path length s (mm travelled along the
/// path since the start, less any backing up), so frames can be asked for in any order; time
/// (stops, reversals, vibration) is added by the Simulator. Immutable after construction;
/// thread-safe.
class RobotTrajectory {
 public:
  /// `encoderMmPerCount` > 0; `seed` drives the wheel-slip noise; positions are tabulated up
  /// to `tabulatedPathMm` (further ones are integrated on demand, just slower).
  RobotTrajectory(const MotionParams& motion, double encoderMmPerCount, std::uint64_t seed,
                  double tabulatedPathMm);

  /// Heading at path length `pathMm`.
  Attitude attitude(double pathMm) const;
  /// pipe_from_rig at path length `pathMm`: X_pipe = R X_rig + t.
  geometry::RigidTransform pipeFromRig(double pathMm) const;
  /// The signed cumulative encoder count at path length `pathMm`: floor((odometer(s) +
  /// slip(s)) / mm per count), slip the wheel-slip random walk (0 without slip noise).
  std::int64_t encoderCounts(double pathMm) const;
  /// The wheel-slip error of the encoder's distance at `pathMm`, mm.
  double slipMm(double pathMm) const;
  /// The distance the wheel has rolled at path length `pathMm`: s plus the over-read of every
  /// slip stretch passed (s itself without stretches), mm.
  double odometerMm(double pathMm) const;
  /// The over-read of the slip stretch at `pathMm` (0 outside every stretch).
  double overReadAt(double pathMm) const;
  /// Side-slip angle at `pathMm`: the path heads this far right of the body axis, degrees.
  double sideSlipDeg(double pathMm) const;

 private:
  Eigen::Vector3d forward(double pathMm) const;
  Eigen::Vector3d integrate(double fromMm, const Eigen::Vector3d& from, double toMm) const;

  MotionParams motion_;
  double mmPerCount_;
  std::uint64_t seed_;
  std::vector<Eigen::Vector3d> knots_;  // rig origin in the pipe frame every kKnotMm of path
};

}  // namespace pipescan::sim
