#pragma once

// When each camera exposes and where the rig is at that instant: the drive programme (stops,
// reversals), the kinematics along the path, the vibration, the cameras' timing.

#include <cstdint>
#include <optional>

#include "motion_timeline.h"
#include "pipescan/geometry/rigid_transform.h"
#include "pipescan/sim/robot_trajectory.h"
#include "pipescan/sim/scenario_params.h"
#include "vibration.h"

namespace pipescan::sim::detail {

/// One camera's exposure. Plain value type.
struct Exposure {
  std::int64_t timestampNs = 0;  ///< Monotonic ns since frame 0.
  double timeS = 0.0;
  double pathMm = 0.0;                   ///< True path length then.
  double speedMmPerS = 0.0;              ///< Signed speed along the path then.
  geometry::RigidTransform pipeFromRig;  ///< Including the vibration.
  Attitude attitude;                     ///< pipeFromRig.rotation as yaw, pitch, roll.
};

/// Yaw, pitch and roll (degrees) of a rotation R = Ry(yaw) Rx(pitch) Rz(roll)
/// (geometry::rotationFromYawPitchRoll), pitch in [-90, 90].
Attitude attitudeOf(const Eigen::Matrix3d& rotation);

/// The cameras' exposures of a scenario. Keeps references to `params` and `trajectory`, which
/// must outlive it. Frame k's left exposure is at k / fps; without stops, reversals, vibration
/// and timing offsets every exposure of frame k is at the path speed x k / fps (as before these
/// effects existed, bit for bit). Immutable; thread-safe.
class CrawlerClock {
 public:
  CrawlerClock(const ScenarioParams& params, const RobotTrajectory& trajectory);

  /// The left IR camera's exposure of frame `frame`: the frame set's time and pose.
  Exposure left(std::int64_t frame) const;
  /// The right IR camera's exposure (timing.right_offset_ms after the left).
  Exposure right(std::int64_t frame) const;
  /// The colour camera's frame that set `frame` carries (the newest not carried before), or
  /// nullopt when it carries none. Without timing.rgb_fps: `frame` itself.
  std::optional<std::int64_t> colourFrame(std::int64_t frame) const;
  /// The colour camera's exposure of its own frame `colourFrame`.
  Exposure colour(std::int64_t colourFrame) const;
  /// Path length at frame `frame`'s left exposure.
  double pathMmAtFrame(std::int64_t frame) const;
  const MotionTimeline& timeline() const { return timeline_; }
  /// Timestamp (ns) of the colour camera's frame `colourFrame` (timing.rgb_fps > 0).
  std::int64_t colourTimestampNs(std::int64_t colourFrame) const;

 private:
  // The exposure at frame / fps + offsetS (timestamp given), the pose with the vibration.
  Exposure at(std::int64_t frame, double offsetS, std::int64_t timestampNs) const;
  Exposure atTime(double timeS, std::int64_t timestampNs) const;
  Exposure finish(Exposure exposure) const;
  // The newest colour frame exposed at or before `timestampNs` (-1: none yet).
  std::int64_t newestColourFrame(std::int64_t timestampNs) const;

  const ScenarioParams& params_;
  const RobotTrajectory& trajectory_;
  MotionTimeline timeline_;
  Vibration vibration_;
};

}  // namespace pipescan::sim::detail
