// Calibration of a simulated workshop session against the rig it was rendered through.
#include <cmath>
#include <optional>
#include <random>
#include <string>

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include "pipescan/calibration/calibration_report.h"
#include "pipescan/calibration/rig_calibration.h"
#include "pipescan/geometry/stereo_rectification.h"
#include "simulated_session.h"

using namespace pipescan;
using calibration::CameraCalibration;
using calibration::CameraRole;
using calibration::ViewStatus;
using testing::CaptureKind;
using testing::workshopSession;

namespace {

// Issue 7's accuracy targets.
constexpr double kFocalTolerance = 0.002;  // 0.2 %
constexpr double kPrincipalPointTolerancePx = 1.0;
constexpr double kBaselineToleranceMm = 0.1;
constexpr double kDiameterToleranceMm = 0.3;

const geometry::CameraModel& trueCamera(const geometry::Rig& rig, CameraRole role) {
  return role == CameraRole::Left ? rig.left : role == CameraRole::Right ? rig.right : rig.rgb;
}

// Largest distance between where the true camera and `model` put the same ray, over the part of
// the image that the corners of at least `minViews` views used by `recovered` reached (pixels
// within 20 px of one of their corners), px. A small turn of the camera frame trades against the
// principal point and is absorbed by the board poses (and the pair's R), so the rays are compared
// after the best such turn.
double worstModelErrorNearCornersPx(const testing::SimulatedSession& session,
                                    const CameraCalibration& recovered,
                                    const geometry::CameraModel& model, int minViews) {
  const geometry::CameraModel& truth = trueCamera(session.truth, recovered.role);
  cv::Mat viewsNear = cv::Mat::zeros(truth.heightPx, truth.widthPx, CV_8UC1);
  for (std::size_t i = 0; i < session.captures.size(); ++i) {
    if (recovered.views[i].status != ViewStatus::Used) continue;
    cv::Mat nearThisView = cv::Mat::zeros(truth.heightPx, truth.widthPx, CV_8UC1);
    for (const Eigen::Vector2d& corner : session.captures[i].of(recovered.role)->cornersPx) {
      cv::circle(nearThisView,
                 cv::Point(static_cast<int>(corner.x()), static_cast<int>(corner.y())), 20, 1,
                 cv::FILLED);
    }
    viewsNear += nearThisView;
  }
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> rays;
  for (int v = 0; v < truth.heightPx; v += 4) {
    for (int u = 0; u < truth.widthPx; u += 4) {
      if (viewsNear.at<std::uint8_t>(v, u) < minViews) continue;
      const auto ray = truth.unproject({u, v});
      REQUIRE(ray);
      pixels.emplace_back(u, v);
      rays.emplace_back(ray->x(), ray->y(), 1.0);
    }
  }
  const auto errorsAfter = [&](const Eigen::Matrix3d& turn) {
    Eigen::VectorXd errors(2 * static_cast<Eigen::Index>(pixels.size()));
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      const Eigen::Vector2d e = model.project(turn * rays[i]) - pixels[i];
      errors.segment<2>(2 * static_cast<Eigen::Index>(i)) = e;
    }
    return errors;
  };
  // Gauss-Newton on the turn's three small angles, with a numerical Jacobian.
  Eigen::Matrix3d turn = Eigen::Matrix3d::Identity();
  for (int iteration = 0; iteration < 4; ++iteration) {
    const Eigen::VectorXd errors = errorsAfter(turn);
    Eigen::MatrixXd jacobian(errors.size(), 3);
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Matrix3d nudged =
          Eigen::AngleAxisd(1e-6, Eigen::Vector3d::Unit(axis)).toRotationMatrix() * turn;
      jacobian.col(axis) = (errorsAfter(nudged) - errors) / 1e-6;
    }
    const Eigen::Vector3d step = jacobian.colPivHouseholderQr().solve(-errors);
    turn = Eigen::AngleAxisd(step.norm(), step.normalized()).toRotationMatrix() * turn;
  }
  const Eigen::VectorXd errors = errorsAfter(turn);
  double worstPx = 0.0;
  for (Eigen::Index i = 0; i < errors.size(); i += 2) {
    worstPx = std::max(worstPx, errors.segment<2>(i).norm());
  }
  return worstPx;
}

