#include <cmath>
#include <numbers>

#include <catch2/catch.hpp>

#include "pipescan/sim/robot_trajectory.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"

using namespace pipescan;
using namespace pipescan::sim;

namespace {
constexpr double kRadPerDeg = std::numbers::pi / 180.0;
}

TEST_CASE("the crawler drives along its body axis: offsets change at tan(yaw), tan(pitch)",
          "[sim][motion]") {
  MotionParams motion;
  motion.offsetRightMm = 5.0;
  motion.offsetDownMm = -3.0;
  motion.yawDeg = 3.0;
  motion.pitchDeg = -2.0;
  motion.rollDeg = 10.0;
  const RobotTrajectory trajectory(motion, 0.05, 1, 1000.0);
  const geometry::RigidTransform start = trajectory.pipeFromRig(0.0);
  const geometry::RigidTransform later = trajectory.pipeFromRig(400.0);
  const Eigen::Vector3d moved = later.translation - start.translation;
  CHECK(moved.norm() == Approx(400.0).epsilon(1e-12));
  CHECK(moved.x() / moved.z() == Approx(std::tan(3.0 * kRadPerDeg)).epsilon(1e-9));
  // + pitch heads up (-y): pitch -2 deg heads down.
  CHECK(moved.y() / std::hypot(moved.x(), moved.z()) ==
        Approx(std::tan(2.0 * kRadPerDeg)).epsilon(1e-9));
  // The displacement is the rig's own z axis; roll does not change it.
  CHECK((moved / 400.0 - later.rotation.col(2)).norm() < 1e-12);
  CHECK(start.translation.x() == 5.0);
  CHECK(start.translation.y() == -3.0);
}

TEST_CASE("with steering drift the path stays tangent to the body axis", "[sim][motion]") {
  MotionParams motion;
  motion.yawDeg = 1.0;
  motion.yawDriftDeg = 1.5;
  motion.yawDriftPeriodMm = 600.0;
  motion.pitchDriftDeg = 0.7;
  motion.pitchDriftPeriodMm = 900.0;
  const RobotTrajectory trajectory(motion, 0.05, 1, 500.0);
  for (double s : {50.0, 333.0, 480.0, 750.0}) {  // the last beyond the tabulated range
    const double h = 0.01;
    const Eigen::Vector3d velocity =
        (trajectory.pipeFromRig(s + h).translation - trajectory.pipeFromRig(s - h).translation) /
        (2 * h);
    CHECK((velocity - trajectory.pipeFromRig(s).rotation.col(2)).norm() < 1e-6);
    CHECK(trajectory.attitude(s).yawDeg ==
          Approx(1.0 + 1.5 * std::sin(2 * std::numbers::pi * s / 600.0)));
  }
}

TEST_CASE("encoder counts and timestamps follow the path", "[sim][motion]") {
  const ScenarioParams params = makeScenario("clean_300");
  const Simulator simulator(params);
  const double mmPerCount = simulator.rig().mmPerCount();
  CHECK(mmPerCount == Approx(std::numbers::pi * 70.0 / 4096.0));
  for (std::int64_t frame : {0, 1, 29, 150, 299}) {
    const FrameTruth truth = simulator.truth(frame);
    // 30 mm/s at 30 fps: 1 mm per frame.
    CHECK(truth.pathMm == Approx(static_cast<double>(frame)).margin(1e-12));
    CHECK(truth.timestampNs == std::llround(static_cast<double>(frame) * 1e9 / 30.0));
    const double exact = truth.pathMm / mmPerCount;
    CHECK(static_cast<double>(truth.encoderCounts) <= exact + 1e-9);
    CHECK(static_cast<double>(truth.encoderCounts) > exact - 1.0);
    // The robot sits on the axis without tilt: the ring moves exactly with the path.
    CHECK(truth.distanceMm == Approx(truth.pathMm).margin(1e-9));
  }
}

TEST_CASE("the truth's ring centre lies on the true laser plane and the pipe axis",
          "[sim][motion]") {
  const Simulator simulator(makeScenario("tilted_oval_300"));
  for (std::int64_t frame : {0, 120, 299}) {
    const FrameTruth truth = simulator.truth(frame);
    const Eigen::Vector3d centreInRig =
        truth.pipeFromRig.inverse() * Eigen::Vector3d(0.0, 0.0, truth.ringAxialMm);
    CHECK(std::abs(simulator.truePlaneInRig().signedDistance(centreInRig)) < 1e-9);
  }
}

TEST_CASE("wheel slip is a random walk of the stated size", "[sim][motion]") {
  MotionParams motion;
  motion.slipNoiseMmPerSqrtM = 2.0;
  // RMS over 400 seeds of the error after 1 m: 2 mm; the RMS of 400 samples is within 4 of its
  // standard errors (1 / sqrt(2 * 400) = 3.5 %) of that.
  double sum = 0.0;
  constexpr int kSeeds = 400;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const RobotTrajectory trajectory(motion, 0.05, static_cast<std::uint64_t>(seed), 0.0);
    const double slip = trajectory.slipMm(1000.0);
    sum += slip * slip;
  }
  CHECK(std::sqrt(sum / kSeeds) == Approx(2.0).epsilon(0.14));
  const RobotTrajectory noSlip(MotionParams{}, 0.05, 1, 0.0);
  CHECK(noSlip.slipMm(1000.0) == 0.0);
  CHECK(noSlip.encoderCounts(1000.0) == 20000);
}
