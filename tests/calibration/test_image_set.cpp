// Calibration image sets on disk: listing, pairing into captures, and the whole path from PNG
// files to a rig.yaml.
#include <fstream>
#include <string>

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pipescan/calibration/board_pose_generator.h"
#include "pipescan/calibration/image_set.h"
#include "pipescan/calibration/rig_calibration.h"
#include "pipescan/common/input_error.h"
#include "pipescan/io/rig_file.h"
#include "simulated_session.h"
#include "support/temp_dir.h"

using namespace pipescan;
using namespace pipescan::calibration;
namespace fs = std::filesystem;

namespace {

void touch(const fs::path& path) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << "x";
}

std::vector<std::string> names(const std::vector<fs::path>& paths) {
  std::vector<std::string> result;
  for (const fs::path& path : paths) result.push_back(path.filename().string());
  return result;
}

}  // namespace

TEST_CASE("each camera's images are given as a directory, a glob or a file",
          "[calibration][files]") {
  const testing::TempDir dir("pipescan-calib");
  for (const char* name : {"shots/b_002.png", "shots/a_001.PNG", "shots/c.jpg", "shots/notes.txt",
                           "shots/sub/d.png"}) {
    touch(dir / name);
  }
  const std::string shots = (dir / "shots").string();
  CHECK(names(listImages(shots, "left")) ==
        std::vector<std::string>{"a_001.PNG", "b_002.png", "c.jpg"});
  CHECK(names(listImages(shots + "/*_00?.png", "left")) == std::vector<std::string>{"b_002.png"});
  CHECK(names(listImages(shots + "/c.jpg", "left")) == std::vector<std::string>{"c.jpg"});
  CHECK_THROWS_WITH(listImages(shots + "/*.bmp", "right"),
                    Catch::Contains("--right") && Catch::Contains("matches no files"));
  CHECK_THROWS_WITH(listImages((dir / "nowhere").string(), "rgb"), Catch::Contains("--rgb"));
  fs::create_directories(dir / "empty");
  CHECK_THROWS_WITH(listImages((dir / "empty").string(), "left"),
                    Catch::Contains("without image files"));
}

TEST_CASE("captures pair the cameras' files by the number in their names or by index",
          "[calibration][files]") {
  const std::vector<fs::path> left = {"l/left_0001.png", "l/left_0002.png", "l/left_0010.png"};
  const std::vector<fs::path> right = {"r/right_1.png", "r/right_2.png", "r/right_3.png"};
  const std::vector<fs::path> rgb = {"c/rgb_2.png"};
  const auto byName = matchCaptures(left, right, rgb, PairingMode::ByName);
  REQUIRE(byName.size() == 4);
  // Ordered by number; a capture may lack a camera's file.
  CHECK(byName[0].name == "left_0001");
  CHECK(byName[0].right == fs::path("r/right_1.png"));
  CHECK_FALSE(byName[0].rgb);
  CHECK(byName[1].rgb == fs::path("c/rgb_2.png"));
  CHECK(byName[2].name == "right_3");
  CHECK_FALSE(byName[2].left);
  CHECK(byName[3].left == fs::path("l/left_0010.png"));
  CHECK_FALSE(byName[3].right);
  // Names without digits pair by the whole name.
  const auto plain = matchCaptures({"l/near.png", "l/far.png"}, {"r/far.png", "r/near.png"}, {},
                                   PairingMode::ByName);
  REQUIRE(plain.size() == 2);
  CHECK(plain[0].name == "far");
  CHECK(plain[0].right == fs::path("r/far.png"));
  CHECK_THROWS_WITH(matchCaptures({"l/a_1.png", "l/b_01.png"}, right, {}, PairingMode::ByName),
                    Catch::Contains("l/a_1.png") && Catch::Contains("l/b_01.png") &&
                        Catch::Contains("--pair index"));

  const auto byIndex = matchCaptures(left, right, {}, PairingMode::ByIndex);
  REQUIRE(byIndex.size() == 3);
  CHECK(byIndex[2].left == fs::path("l/left_0010.png"));
  CHECK(byIndex[2].right == fs::path("r/right_3.png"));
  CHECK_THROWS_WITH(matchCaptures(left, {"r/x.png"}, {}, PairingMode::ByIndex),
                    Catch::Contains("--left has 3") && Catch::Contains("--right has 1"));
  CHECK(parsePairingMode("index") == PairingMode::ByIndex);
  CHECK_THROWS_WITH(parsePairingMode("time"),
                    Catch::Contains("--pair") && Catch::Contains("'time'"));
}