// A laser ring's diameter as the scan core measures it, emulated geometrically: the ring's
// points are imaged through `truth`, rectified with `used`, matched along the left point's
// rectified row on the right ring (as the row matcher does; where the ring crosses the rows at
// less than 17 degrees no match is taken), triangulated with `used` and fitted with a circle in
// their plane.
double measuredDiameterMm(const geometry::Rig& truth, const geometry::Rig& used,
                          const std::vector<Eigen::Vector3d>& ringMm) {
  const geometry::StereoRectification rectification(used);
  const std::size_t count = ringMm.size();
  std::vector<Eigen::Vector2d> leftRect(count);
  std::vector<Eigen::Vector2d> rightRect(count);
  for (std::size_t i = 0; i < count; ++i) {
    const auto left = used.left.unproject(truth.left.project(ringMm[i]));
    const auto right = used.right.unproject(truth.right.project(truth.rightFromLeft * ringMm[i]));
    REQUIRE(left);
    REQUIRE(right);
    leftRect[i] = rectification.rectifyLeft(*left);
    rightRect[i] = rectification.rectifyRight(*right);
  }
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < count; ++i) {
    const double row = leftRect[i].y();
    std::optional<double> bestX;
    for (std::size_t j = 0; j < count; ++j) {
      const Eigen::Vector2d& a = rightRect[j];
      const Eigen::Vector2d& b = rightRect[(j + 1) % count];
      if ((a.y() - row) * (b.y() - row) > 0.0 || a.y() == b.y()) continue;
      const Eigen::Vector2d along = (b - a).normalized();
      if (std::abs(along.y()) < 0.3) continue;  // stripe too flat to cross the row well
      const double x = a.x() + (row - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
      // Of the ring's two crossings, the one on this point's side.
      if (!bestX || std::abs(x - rightRect[i].x()) < std::abs(*bestX - rightRect[i].x())) bestX = x;
    }
    if (!bestX || std::abs(*bestX - rightRect[i].x()) > 20.0) continue;
    const double disparity = rectification.disparity(leftRect[i].x(), *bestX);
    points.push_back(rectification.triangulate(leftRect[i], disparity));
  }
  REQUIRE(points.size() > count / 2);
  // Plane, then an algebraic circle fit in it (exact for points on a circle).
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) scatter += (p - centroid) * (p - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  const Eigen::Vector3d u = solver.eigenvectors().col(2);
  const Eigen::Vector3d v = solver.eigenvectors().col(1);
  Eigen::MatrixXd design(static_cast<Eigen::Index>(points.size()), 3);
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double x = (points[i] - centroid).dot(u);
    const double y = (points[i] - centroid).dot(v);
    design.row(static_cast<Eigen::Index>(i)) << x, y, 1.0;
    rhs(static_cast<Eigen::Index>(i)) = x * x + y * y;
  }
  const Eigen::Vector3d circle = design.colPivHouseholderQr().solve(rhs);
  const double radius =
      std::sqrt(circle(2) + 0.25 * (circle(0) * circle(0) + circle(1) * circle(1)));
  return 2.0 * radius;
}

}  // namespace

