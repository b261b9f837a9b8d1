// The field check of a rig on laser points, with synthetic correspondences of known truth.
#include <random>
#include <string>

#include <catch2/catch.hpp>

#include "pipescan/calibration/rig_check.h"
#include "simulated_session.h"

using namespace pipescan;
using calibration::LaserCorrespondence;
using calibration::RigVerdict;

namespace {

// The product-like rig with its laser plane ~300 mm ahead, slightly tilted.
geometry::Rig rigWithLaser() {
  geometry::Rig rig = testing::productLikeRig();
  rig.laserPlane = geometry::Plane::fromCoefficients(0.01, -0.02, 1.0, -300.0);
  return rig;
}

// What the stereo pair of `truth` sees of the laser ring in a 300 mm pipe over `frames` frames
// (the robot wandering up to 20 mm off the pipe axis): 360 points per frame, each located with
// `sigmaPx` of noise per axis in each image.
std::vector<LaserCorrespondence> laserPoints(const geometry::Rig& truth, int frames, double sigmaPx,
                                             std::uint32_t seed = 1) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> wander(-20.0, 20.0);
  std::normal_distribution<double> noise(0.0, sigmaPx);
  const geometry::Plane& plane = *truth.laserPlane;
  std::vector<LaserCorrespondence> pairs;
  for (int frame = 0; frame < frames; ++frame) {
    Eigen::Vector3d centre(wander(random), wander(random), 0.0);
    centre.z() = -(plane.offset + plane.normal.x() * centre.x() + plane.normal.y() * centre.y()) /
                 plane.normal.z();
    for (const Eigen::Vector3d& point : testing::ringPointsMm(centre, plane.normal, 150.0, 360)) {
      LaserCorrespondence pair;
      pair.leftPx = truth.left.project(point) + Eigen::Vector2d(noise(random), noise(random));
      pair.rightPx = truth.right.project(truth.rightFromLeft * point) +
                     Eigen::Vector2d(noise(random), noise(random));
      pairs.push_back(pair);
    }
  }
  return pairs;
}

// `rig` with the right camera turned by the given angles (deg) about its own axes since it was
// calibrated.
geometry::Rig turnedRight(geometry::Rig rig, double yawDeg, double pitchDeg, double rollDeg) {
  rig.rightFromLeft.rotation =
      geometry::rotationFromYawPitchRoll(yawDeg, pitchDeg, rollDeg) * rig.rightFromLeft.rotation;
  return rig;
}

