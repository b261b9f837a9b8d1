#include <cmath>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include "pipescan/calibration/board_detector.h"
#include "pipescan/calibration/board_pose_generator.h"
#include "pipescan/calibration/board_view_renderer.h"
#include "simulated_session.h"

using namespace pipescan;
using namespace pipescan::calibration;

namespace {

struct View {
  geometry::CameraModel camera = testing::productLikeRig().left;
  Chessboard board = testing::workshopBoard();
  geometry::RigidTransform cameraFromBoard;

  View() {
    // The board 400 mm ahead, turned 25 degrees about its vertical axis.
    cameraFromBoard.rotation =
        Eigen::AngleAxisd(25.0 * 3.14159265358979 / 180.0, Eigen::Vector3d::UnitY())
            .toRotationMatrix();
    cameraFromBoard.translation = Eigen::Vector3d(0.0, 0.0, 400.0) -
                                  cameraFromBoard.rotation * Eigen::Vector3d(120.0, 75.0, 0.0);
  }
  cv::Mat render(const BoardAppearance& appearance = {}, bool colour = false) const {
    return BoardViewRenderer(camera).render(board, cameraFromBoard, appearance, 3, colour);
  }
  std::vector<Eigen::Vector2d> truth() const {
    return projectBoardCorners(camera, board, cameraFromBoard);
  }
};

double worstDistancePx(const std::vector<Eigen::Vector2d>& a,
                       const std::vector<Eigen::Vector2d>& b) {
  REQUIRE(a.size() == b.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i] - b[i]).norm());
  return worst;
}

double rmsDistancePx(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  REQUIRE(a.size() == b.size());
  double squares = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) squares += (a[i] - b[i]).squaredNorm();
  return std::sqrt(squares / static_cast<double>(a.size()));
}

}  // namespace

TEST_CASE("the detector finds every corner to a tenth of a pixel on a sharp, noisy view",
          "[calibration][detector]") {
  const View view;
  const BoardDetection detection = BoardDetector(view.board).detect(view.render());
  REQUIRE(detection.status == DetectionStatus::Found);
  CHECK(detection.imageWidthPx == 1280);
  CHECK(detection.imageHeightPx == 720);
  // 2 DN noise on 170 DN contrast gives 0.03 to 0.05 px RMS (edges along the pixel axes, as
  // here, are the worst case); no corner astray (one taken for its neighbour is 40 px off).
  CHECK(rmsDistancePx(detection.cornersPx, view.truth()) < 0.075);
  CHECK(worstDistancePx(detection.cornersPx, view.truth()) < 0.2);
  // 0.7 px blur and the pixel's width: a 10-90 % edge of 2 to 3 px.
  CHECK(detection.edgeWidthPx > 1.5);
  CHECK(detection.edgeWidthPx < 3.5);
}

TEST_CASE("every camera numbers the corners alike, even with the board upside down",
          "[calibration][detector]") {
  View view;
  const BoardDetector detector(view.board);
  for (double rollDeg : {0.0, 90.0, 180.0, 270.0, 160.0}) {
    View turned = view;
    const Eigen::Matrix3d roll =
        Eigen::AngleAxisd(rollDeg * 3.14159265358979 / 180.0, Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
    // Turn the board about its own centre, in its plane.
    const Eigen::Vector3d centre(120.0, 75.0, 0.0);
    turned.cameraFromBoard.rotation = view.cameraFromBoard.rotation * roll;
    turned.cameraFromBoard.translation =
        view.cameraFromBoard * centre - turned.cameraFromBoard.rotation * centre;
    const BoardDetection detection = detector.detect(turned.render());
    INFO("roll " << rollDeg << " deg");
    REQUIRE(detection.status == DetectionStatus::Found);
    // Corner i is board corner i, not its mirror or its half-turn twin (40 px and more away).
    CHECK(worstDistancePx(detection.cornersPx, turned.truth()) < 0.2);
  }
}

TEST_CASE("a blurred view is found but rated Blurred, and colour images are read as grey",
          "[calibration][detector]") {
  const View view;
  const BoardDetector detector(view.board);
  BoardAppearance blurred;
  blurred.blurSigmaPx = 2.5;  // a 10-90 % edge of ~6.5 px
  const BoardDetection soft = detector.detect(view.render(blurred));
  CHECK(soft.status == DetectionStatus::Blurred);
  CHECK(soft.edgeWidthPx > detector.options().maxEdgeWidthPx);
  CHECK(soft.cornersPx.size() == 54);

  const BoardDetection colour = detector.detect(view.render({}, true));
  REQUIRE(colour.status == DetectionStatus::Found);
  CHECK(rmsDistancePx(colour.cornersPx, view.truth()) < 0.075);
}

TEST_CASE("a view without the whole board is NotFound", "[calibration][detector]") {
  View view;
  const BoardDetector detector(view.board);
  // The board's centre near the image's left edge: half the board is outside.
  View cut = view;
  const Eigen::Vector3d centreMm = view.cameraFromBoard * Eigen::Vector3d(120.0, 75.0, 0.0);
  cut.cameraFromBoard.translation.x() -= centreMm.x() + 1.3 * centreMm.z();
  REQUIRE(cut.camera.contains(
      cut.camera.project(cut.cameraFromBoard * Eigen::Vector3d(120.0, 75.0, 0.0))));
  REQUIRE_FALSE(seesWholeBoard(cut.camera, cut.board, cut.cameraFromBoard, {}, 0.0));
  const BoardDetection partial = detector.detect(cut.render());
  CHECK(partial.status == DetectionStatus::NotFound);
  CHECK(partial.cornersPx.empty());
  // A board of the wrong size (the user counted squares, not inner corners).
  const BoardDetection wrongSize = BoardDetector(Chessboard{10, 7, 30.0}).detect(view.render());
  CHECK(wrongSize.status == DetectionStatus::NotFound);
  CHECK_THROWS_AS(detector.detect(cv::Mat()), std::invalid_argument);
  CHECK_THROWS_AS(detector.detect(cv::Mat(10, 10, CV_32FC1, cv::Scalar(0))), std::invalid_argument);
}