TEST_CASE("a simulated workshop session recovers each camera's intrinsics to the issue's accuracy",
          "[calibration][accuracy]") {
  const auto& session = workshopSession();
  const auto& result = session.calibration;
  INFO(calibration::formatCalibrationReport(result));
  CHECK(result.acceptable());
  REQUIRE(result.rgb);
  REQUIRE(result.stereo.refinedIntrinsics);
  // What is written to the rig: the IR cameras as refined with the pair, and each camera's own
  // calibration (the colour camera's is written as it is).
  const geometry::Rig recovered = result.apply(session.truth);
  for (const CameraCalibration* camera : {&result.left, &result.right, &*result.rgb}) {
    const geometry::CameraModel& truth = trueCamera(session.truth, camera->role);
    INFO(calibration::cameraName(camera->role));
    for (const geometry::CameraModel* model :
         {&camera->camera, &trueCamera(recovered, camera->role)}) {
      CHECK(std::abs(model->fx / truth.fx - 1.0) < kFocalTolerance);
      CHECK(std::abs(model->fy / truth.fy - 1.0) < kFocalTolerance);
      CHECK(std::abs(model->cx - truth.cx) < kPrincipalPointTolerancePx);
      CHECK(std::abs(model->cy - truth.cy) < kPrincipalPointTolerancePx);
    }
    // The uncertainties reported to the user are honest: the true error is within 4 sigma.
    CHECK(std::abs(camera->camera.fx - truth.fx) < 4.0 * camera->sigma[0]);
    CHECK(std::abs(camera->camera.cx - truth.cx) < 4.0 * camera->sigma[2]);
    CHECK(std::abs(camera->camera.cy - truth.cy) < 4.0 * camera->sigma[3]);
    // Where the board was seen in several views, the written lens model maps rays to within
    // 0.1 px of the truth: a disparity error of 0.1 px is a depth error of 0.27 mm at 300 mm,
    // just inside the diameter budget. Where a single view reached (the image's rim), within
    // 0.2 px, the laser stripe's own localisation error.
    const geometry::CameraModel& written = trueCamera(recovered, camera->role);
    CHECK(worstModelErrorNearCornersPx(session, *camera, written, 3) < 0.1);
    CHECK(worstModelErrorNearCornersPx(session, *camera, written, 1) < 0.2);
  }
}

TEST_CASE("the reprojection RMS is what the corner noise of the rendered views explains",
          "[calibration][accuracy]") {
  const auto& session = workshopSession();
  const auto& result = session.calibration;
  REQUIRE(result.rgb);
  for (const CameraCalibration* camera : {&result.left, &result.right, &*result.rgb}) {
    INFO(calibration::cameraName(camera->role));
    const double noisePx = testing::detectorRmsPx(session, *camera);
    // The least-squares solution fits the corners at least as well as the true camera does,
    // and absorbs at most its parameters' share of the noise (9 lens terms, 6 per view).
    const double parameters = 9.0 + 6.0 * camera->viewsUsed;
    const double residuals = 2.0 * camera->cornersUsed;
    INFO("corner noise " << noisePx << " px, RMS " << camera->rmsPx << " px");
    CHECK(camera->rmsPx <= noisePx * 1.001);
    CHECK(camera->rmsPx >= 0.9 * noisePx * std::sqrt(1.0 - parameters / residuals));
    // 2 DN of noise on a 170 DN board with 0.7 px blur: a few hundredths of a pixel.
    CHECK(noisePx < 0.06);
  }
  // The pair, with both lens models refined, also fits its corners at least as well as the
  // true rig does.
  const double pairNoisePx = testing::detectorRmsPx(session, result.stereo);
  INFO("pair corner noise " << pairNoisePx << " px, RMS " << result.stereo.rmsPx << " px");
  CHECK(result.stereo.rmsPx <= pairNoisePx * 1.001);
  CHECK(result.stereo.rmsPx >= 0.9 * pairNoisePx *
                                   std::sqrt(1.0 - (18.0 + 6.0 + 6.0 * result.stereo.pairsUsed) /
                                                       (4.0 * 54.0 * result.stereo.pairsUsed)));
}

