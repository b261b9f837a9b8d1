#include "pipescan/sim/robot_trajectory.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "counter_rng.h"

namespace pipescan::sim {

namespace {

constexpr double kKnotMm = 16.0;      // tabulation step of the integrated path
constexpr double kStepMm = 1.0;       // Simpson sub-step between knots (error ~1e-12 mm)
constexpr double kSlipStepMm = 10.0;  // wheel-slip random walk: one increment per 10 mm
constexpr double kRadPerDeg = std::numbers::pi / 180.0;

double drift(double amplitudeDeg, double periodMm, double pathMm) {
  if (amplitudeDeg == 0.0 || !(periodMm > 0.0)) return 0.0;
  return amplitudeDeg * std::sin(2.0 * std::numbers::pi * pathMm / periodMm);
}

}  // namespace

RobotTrajectory::RobotTrajectory(const MotionParams& motion, double encoderMmPerCount,
                                 std::uint64_t seed, double tabulatedPathMm)
    : motion_(motion), mmPerCount_(encoderMmPerCount), seed_(seed) {
  const auto knots = static_cast<std::size_t>(std::max(0.0, tabulatedPathMm) / kKnotMm) + 2;
  knots_.reserve(knots);
  knots_.emplace_back(motion.offsetRightMm, motion.offsetDownMm, 0.0);
  for (std::size_t k = 1; k < knots; ++k) {
    const double from = kKnotMm * static_cast<double>(k - 1);
    knots_.push_back(integrate(from, knots_.back(), from + kKnotMm));
  }
}

Attitude RobotTrajectory::attitude(double pathMm) const {
  return {motion_.yawDeg + drift(motion_.yawDriftDeg, motion_.yawDriftPeriodMm, pathMm),
          motion_.pitchDeg + drift(motion_.pitchDriftDeg, motion_.pitchDriftPeriodMm, pathMm),
          motion_.rollDeg + drift(motion_.rollDriftDeg, motion_.rollDriftPeriodMm, pathMm)};
}

Eigen::Vector3d RobotTrajectory::forward(double pathMm) const {
  // R e_z with R = Ry(yaw) Rx(pitch) Rz(roll): roll does not move the body axis. Side-slip
  // turns the path further about the pipe's vertical (it slides across the invert).
  const Attitude a = attitude(pathMm);
  double yaw = a.yawDeg * kRadPerDeg;
  if (motion_.sideSlipDeg != 0.0) yaw += sideSlipDeg(pathMm) * kRadPerDeg;
  const double pitch = a.pitchDeg * kRadPerDeg;
  return {std::sin(yaw) * std::cos(pitch), -std::sin(pitch), std::cos(yaw) * std::cos(pitch)};
}

Eigen::Vector3d RobotTrajectory::integrate(double fromMm, const Eigen::Vector3d& from,
                                           double toMm) const {
  // Composite Simpson on d(position)/ds = forward(s). Without drift forward is constant.
  const double length = toMm - fromMm;
  if (length == 0.0) return from;
  if (motion_.yawDriftDeg == 0.0 && motion_.pitchDriftDeg == 0.0 && motion_.sideSlipDeg == 0.0) {
    return from + length * forward(fromMm);
  }
  int steps = static_cast<int>(std::ceil(std::abs(length) / kStepMm));
  if (steps % 2 == 1) ++steps;
  const double h = length / steps;
  Eigen::Vector3d sum = forward(fromMm) + forward(toMm);
  for (int i = 1; i < steps; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * forward(fromMm + i * h);
  return from + sum * (h / 3.0);
}

geometry::RigidTransform RobotTrajectory::pipeFromRig(double pathMm) const {
  const Attitude a = attitude(pathMm);
  geometry::RigidTransform pose;
  pose.rotation = geometry::rotationFromYawPitchRoll(a.yawDeg, a.pitchDeg, a.rollDeg);
  const double clamped = std::max(0.0, pathMm);
  std::size_t knot = static_cast<std::size_t>(clamped / kKnotMm);
  if (knot >= knots_.size()) knot = knots_.size() - 1;
  const double knotMm = kKnotMm * static_cast<double>(knot);
  pose.translation = integrate(knotMm, knots_[knot], pathMm);
  return pose;
}

double RobotTrajectory::slipMm(double pathMm) const {
  if (!(motion_.slipNoiseMmPerSqrtM > 0.0) || !(pathMm > 0.0)) return 0.0;
  const double stepSigma = motion_.slipNoiseMmPerSqrtM * std::sqrt(kSlipStepMm / 1000.0);
  const auto whole = static_cast<std::int64_t>(pathMm / kSlipStepMm);
  double walk = 0.0;
  double next = 0.0;
  for (std::int64_t k = 0; k <= whole; ++k) {
    const double u =
        detail::unitFromHash(detail::streamKey(seed_, 0x511Full, static_cast<std::uint64_t>(k)));
    const double increment =
        stepSigma * detail::normalQuantile(std::min(std::max(u, 1e-12), 1.0 - 1e-12));
    if (k < whole) {
      walk += increment;
    } else {
      next = increment;
    }
  }
  const double fraction = pathMm / kSlipStepMm - static_cast<double>(whole);
  return walk + fraction * next;
}

double RobotTrajectory::odometerMm(double pathMm) const {
  // The over-read is a function of where the wheels are, so the odometer is too: backing up
  // through a stretch unwinds what driving through it added.
  double odometer = pathMm;
  for (const SlipStretch& stretch : motion_.slipStretches) {
    const double inside = std::clamp(pathMm, stretch.fromMm, stretch.toMm) - stretch.fromMm;
    odometer += stretch.overRead * inside;
  }
  return odometer;
}

double RobotTrajectory::overReadAt(double pathMm) const {
  for (const SlipStretch& stretch : motion_.slipStretches) {
    if (pathMm >= stretch.fromMm && pathMm < stretch.toMm) return stretch.overRead;
  }
  return 0.0;
}

double RobotTrajectory::sideSlipDeg(double pathMm) const {
  return drift(motion_.sideSlipDeg, motion_.sideSlipPeriodMm, pathMm);
}

std::int64_t RobotTrajectory::encoderCounts(double pathMm) const {
  return static_cast<std::int64_t>(std::floor((odometerMm(pathMm) + slipMm(pathMm)) / mmPerCount_));
}

}  // namespace pipescan::sim
