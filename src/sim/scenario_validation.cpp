#include "scenario_validation.h"

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "frame_schedule.h"
#include "pipescan/common/input_error.h"

namespace pipescan::sim::detail {

namespace {

std::string fmt(double value) {
  return std::to_string(value);
}

void require(bool ok, const std::string& message) {
  if (!ok) throw InputError(message);
}

}  // namespace

void validateScenario(const ScenarioParams& p) {
  require(p.fps > 0.0 && std::isfinite(p.fps), "fps must be > 0, got " + fmt(p.fps));
  require(p.frameCount >= 1, "frames must be >= 1, got " + std::to_string(p.frameCount));
  require(p.motion.speedMmPerS > 0.0, "motion.speed_mm_s must be > 0");
  require(p.rig.encoderCountsPerRev > 0 && p.rig.wheelCircumferenceMm > 0.0,
          "rig: encoder_counts_per_rev and wheel_circumference_mm must be > 0");
  const ImagingParams& im = p.imaging;
  require(im.laserSigmaMm > 0.0, "imaging.laser_sigma_mm must be > 0");
  require(im.laserPeakMaxDn >= im.laserPeakMinDn && im.laserPeakMinDn >= 0.0,
          "imaging: need 0 <= laser_peak_min_dn <= laser_peak_max_dn, got " +
              fmt(im.laserPeakMinDn) + " and " + fmt(im.laserPeakMaxDn));
  require(im.supersample >= 1 && im.supersample <= 4,
          "imaging.supersample must be in [1, 4], got " + std::to_string(im.supersample));
  require(im.blurSigmaPx >= 0.0 && im.blurSigmaPx <= 5.0,
          "imaging.blur_sigma_px must be in [0, 5]");
  require(im.rgbBlurSigmaPx >= 0.0 && im.rgbBlurSigmaPx <= 5.0,
          "imaging.rgb_blur_sigma_px must be in [0, 5]");
  require(im.readNoiseDn >= 0.0 && im.gainDnPerElectron >= 0.0 && im.rgbReadNoiseDn >= 0.0 &&
              im.rgbGainDnPerElectron >= 0.0,
          "imaging: noise parameters must be >= 0");
  const double normal = p.laser.planeInRig.normal.norm();
  require(std::abs(normal - 1.0) < 1e-6, "laser.plane must have a unit normal");
  require(std::abs(p.laser.planeInRig.signedDistance(p.laser.emitterInRigMm)) < 1e-3,
          "laser.emitter_mm must lie on laser.plane (distance " +
              fmt(p.laser.planeInRig.signedDistance(p.laser.emitterInRigMm)) + " mm)");
  require(p.harsh.ghostRelativeIntensity >= 0.0, "harsh.ghost_relative_intensity must be >= 0");
}

void checkRigClearance(const ScenarioParams& params, const PipeModel& pipe,
                       const RobotTrajectory& trajectory,
                       const std::vector<Eigen::Vector3d>& pointsInRigMm) {
  const double r0 =
      pipe.nominalRadiusMm() * (1.0 - pipe.ovalityPct() / 100.0) - pipe.maxProtrusionMm();
  const std::optional<double> waterY = pipe.waterSurfaceYMm();
  for (std::int64_t frame : {std::int64_t{0}, params.frameCount - 1}) {
    const geometry::RigidTransform pose = trajectory.pipeFromRig(pathMmAtFrame(params, frame));
    for (const Eigen::Vector3d& local : pointsInRigMm) {
      const Eigen::Vector3d at = pose * local;
      if (std::hypot(at.x(), at.y()) > 0.8 * r0) {
        throw InputError("motion: at frame " + std::to_string(frame) + " the rig reaches " +
                         fmt(std::hypot(at.x(), at.y())) +
                         " mm from the axis, outside 80 % of the pipe's inner radius " + fmt(r0));
      }
      if (waterY && at.y() > *waterY - 5.0) {
        throw InputError("harsh.water_depth_mm: the water surface reaches the rig at frame " +
                         std::to_string(frame));
      }
    }
  }
}

}  // namespace pipescan::sim::detail