TEST_CASE("the stereo pair's baseline and pose are recovered so that rows align and diameters hold",
          "[calibration][accuracy]") {
  const auto& session = workshopSession();
  const auto& result = session.calibration;
  const geometry::Rig recovered = result.apply(session.truth);
  INFO(calibration::formatCalibrationReport(result));
  CHECK(std::abs(result.stereo.baselineMm() - session.truth.baselineMm()) < kBaselineToleranceMm);

  // Rows: points of the working volume imaged through the true rig must land on the same
  // rectified row under the recovered one. The row matcher's tolerance (see rig_check.h) at
  // 300 mm is 0.11 px.
  const geometry::StereoRectification rectification(recovered);
  double worstRowPx = 0.0;
  for (double z : {250.0, 300.0, 400.0}) {
    for (const Eigen::Vector3d& point :
         testing::ringPointsMm({0.0, 0.0, z}, Eigen::Vector3d::UnitZ(), 0.5 * z, 72)) {
      const auto left = recovered.left.unproject(session.truth.left.project(point));
      const auto right = recovered.right.unproject(
          session.truth.right.project(session.truth.rightFromLeft * point));
      REQUIRE(left);
      REQUIRE(right);
      worstRowPx = std::max(worstRowPx, std::abs(rectification.rectifyLeft(*left).y() -
                                                 rectification.rectifyRight(*right).y()));
    }
  }
  CHECK(worstRowPx < 0.11);

  // The geometric proxy of "a scan processed with the recovered rig gives diameters within
  // 0.3 mm of those with the true rig": a 300 mm pipe's laser ring at 300 mm depth.
  const auto ring =
      testing::ringPointsMm({4.0, -6.0, 300.0}, Eigen::Vector3d(0.02, -0.03, 1.0), 150.0, 720);
  const double trueRigMm = measuredDiameterMm(session.truth, session.truth, ring);
  const double recoveredRigMm = measuredDiameterMm(session.truth, recovered, ring);
  INFO("diameter with the true rig " << trueRigMm << " mm, with the recovered rig "
                                     << recoveredRigMm << " mm");
  CHECK(trueRigMm == Approx(300.0).margin(0.01));
  CHECK(std::abs(recoveredRigMm - trueRigMm) < kDiameterToleranceMm);
}

TEST_CASE("the colour camera's pose puts colour where the IR points are",
          "[calibration][accuracy]") {
  const auto& session = workshopSession();
  const auto& result = session.calibration;
  REQUIRE(result.rgb);
  REQUIRE(result.rgbPose);
  const geometry::Rig recovered = result.apply(session.truth);
  // Colour is looked up per ring point: within a pixel of where the true rig would look.
  double worstPx = 0.0;
  for (double z : {250.0, 300.0, 400.0}) {
    for (const Eigen::Vector3d& point :
         testing::ringPointsMm({0.0, 0.0, z}, Eigen::Vector3d::UnitZ(), 0.4 * z, 72)) {
      const Eigen::Vector2d truePx = session.truth.rgb.project(session.truth.rgbFromLeft * point);
      if (!session.truth.rgb.contains(truePx)) continue;
      const Eigen::Vector2d recoveredPx = recovered.rgb.project(recovered.rgbFromLeft * point);
      worstPx = std::max(worstPx, (recoveredPx - truePx).norm());
    }
  }
  CHECK(worstPx < 1.0);
}

