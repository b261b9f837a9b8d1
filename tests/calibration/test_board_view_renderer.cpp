#include <cmath>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include "pipescan/calibration/board_detector.h"
#include "pipescan/calibration/board_pose_generator.h"
#include "pipescan/calibration/board_view_renderer.h"
#include "pipescan/calibration/corner_coverage.h"
#include "simulated_session.h"

using namespace pipescan;
using namespace pipescan::calibration;

namespace {

double rmsDistancePx(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  REQUIRE(a.size() == b.size());
  double squares = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) squares += (a[i] - b[i]).squaredNorm();
  return std::sqrt(squares / static_cast<double>(a.size()));
}

}  // namespace

TEST_CASE("the renderer integrates each pixel's footprint: an edge pixel holds the area shares",
          "[calibration][renderer]") {
  // A distortion-free camera and a board facing it: 100 mm squares are 10 px wide, and the
  // pattern's first vertical edge (board x = 0) falls at column 50.3.
  geometry::CameraModel camera;
  camera.widthPx = 200;
  camera.heightPx = 150;
  camera.fx = camera.fy = 100.0;
  camera.cx = 99.5;
  camera.cy = 74.5;
  const Chessboard board{5, 4, 100.0};
  geometry::RigidTransform cameraFromBoard;
  cameraFromBoard.translation = {(50.3 - camera.cx) * 10.0, (30.0 - camera.cy) * 10.0, 1000.0};
  BoardAppearance appearance;
  appearance.blurSigmaPx = 0.0;
  appearance.noiseSigmaDn = 0.0;
  const cv::Mat image = BoardViewRenderer(camera).render(board, cameraFromBoard, appearance, 1);
  REQUIRE(image.type() == CV_8UC1);
  // Rows 30..40 lie in pattern row 0: dark square (0, 0) right of the edge, light (-1, 0) left.
  const double contrast = appearance.lightLevel - appearance.darkLevel;
  const double tolerance = contrast / 16.0 + 0.5;  // 8 samples across, then 8-bit rounding
  const double expected = 0.8 * appearance.lightLevel + 0.2 * appearance.darkLevel;
  CHECK(image.at<std::uint8_t>(35, 50) == Approx(expected).margin(tolerance));
  CHECK(image.at<std::uint8_t>(35, 49) == Approx(appearance.lightLevel).margin(0.5));
  CHECK(image.at<std::uint8_t>(35, 51) == Approx(appearance.darkLevel).margin(0.5));
  // Far from the board: the background.
  CHECK(image.at<std::uint8_t>(5, 195) == Approx(appearance.backgroundLevel).margin(0.5));
}

TEST_CASE("rendered corners lie where the camera model projects the board's corners",
          "[calibration][renderer]") {
  const geometry::Rig rig = testing::productLikeRig();
  const Chessboard board = testing::workshopBoard();
  BoardPoseOptions options;
  options.count = 9;  // centre, corners and edges of the image, where distortion is strongest
  const auto poses = generateBoardPoses({{rig.left, {}}}, board, BoardAppearance{}, options);
  const BoardViewRenderer renderer(rig.left);
  BoardAppearance fine;
  fine.noiseSigmaDn = 0.0;
  BoardAppearance finer = fine;
  finer.supersamplesPerAxis = 16;
  const BoardDetector detector(board);
  double finerSquares = 0.0;
  int corners = 0;
  for (const geometry::RigidTransform& pose : poses) {
    const auto truth = projectBoardCorners(rig.left, board, pose);
    const BoardDetection detection = detector.detect(renderer.render(board, pose, fine, 1));
    REQUIRE(detection.status == DetectionStatus::Found);
    // An offset of the pixel convention would show as half a pixel; what remains is the
    // detector's own bias on a noise-free, slightly blurred, distorted image.
    CHECK(rmsDistancePx(detection.cornersPx, truth) < 0.05);
    const BoardDetection finerDetection = detector.detect(renderer.render(board, pose, finer, 1));
    REQUIRE(finerDetection.status == DetectionStatus::Found);
    const double rmsPx = rmsDistancePx(detection.cornersPx, finerDetection.cornersPx);
    finerSquares += rmsPx * rmsPx * static_cast<double>(truth.size());
    corners += static_cast<int>(truth.size());
  }
  // The anti-aliasing has converged: four times the samples move the corners by a fraction of
  // the detector's 0.03 px noise, so the truth is good to that.
  CHECK(std::sqrt(finerSquares / corners) < 0.015);
}

