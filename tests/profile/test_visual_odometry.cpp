// Visual odometry from the colour camera against the simulator's true rig poses: the wall's
// texture tracked between colour frames, depths from the wall's cylinder, the rig's motion
// solved and compared with the truth's.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "pipescan/profile/visual_odometry.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"

using namespace pipescan;

namespace {

// The true wall in the rig frame of `pipeFromRig`: the pipe's axis is the pipe frame's z axis.
profile::WallCylinder trueWall(const geometry::RigidTransform& pipeFromRig, double diameterMm) {
  const geometry::RigidTransform rigFromPipe = pipeFromRig.inverse();
  profile::WallCylinder wall;
  wall.pointMm = rigFromPipe * Eigen::Vector3d::Zero();
  wall.axis = rigFromPipe.rotation * Eigen::Vector3d::UnitZ();
  wall.radiusMm = diameterMm / 2.0;
  return wall;
}

struct PairErrors {
  std::vector<double> alongAxisErrorMm;
  std::vector<double> translationErrorMm;  // |measured - true| of the 3D step
  std::vector<double> directionErrorDeg;   // angle between measured and true step
  double travelDirectionErrorDeg = 0.0;    // of the steps' sum: the travel over the stretch
  int invalid = 0;
};

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

double maxAbs(const std::vector<double>& values) {
  double worst = 0.0;
  for (const double value : values) worst = std::max(worst, std::abs(value));
  return worst;
}

// `pairs` motions between colour frames `step` IR frames apart, from frame `first` on.
PairErrors trackAgainstTruth(sim::ScenarioParams params, int first, int pairs, int step) {
  params.frameCount = first + pairs * step + 1;
  sim::Simulator simulator(params);
  profile::VisualOdometry odometry(simulator.rig(), profile::VisualOdometryOptions{});
  PairErrors errors;
  Eigen::Vector3d measuredTravel = Eigen::Vector3d::Zero();
  Eigen::Vector3d trueTravel = Eigen::Vector3d::Zero();
  FrameSet frame;
  for (int k = 0; k <= pairs; ++k) {
    const std::int64_t index = first + static_cast<std::int64_t>(k) * step;
    simulator.render(index, frame);
    const sim::FrameTruth truth = simulator.truth(index);
    const profile::WallCylinder wall =
        trueWall(truth.pipeFromRigAtRgb, params.pipe.nominalDiameterMm);
    const profile::VisualMotion motion = odometry.addImage(frame.rgb, frame.rgbTimestampNs, wall);
    if (k == 0) {
      CHECK_FALSE(motion.valid);  // nothing to compare the first image with
      continue;
    }
    if (!motion.valid) {
      ++errors.invalid;
      continue;
    }
    const sim::FrameTruth before = simulator.truth(index - step);
    const geometry::RigidTransform fromFromTo =
        before.pipeFromRigAtRgb.inverse() * truth.pipeFromRigAtRgb;
    const Eigen::Vector3d trueStep = fromFromTo.translation;
    const Eigen::Vector3d axis =
        trueWall(before.pipeFromRigAtRgb, params.pipe.nominalDiameterMm).axis;
    errors.alongAxisErrorMm.push_back(motion.alongAxisMm - trueStep.dot(axis));
    errors.translationErrorMm.push_back((motion.translationMm - trueStep).norm());
    // The rig turns by hundredths of a degree between images: the steps add up in one frame.
    measuredTravel += motion.translationMm;
    trueTravel += trueStep;
    if (trueStep.norm() > 1.0) {
      const double cosine =
          std::clamp(motion.translationMm.normalized().dot(trueStep.normalized()), -1.0, 1.0);
      errors.directionErrorDeg.push_back(std::acos(cosine) * 180.0 / 3.141592653589793);
    }
  }
  const double cosine =
      std::clamp(measuredTravel.normalized().dot(trueTravel.normalized()), -1.0, 1.0);
  errors.travelDirectionErrorDeg = std::acos(cosine) * 180.0 / 3.141592653589793;
  return errors;
}

}  // namespace