TEST_CASE("from PNG files of a session to a rig.yaml that keeps the old rig's other keys",
          "[calibration][files]") {
  const geometry::Rig truth = testing::productLikeRig();
  const Chessboard board = testing::workshopBoard();
  const testing::TempDir dir("pipescan-calib");
  // Twelve pairs through the IR cameras, saved as a recorder would (8-bit grey PNG).
  const auto cameras = rigCameras(truth);
  BoardPoseOptions options;
  options.count = 12;
  options.seed = 21;
  const auto poses =
      generateBoardPoses({cameras[0], cameras[1]}, board, BoardAppearance{}, options);
  const BoardViewRenderer leftRenderer(truth.left);
  const BoardViewRenderer rightRenderer(truth.right);
  fs::create_directories(dir / "left");
  fs::create_directories(dir / "right");
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const std::string name = "frame" + std::to_string(100 + i) + ".png";
    cv::imwrite((dir / "left" / name).string(),
                leftRenderer.render(board, poses[i], {}, static_cast<std::uint32_t>(2 * i + 1)));
    cv::imwrite((dir / "right" / name).string(),
                rightRenderer.render(board, cameras[1].cameraFromRig * poses[i], {},
                                     static_cast<std::uint32_t>(2 * i + 2)));
  }
  const auto files =
      matchCaptures(listImages((dir / "left").string(), "left"),
                    listImages((dir / "right").string(), "right"), {}, PairingMode::ByName);
  REQUIRE(files.size() == 12);
  const auto captures = detectCaptures(files, BoardDetector(board));
  const RigCalibration result = calibrateRig(captures, board);
  CHECK(result.acceptable());
  CHECK_FALSE(result.rgb);

  // The rig.yaml being replaced: an old calibration, with the encoder and laser plane to keep.
  geometry::Rig old = truth;
  old.left.fx = 540.0;
  old.rightFromLeft.translation.x() = -58.0;
  old.encoderCountsPerRev = 2048;
  old.wheelCircumferenceMm = 200.0;
  old.laserPlane = geometry::Plane::fromCoefficients(0.0, 0.0, 1.0, -250.0);
  const fs::path rigPath = dir / "rig.yaml";
  io::saveRig(old, rigPath);
  io::saveRig(result.apply(io::loadRig(rigPath)), rigPath);
  const geometry::Rig written = io::loadRig(rigPath);
  // The calibration, exactly (rig.yaml keeps 17 digits).
  CHECK(written.left.fx == result.stereo.firstCamera.fx);
  CHECK(written.right.distortion.k3 == result.stereo.secondCamera.distortion.k3);
  CHECK(written.rightFromLeft.translation == result.stereo.secondFromFirst.translation);
  CHECK(written.left.fx == Approx(truth.left.fx).epsilon(0.002));
  CHECK(written.encoderCountsPerRev == 2048);
  CHECK(written.wheelCircumferenceMm == 200.0);
  REQUIRE(written.laserPlane);
  CHECK(written.laserPlane->offset == -250.0);
  CHECK(written.rgb.fx == old.rgb.fx);  // no colour images: the old colour camera stays

  // A file that is not an image is named in the error.
  std::ofstream(dir / "left" / "frame200.png") << "not a png";
  const auto broken =
      matchCaptures(listImages((dir / "left").string(), "left"), {}, {}, PairingMode::ByName);
  CHECK_THROWS_WITH(detectCaptures(broken, BoardDetector(board)), Catch::Contains("frame200.png"));
}