TEST_CASE("rendered noise has the requested sigma and is reproducible", "[calibration][renderer]") {
  const geometry::Rig rig = testing::productLikeRig();
  const Chessboard board = testing::workshopBoard();
  geometry::RigidTransform away;  // board out of view: a uniform background
  away.translation = {5000.0, 0.0, 500.0};
  BoardAppearance appearance;
  appearance.noiseSigmaDn = 4.0;
  const BoardViewRenderer renderer(rig.rgb);
  const cv::Mat first = renderer.render(board, away, appearance, 7, true);
  REQUIRE(first.type() == CV_8UC3);
  cv::Scalar mean;
  cv::Scalar sigma;
  cv::meanStdDev(first, mean, sigma);
  // Rounding to integers adds 1/12 DN^2 of variance.
  CHECK(sigma[0] == Approx(std::sqrt(16.0 + 1.0 / 12.0)).epsilon(0.02));
  CHECK(mean[0] == Approx(appearance.backgroundLevel).margin(0.05));
  CHECK(cv::norm(first, renderer.render(board, away, appearance, 7, true)) == 0.0);
  CHECK(cv::norm(first, renderer.render(board, away, appearance, 8, true)) > 0.0);
}

TEST_CASE("workshop poses keep the whole board in every camera and sweep the image to its corners",
          "[calibration][renderer]") {
  const geometry::Rig rig = testing::productLikeRig();
  const Chessboard board = testing::workshopBoard();
  const auto cameras = rigCameras(rig);
  const BoardAppearance appearance;
  BoardPoseOptions options;
  options.count = 12;
  options.seed = 5;
  const std::vector<PosedCamera> pair = {cameras[0], cameras[1]};
  for (std::size_t target : {std::size_t{0}, std::size_t{1}}) {
    options.targetCamera = target;
    const auto poses = generateBoardPoses(pair, board, appearance, options);
    REQUIRE(poses.size() == 12);
    CornerCoverage coverage(rig.left.widthPx, rig.left.heightPx);
    for (const geometry::RigidTransform& rigFromBoard : poses) {
      for (const PosedCamera& camera : pair) {
        CHECK(seesWholeBoard(camera.camera, board, camera.cameraFromRig * rigFromBoard, appearance,
                             options.borderPx));
      }
      const geometry::RigidTransform targetFromBoard = pair[target].cameraFromRig * rigFromBoard;
      coverage.add(projectBoardCorners(pair[target].camera, board, targetFromBoard));
      // Held at working distances and tilted against the line of sight, as calibration needs
      // (a board square to the line of sight does not separate focal length from distance).
      const Eigen::Vector3d centreMm = targetFromBoard * Eigen::Vector3d(120.0, 75.0, 0.0);
      CHECK(centreMm.norm() > 250.0);
      CHECK(centreMm.norm() < 800.0);
      const double tiltDeg =
          std::acos(std::abs(targetFromBoard.rotation.col(2).dot(centreMm.normalized()))) * 180.0 /
          3.14159265358979;
      CHECK(tiltDeg > 10.0);
    }
    // Every part of the target image, corners included, is reached by corners.
    INFO(coverage.map());
    CHECK(coverage.sparseRegions(0.25).empty());
  }
  // Deterministic for a seed.
  options.targetCamera = 0;
  const auto once = generateBoardPoses(pair, board, appearance, options);
  const auto again = generateBoardPoses(pair, board, appearance, options);
  CHECK(once.front().translation == again.front().translation);
}
