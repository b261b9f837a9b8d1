#include <catch2/catch.hpp>
#include <opencv2/calib3d.hpp>

#include "pipescan/geometry/rigid_transform.h"
#include "pipescan/geometry/stereo_rectification.h"

using namespace pipescan::geometry;

namespace {

Rig stereoRig() {
  Rig rig;
  CameraModel camera;
  camera.widthPx = 1280;
  camera.heightPx = 720;
  camera.fx = camera.fy = 560.0;
  camera.cx = 640.0;
  camera.cy = 360.0;
  camera.distortion = {-0.25, 0.07, 0.0, 0.0, 0.0};
  rig.left = camera;
  camera.cx = 636.0;
  camera.cy = 362.0;
  camera.distortion = {-0.26, 0.08, 0.0003, 0.0, 0.0};
  rig.right = camera;
  rig.rgb = camera;
  rig.rightFromLeft.rotation = rotationFromYawPitchRoll(-0.8, 0.3, 0.2);
  rig.rightFromLeft.translation = {-60.0, 0.4, 0.3};
  rig.encoderCountsPerRev = 4000;
  rig.wheelCircumferenceMm = 200.0;
  return rig;
}

}  // namespace

TEST_CASE("a point projected into both cameras triangulates back", "[geometry][stereo]") {
  const Rig rig = stereoRig();
  const StereoRectification rectification(rig);
  CHECK(rectification.baselineMm() == Approx(rig.baselineMm()).epsilon(1e-9));
  for (const Eigen::Vector3d& point :
       {Eigen::Vector3d(120.0, -80.0, 300.0), Eigen::Vector3d(-140.0, 30.0, 260.0),
        Eigen::Vector3d(10.0, 150.0, 310.0)}) {
    const Eigen::Vector2d leftPixel = rig.left.project(point);
    const Eigen::Vector2d rightPixel = rig.right.project(rig.rightFromLeft * point);
    const Eigen::Vector2d leftRect = rectification.rectifyLeft(*rig.left.unproject(leftPixel));
    const Eigen::Vector2d rightRect = rectification.rectifyRight(*rig.right.unproject(rightPixel));
    // Rectification puts corresponding points on the same row.
    CHECK(leftRect.y() == Approx(rightRect.y()).margin(1e-6));
    const double disparity = rectification.disparity(leftRect.x(), rightRect.x());
    const Eigen::Vector3d back = rectification.triangulate(leftRect, disparity);
    CHECK((back - point).norm() < 1e-6);
    const Eigen::Vector3d projected = rectification.projectToRectified(point);
    CHECK(projected.x() == Approx(leftRect.x()).margin(1e-6));
    CHECK(projected.z() == Approx(disparity).margin(1e-6));
    const Eigen::Vector2d rightNormalized = rectification.unrectifyRight(rightRect);
    CHECK((rig.right.normalizedToPixel(rig.right.distort(rightNormalized)) - rightPixel).norm() <
          1e-6);
  }
}

TEST_CASE("yaw/pitch/roll rotations follow the camera convention", "[geometry]") {
  const Eigen::Vector3d forward = Eigen::Vector3d::UnitZ();
  CHECK((rotationFromYawPitchRoll(10.0, 0.0, 0.0) * forward).x() > 0.0);
  CHECK((rotationFromYawPitchRoll(0.0, 10.0, 0.0) * forward).y() < 0.0);
  CHECK(isRotation(rotationFromYawPitchRoll(3.0, -4.0, 17.0)));
  Eigen::Matrix3d notRotation = Eigen::Matrix3d::Identity();
  notRotation(0, 0) = -1.0;
  CHECK_FALSE(isRotation(notRotation));
}