TEST_CASE("A ray from inside the wall meets it at the cylinder's radius", "[visual_odometry]") {
  profile::WallCylinder wall;
  wall.pointMm = {10.0, -5.0, 0.0};
  wall.axis = Eigen::Vector3d(0.02, 0.01, 1.0).normalized();
  wall.radiusMm = 150.0;
  for (const Eigen::Vector3d& direction :
       {Eigen::Vector3d(1.0, 0.0, 1.0), Eigen::Vector3d(-0.3, 0.8, 2.0),
        Eigen::Vector3d(0.0, -1.0, 0.1)}) {
    const Eigen::Vector3d origin(3.0, 4.0, 20.0);
    const double depth = profile::rayCylinderDepth(origin, direction, wall);
    REQUIRE(depth > 0.0);
    const Eigen::Vector3d onWall = origin + depth * direction - wall.pointMm;
    CHECK((onWall - onWall.dot(wall.axis) * wall.axis).norm() == Approx(150.0).epsilon(1e-9));
  }
  // Along the axis it never meets the wall; from outside the wall there is no inside depth.
  CHECK(profile::rayCylinderDepth({0.0, 0.0, 0.0}, wall.axis, wall) < 0.0);
  CHECK(profile::rayCylinderDepth({400.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, wall) < 0.0);
}

TEST_CASE(
    "Visual odometry measures the rig's travel between colour frames to a few hundredths "
    "of a millimetre, and its direction",
    "[visual_odometry]") {
  // Two seeds (texture, vibration, noise), two speeds and side-slip up to 2 degrees: the wall's
  // texture alone, the depths from the true wall.
  struct Case {
    std::uint64_t seed;
    double speedMmPerS;
    int first;
  };
  for (const Case& c : {Case{3, 50.0, 0}, Case{11, 30.0, 150}}) {
    sim::ScenarioParams params = sim::makeScenario("slip_5m");
    params.seed = c.seed;
    params.motion.speedMmPerS = c.speedMmPerS;
    params.motion.stops.clear();
    params.motion.reversals.clear();
    params.motion.sideSlipPeriodMm = 400.0;  // the path turns within the few frames rendered
    const PairErrors errors = trackAgainstTruth(params, c.first, 12, 2);
    INFO("seed " << c.seed << ", " << c.speedMmPerS << " mm/s: invalid " << errors.invalid
                 << ", along-axis error median " << median(errors.alongAxisErrorMm) << " mm, max "
                 << maxAbs(errors.alongAxisErrorMm) << " mm; 3D step error max "
                 << maxAbs(errors.translationErrorMm) << " mm; direction error median "
                 << median(errors.directionErrorDeg) << " deg, of the travel "
                 << errors.travelDirectionErrorDeg << " deg");
    CHECK(errors.invalid == 0);
    CHECK(maxAbs(errors.alongAxisErrorMm) < 0.05);
    CHECK(maxAbs(errors.translationErrorMm) < 0.2);
    // A single 2-3 mm step's direction is noisy (0.05 mm across it is a degree); the travel
    // over 12 steps (the side-slip to within a fraction of its 2 degrees) is not.
    CHECK(median(errors.directionErrorDeg) < 3.0);
    CHECK(errors.travelDirectionErrorDeg < 0.5);
  }
}

TEST_CASE("Visual odometry reports no motion for a first image, a wrong image or time going back",
          "[visual_odometry]") {
  const sim::ScenarioParams params = sim::makeScenario("clean_300");
  sim::Simulator simulator(params);
  profile::VisualOdometry odometry(simulator.rig(), profile::VisualOdometryOptions{});
  FrameSet frame;
  simulator.render(0, frame);
  const profile::WallCylinder wall = trueWall(simulator.truth(0).pipeFromRig, 300.0);
  CHECK_FALSE(odometry.addImage(frame.rgb, frame.rgbTimestampNs, wall).valid);
  const cv::Mat grey(frame.rgb.rows, frame.rgb.cols, CV_8UC1, cv::Scalar(100));
  CHECK_FALSE(odometry.addImage(grey, frame.rgbTimestampNs + 1, wall).valid);
  CHECK_FALSE(odometry.addImage(frame.rgb, frame.rgbTimestampNs + 2, wall).valid);  // reset
  CHECK_FALSE(odometry.addImage(frame.rgb, frame.rgbTimestampNs + 1, wall).valid);  // back
  simulator.render(3, frame);
  CHECK(odometry.addImage(frame.rgb, frame.rgbTimestampNs, wall).valid);
}