TEST_CASE("every rejected view is reported with its reason, and every good view is used",
          "[calibration][report]") {
  const auto& session = workshopSession();
  const auto& result = session.calibration;
  REQUIRE(result.rgb);
  REQUIRE(result.rgbPose);
  const auto only = [&](CaptureKind kind) {
    const auto indices = testing::capturesOfKind(session, kind);
    REQUIRE(indices.size() == 1);
    return indices[0];
  };
  const std::size_t blurred = only(CaptureKind::Blurred);
  CHECK(result.left.views[blurred].status == ViewStatus::Blurred);
  CHECK(result.right.views[blurred].status == ViewStatus::Blurred);
  CHECK(result.left.views[blurred].detail.find("px wide") != std::string::npos);
  CHECK(result.stereo.views[blurred].status == ViewStatus::Blurred);

  // The board held still: too similar to the capture it repeats, which is named.
  const std::size_t duplicate = only(CaptureKind::Duplicate);
  const std::string original =
      session.captures[testing::capturesOfKind(session, CaptureKind::Pair)[0]].name;
  CHECK(result.left.views[duplicate].status == ViewStatus::TooSimilar);
  CHECK(result.left.views[duplicate].detail.find("'" + original + "'") != std::string::npos);
  CHECK(result.stereo.views[duplicate].status == ViewStatus::TooSimilar);

  const std::size_t outOfView = only(CaptureKind::BoardOutOfView);
  CHECK(result.left.views[outOfView].status == ViewStatus::BoardNotFound);
  CHECK(result.right.views[outOfView].status == ViewStatus::NoImage);

  // Each camera's view of the unsynchronised capture is fine on its own; the pair is not.
  const std::size_t unsynchronised = only(CaptureKind::Unsynchronised);
  CHECK(result.left.views[unsynchronised].status == ViewStatus::Used);
  CHECK(result.right.views[unsynchronised].status == ViewStatus::Used);
  CHECK(result.stereo.views[unsynchronised].status == ViewStatus::Outlier);
  CHECK(result.stereo.views[unsynchronised].rmsPx > 10.0 * result.stereo.rmsPx);

  for (std::size_t i = 0; i < session.captures.size(); ++i) {
    const CaptureKind kind = session.simulated[i].kind;
    INFO(session.captures[i].name);
    const bool good = kind == CaptureKind::LeftOnly || kind == CaptureKind::RightOnly ||
                      kind == CaptureKind::Pair || kind == CaptureKind::AllCameras ||
                      kind == CaptureKind::ColourOnly;
    if (!good) continue;
    const auto& capture = session.captures[i];
    CHECK((capture.left ? result.left.views[i].status == ViewStatus::Used
                        : result.left.views[i].status == ViewStatus::NoImage));
    CHECK((capture.right ? result.right.views[i].status == ViewStatus::Used
                         : result.right.views[i].status == ViewStatus::NoImage));
    CHECK((capture.rgb ? result.rgb->views[i].status == ViewStatus::Used
                       : result.rgb->views[i].status == ViewStatus::NoImage));
    const bool pair = kind == CaptureKind::Pair || kind == CaptureKind::AllCameras;
    CHECK((result.stereo.views[i].status == ViewStatus::Used) == pair);
    CHECK((result.rgbPose->views[i].status == ViewStatus::Used) ==
          (kind == CaptureKind::AllCameras));
  }

  const std::string report = calibration::formatCalibrationReport(result);
  INFO(report);
  for (const char* expected :
       {"left IR camera, 1280x720", "right IR camera, 1280x720", "colour camera, 960x540",
        "left IR / right IR pair", "left IR / colour pair", "rejected  blurred",
        "rejected  too similar", "rejected  board not found", "rejected  outlier", "coverage",
        "baseline 60.0", "no problems found"}) {
    CHECK(report.find(expected) != std::string::npos);
  }
}

TEST_CASE("a clearly bad result is refused, and the report says why", "[calibration][report]") {
  const auto& session = workshopSession();
  // The IR captures: what is refused here does not depend on the colour camera.
  std::vector<calibration::CaptureDetections> captures = session.captures;
  for (auto& capture : captures) capture.rgb.reset();

  SECTION("corners a pixel off (a warped board, glare, a wrong detector setting)") {
    std::mt19937 random(3);
    std::normal_distribution<double> noise(0.0, 1.0);
    for (auto& capture : captures) {
      for (CameraRole role : {CameraRole::Left, CameraRole::Right}) {
        if (!capture.of(role)) continue;
        for (Eigen::Vector2d& corner : capture.of(role)->cornersPx) {
          corner += Eigen::Vector2d(noise(random), noise(random));
        }
      }
    }
    const auto result = calibration::calibrateRig(captures, session.board);
    CHECK_FALSE(result.acceptable());
    REQUIRE_FALSE(result.problems.empty());
    CHECK(result.problems.front().blocking);
    CHECK(result.problems.front().message.find("RMS reprojection error") != std::string::npos);
    CHECK(calibration::formatCalibrationReport(result).find("REFUSED") != std::string::npos);
  }
  SECTION("a wrong --square (25 mm for a 30 mm board) against the rig's known baseline") {
    calibration::RigCalibrationOptions options;
    options.expectedBaselineMm = session.truth.baselineMm();
    calibration::Chessboard wrong = session.board;
    wrong.squareMm = 25.0;
    const auto result = calibration::calibrateRig(captures, wrong, options);
    // Distances scale with the square; angles and pixels do not.
    CHECK(result.stereo.baselineMm() ==
          Approx(session.truth.baselineMm() * 25.0 / 30.0).epsilon(0.002));
    CHECK_FALSE(result.acceptable());
    bool named = false;
    for (const auto& problem : result.problems) {
      named = named || (problem.blocking && problem.message.find("--square") != std::string::npos);
    }
    CHECK(named);
  }
  SECTION("left and right images swapped") {
    for (auto& capture : captures) std::swap(capture.left, capture.right);
    const auto result = calibration::calibrateRig(captures, session.board);
    CHECK(result.stereo.secondFromFirst.translation.x() > 0.0);
    CHECK_FALSE(result.acceptable());
    bool named = false;
    for (const auto& problem : result.problems) {
      named = named || (problem.blocking && problem.message.find("swapped") != std::string::npos);
    }
    CHECK(named);
  }
  SECTION("too few views") {
    std::vector<calibration::CaptureDetections> few;
    for (std::size_t i : testing::capturesOfKind(session, CaptureKind::Pair)) {
      if (few.size() < 6) few.push_back(captures[i]);
    }
    const auto result = calibration::calibrateRig(few, session.board);
    CHECK_FALSE(result.acceptable());
    CHECK(result.problems.front().message.find("only 6 views used") != std::string::npos);
    // Fewer than four cannot be solved at all: an InputError with the reasons.
    few.resize(3);
    CHECK_THROWS_WITH(calibration::calibrateRig(few, session.board),
                      Catch::Contains("only 3 usable views") && Catch::Contains("at least 4"));
  }
}