bool anyFindingContains(const calibration::RigCheckReport& report, const std::string& text) {
  for (const std::string& finding : report.findings) {
    if (finding.find(text) != std::string::npos) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("a rig that still describes the cameras holds", "[calibration][check]") {
  const geometry::Rig rig = rigWithLaser();
  const auto pairs = laserPoints(rig, 20, 0.2);
  const auto report = calibration::checkRig(rig, pairs);
  INFO(calibration::formatRigCheckReport(report));
  CHECK(report.verdict == RigVerdict::Holds);
  CHECK(report.findings.empty());
  CHECK(report.pointsUsed > 0.99 * pairs.size());
  // Row errors are the two images' noise: |N(0, 0.2 sqrt 2)| has median 0.19 px.
  CHECK(report.rowErrorMedianPx == Approx(0.674 * 0.2 * std::sqrt(2.0)).epsilon(0.1));
  CHECK(report.rowNoisePx == Approx(0.2 * std::sqrt(2.0)).epsilon(0.1));
  CHECK(report.systematicRowErrorPx < 0.5 * report.rowTolerancePx);
  // The tolerance follows from the diameter budget: 0.3 mm on a 300 mm ring at 300 mm is a
  // depth bias of 0.3 mm, i.e. 0.11 px of disparity here, plus the fit's own uncertainty.
  CHECK(report.depthToleranceMm == Approx(0.3).epsilon(0.05));
  CHECK(report.rowTolerancePx > 0.11);
  CHECK(report.rowTolerancePx < 0.2);
  // The plane's scatter is the point noise's, and the plane is the stored one.
  CHECK(report.planeRmsMm == Approx(report.planeExpectedRmsMm).epsilon(0.15));
  CHECK(report.laserPlane.normal.dot(rig.laserPlane->normal) > std::cos(0.05 * 3.14159 / 180.0));
  REQUIRE(report.storedPlaneOffsetMm);
  CHECK(std::abs(*report.storedPlaneOffsetMm) < 0.05);
  CHECK(report.ringDiameterMm == Approx(300.0).epsilon(0.01));
}

TEST_CASE("a right camera turned 0.2 degrees since calibration fails the check, saying how",
          "[calibration][check]") {
  const geometry::Rig physical = rigWithLaser();
  const auto pairs = laserPoints(physical, 20, 0.2);
  SECTION("about the baseline (pitch): rows shift by f * angle, ~2 px") {
    const auto report = calibration::checkRig(turnedRight(physical, 0.0, 0.2, 0.0), pairs);
    INFO(calibration::formatRigCheckReport(report));
    CHECK(report.verdict == RigVerdict::Fails);
    CHECK(anyFindingContains(report, "rows disagree"));
    CHECK(anyFindingContains(report, "recalibrate"));
    CHECK(report.systematicRowErrorPx > 1.5);
    CHECK(std::abs(report.apparentPitchDeg) == Approx(0.2).epsilon(0.1));
    CHECK(std::abs(report.apparentRollDeg) < 0.02);
  }
  SECTION("about the optical axis (roll): rows shift in proportion to x") {
    const auto report = calibration::checkRig(turnedRight(physical, 0.0, 0.0, 0.2), pairs);
    INFO(calibration::formatRigCheckReport(report));
    CHECK(report.verdict == RigVerdict::Fails);
    CHECK(anyFindingContains(report, "rows disagree"));
    CHECK(std::abs(report.apparentRollDeg) == Approx(0.2).epsilon(0.1));
    CHECK(std::abs(report.apparentPitchDeg) < 0.02);
  }
  SECTION("about the vertical (yaw): depths change, caught against the stored laser plane") {
    const auto report = calibration::checkRig(turnedRight(physical, 0.2, 0.0, 0.0), pairs);
    INFO(calibration::formatRigCheckReport(report));
    CHECK(report.verdict == RigVerdict::Fails);
    CHECK(anyFindingContains(report, "from the rig's laser plane"));
    // 0.2 deg is ~2 px of disparity on ~112 px: depths 1.7 % off, 5 mm at 300 mm.
    REQUIRE(report.storedPlaneOffsetMm);
    CHECK(std::abs(*report.storedPlaneOffsetMm) > 3.0);
  }
}

TEST_CASE("the row tolerance separates drifts that matter from those that do not",
          "[calibration][check]") {
  const geometry::Rig physical = rigWithLaser();
  const auto pairs = laserPoints(physical, 20, 0.2, 7);
  // 0.005 deg of pitch shifts rows by 0.05 px: less than the 0.11 px the diameters can take.
  CHECK(calibration::checkRig(turnedRight(physical, 0.0, 0.005, 0.0), pairs).verdict ==
        RigVerdict::Holds);
  // 0.03 deg: 0.29 px, over twice it.
  CHECK(calibration::checkRig(turnedRight(physical, 0.0, 0.03, 0.0), pairs).verdict ==
        RigVerdict::Fails);
  // A baseline 0.5 % longer than the rig's scales all depths by 0.5 % (1.5 mm at 300 mm).
  geometry::Rig longer = physical;
  longer.rightFromLeft.translation *= 1.005;
  const auto report = calibration::checkRig(longer, pairs);
  CHECK(report.verdict == RigVerdict::Fails);
  CHECK(anyFindingContains(report, "from the rig's laser plane"));
}

TEST_CASE("mismatched laser points do not fail a good rig, and too few points are inconclusive",
          "[calibration][check]") {
  const geometry::Rig rig = rigWithLaser();
  const auto correct = laserPoints(rig, 20, 0.2, 11);
  auto pairs = correct;
  // One pair in ten matched with the far side of the ring (a reflection, a wrong crossing).
  for (std::size_t i = 0; i < pairs.size(); i += 10) {
    pairs[i].rightPx = correct[(i / 360) * 360 + (i % 360 + 180) % 360].rightPx;
  }
  const auto report = calibration::checkRig(rig, pairs);
  INFO(calibration::formatRigCheckReport(report));
  CHECK(report.verdict == RigVerdict::Holds);
  // Those on the same row as their wrong partner cross the rows' check but not the plane's.
  const int rejected = report.pointsGiven - report.pointsUsed + report.planeOutliers;
  CHECK(rejected == Approx(pairs.size() / 10).epsilon(0.1));
  CHECK(report.planeRmsMm == Approx(report.planeExpectedRmsMm).epsilon(0.15));

  pairs.resize(30);
  const auto few = calibration::checkRig(rig, pairs);
  CHECK(few.verdict == RigVerdict::Inconclusive);
  CHECK(anyFindingContains(few, "only 30 usable laser points"));
  // One frame of a noisy stripe cannot resolve the 0.11 px the diameters need.
  const auto noisy = calibration::checkRig(rig, laserPoints(rig, 1, 0.5, 13));
  INFO(calibration::formatRigCheckReport(noisy));
  CHECK(noisy.verdict == RigVerdict::Inconclusive);
  CHECK(anyFindingContains(noisy, "more laser points"));
  // Without a stored laser plane the report says what it cannot see.
  geometry::Rig noPlane = rig;
  noPlane.laserPlane.reset();
  const std::string text =
      calibration::formatRigCheckReport(calibration::checkRig(noPlane, laserPoints(rig, 20, 0.2)));
  CHECK(text.find("rig check: the rig holds") == 0);
  CHECK(text.find("has no laser plane") != std::string::npos);
}