TEST_CASE("the calibration replaces the cameras of an existing rig and keeps everything else",
          "[calibration]") {
  const auto& session = workshopSession();
  geometry::Rig base = testing::productLikeRig();
  base.left.fx = 500.0;  // an outdated calibration
  base.encoderCountsPerRev = 1000;
  base.wheelCircumferenceMm = 188.5;
  base.laserPlane = geometry::Plane::fromCoefficients(0.01, -0.02, 1.0, -310.0);
  base.nominalDiameterMm = 300.0;
  const geometry::Rig rig = session.calibration.apply(base);
  CHECK(rig.left.fx == session.calibration.stereo.firstCamera.fx);
  CHECK(rig.right.cy == session.calibration.stereo.secondCamera.cy);
  CHECK(rig.rightFromLeft.translation == session.calibration.stereo.secondFromFirst.translation);
  CHECK(rig.rgb.fx == session.calibration.rgb->camera.fx);
  CHECK(rig.rgbFromLeft.rotation == session.calibration.rgbPose->secondFromFirst.rotation);
  CHECK(rig.encoderCountsPerRev == 1000);
  CHECK(rig.wheelCircumferenceMm == 188.5);
  REQUIRE(rig.laserPlane);
  CHECK(rig.laserPlane->offset == base.laserPlane->offset);
  CHECK(rig.nominalDiameterMm == base.nominalDiameterMm);

  // Without colour images the colour camera of the base rig is kept as it was.
  std::vector<calibration::CaptureDetections> irOnly;
  for (auto capture : session.captures) {
    capture.rgb.reset();
    irOnly.push_back(capture);
  }
  const auto result = calibration::calibrateRig(irOnly, session.board);
  CHECK_FALSE(result.rgb);
  CHECK(result.acceptable());
  const geometry::Rig kept = result.apply(base);
  CHECK(kept.rgb.fx == base.rgb.fx);
  CHECK(kept.rgbFromLeft.translation == base.rgbFromLeft.translation);
}

TEST_CASE("the report's yaw, pitch and roll are those geometry composes rotations from",
          "[calibration][report]") {
  for (const Eigen::Vector3d& angles :
       {Eigen::Vector3d(-0.6, 0.25, 0.15), Eigen::Vector3d(30.0, -45.0, 170.0),
        Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(-120.0, 80.0, -15.0)}) {
    const Eigen::Matrix3d rotation =
        geometry::rotationFromYawPitchRoll(angles.x(), angles.y(), angles.z());
    CHECK((calibration::yawPitchRollDeg(rotation) - angles).norm() < 1e-9);
  }
}
