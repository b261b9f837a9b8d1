#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include "io/io_test_data.h"
#include "pipescan/common/input_error.h"
#include "pipescan/geometry/rigid_transform.h"
#include "pipescan/io/rig_file.h"
#include "pipescan/sim/scenario.h"
#include "support/temp_dir.h"

using pipescan::InputError;
using pipescan::geometry::CameraModel;
using pipescan::geometry::Rig;
using pipescan::io::loadRig;
using pipescan::io::saveRig;
using pipescan::testing::TempDir;

namespace {

void requireSameCamera(const CameraModel& loaded, const CameraModel& saved) {
  // Bit-exact: 17 significant digits reproduce every double (the contract asks for 1e-12).
  CHECK(loaded.widthPx == saved.widthPx);
  CHECK(loaded.heightPx == saved.heightPx);
  CHECK(loaded.fx == saved.fx);
  CHECK(loaded.fy == saved.fy);
  CHECK(loaded.cx == saved.cx);
  CHECK(loaded.cy == saved.cy);
  CHECK(loaded.distortion.k1 == saved.distortion.k1);
  CHECK(loaded.distortion.k2 == saved.distortion.k2);
  CHECK(loaded.distortion.p1 == saved.distortion.p1);
  CHECK(loaded.distortion.p2 == saved.distortion.p2);
  CHECK(loaded.distortion.k3 == saved.distortion.k3);
}

void requireSameRig(const Rig& loaded, const Rig& saved) {
  requireSameCamera(loaded.left, saved.left);
  requireSameCamera(loaded.right, saved.right);
  requireSameCamera(loaded.rgb, saved.rgb);
  CHECK(loaded.rightFromLeft.rotation == saved.rightFromLeft.rotation);
  CHECK(loaded.rightFromLeft.translation == saved.rightFromLeft.translation);
  CHECK(loaded.rgbFromLeft.rotation == saved.rgbFromLeft.rotation);
  CHECK(loaded.rgbFromLeft.translation == saved.rgbFromLeft.translation);
  CHECK(loaded.encoderCountsPerRev == saved.encoderCountsPerRev);
  CHECK(loaded.wheelCircumferenceMm == saved.wheelCircumferenceMm);
  REQUIRE(loaded.laserPlane.has_value() == saved.laserPlane.has_value());
  if (saved.laserPlane) {
    CHECK(loaded.laserPlane->normal == saved.laserPlane->normal);
    CHECK(loaded.laserPlane->offset == saved.laserPlane->offset);
  }
  REQUIRE(loaded.nominalDiameterMm.has_value() == saved.nominalDiameterMm.has_value());
  if (saved.nominalDiameterMm) CHECK(*loaded.nominalDiameterMm == *saved.nominalDiameterMm);
}

std::string opencvMatrix(int rows, int cols, const std::string& data, const std::string& dt = "d") {
  return "!!opencv-matrix\n   rows: " + std::to_string(rows) +
         "\n   cols: " + std::to_string(cols) + "\n   dt: " + dt + "\n   data: [ " + data + " ]";
}

using Entries = std::vector<std::pair<std::string, std::string>>;

// A rig.yaml as a person or another tool would write it by hand: every key of FORMAT.md.
Entries handWrittenEntries() {
  const std::string identity = opencvMatrix(3, 3, "1., 0., 0., 0., 1., 0., 0., 0., 1.");
  return {
      {"ir_width", "64"},
      {"ir_height", "48"},
      {"rgb_width", "32"},
      {"rgb_height", "24"},
      {"M1", opencvMatrix(3, 3, "56., 0., 31.5, 0., 56., 23.5, 0., 0., 1.")},
      {"D1", opencvMatrix(1, 5, "-0.12, 0.02, 0., 0., -0.002")},
      {"M2", opencvMatrix(3, 3, "56., 0., 32.5, 0., 56., 23., 0., 0., 1.")},
      {"D2", opencvMatrix(1, 5, "-0.13, 0.021, 0., 0., -0.002")},
      {"R", identity},
      {"T", opencvMatrix(3, 1, "-60., 0., 0.")},
      {"M3", opencvMatrix(3, 3, "30., 0., 15.5, 0., 30., 11.5, 0., 0., 1.")},
      {"D3", opencvMatrix(1, 5, "0., 0., 0., 0., 0.")},
      {"R3", identity},
      {"T3", opencvMatrix(3, 1, "-30., 10., 0.")},
      {"encoder_counts_per_rev", "4096"},
      {"wheel_circumference_mm", "219.9"},
      {"laser_plane", opencvMatrix(1, 4, "0., 0., 1., -300.")},
      {"nominal_diameter_mm", "300."},
  };
}

std::string yamlText(const Entries& entries) {
  std::string text = "%YAML:1.0\n---\n";
  for (const auto& [key, value] : entries) text += key + ": " + value + "\n";
  return text;
}

Entries with(Entries entries, const std::string& key, const std::string& value) {
  for (auto& entry : entries) {
    if (entry.first == key) entry.second = value;
  }
  return entries;
}

Entries without(Entries entries, const std::string& key) {
  std::erase_if(entries, [&](const auto& entry) { return entry.first == key; });
  return entries;
}

// The message of the InputError that loading `text` as rig.yaml throws ("" if none).
std::string loadError(const TempDir& directory, const std::string& text) {
  const auto path = directory / "rig.yaml";
  pipescan::testing::writeText(path, text);
  try {
    loadRig(path);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

}  // namespace

TEST_CASE("a saved rig loads back exactly, optional keys included", "[io][rig]") {
  TempDir directory;
  const Rig rig = pipescan::testing::smallRig();
  saveRig(rig, directory / "rig.yaml");
  requireSameRig(loadRig(directory / "rig.yaml"), rig);
  CHECK_FALSE(std::filesystem::exists(directory / "rig.yaml.partial"));
}

TEST_CASE("optional rig keys are written only when set and stay unset", "[io][rig]") {
  TempDir directory;
  Rig rig = pipescan::testing::smallRig();
  rig.laserPlane.reset();
  rig.nominalDiameterMm.reset();
  saveRig(rig, directory / "rig.yaml");
  const Rig loaded = loadRig(directory / "rig.yaml");
  requireSameRig(loaded, rig);
  CHECK_FALSE(loaded.laserPlane);
  CHECK_FALSE(loaded.nominalDiameterMm);
  cv::FileStorage storage((directory / "rig.yaml").string(), cv::FileStorage::READ);
  CHECK(storage["laser_plane"].empty());
  CHECK(storage["nominal_diameter_mm"].empty());
}

TEST_CASE("a saved rig has FORMAT.md's keys and shapes for plain cv::FileStorage", "[io][rig]") {
  TempDir directory;
  const Rig rig = pipescan::testing::smallRig();
  saveRig(rig, directory / "rig.yaml");
  CHECK(pipescan::testing::readText(directory / "rig.yaml").starts_with("%YAML:1.0"));

  // Read back without our loader: the file contract is what other tools see.
  cv::FileStorage storage((directory / "rig.yaml").string(), cv::FileStorage::READ);
  REQUIRE(storage.isOpened());
  const auto requireInt = [&](const char* key, int expected) {
    INFO(key);
    REQUIRE(storage[key].isInt());
    CHECK(static_cast<int>(storage[key]) == expected);
  };
  requireInt("ir_width", 64);
  requireInt("ir_height", 48);
  requireInt("rgb_width", 32);
  requireInt("rgb_height", 24);
  requireInt("encoder_counts_per_rev", 4096);
  REQUIRE(storage["wheel_circumference_mm"].isReal());
  CHECK(static_cast<double>(storage["wheel_circumference_mm"]) == rig.wheelCircumferenceMm);
  REQUIRE(storage["nominal_diameter_mm"].isReal());
  CHECK(static_cast<double>(storage["nominal_diameter_mm"]) == *rig.nominalDiameterMm);

  const auto matrix = [&](const char* key, int rows, int cols) {
    INFO(key);
    cv::Mat value;
    storage[key] >> value;
    REQUIRE(value.type() == CV_64FC1);
    REQUIRE(value.rows == rows);
    REQUIRE(value.cols == cols);
    return value;
  };
  const struct {
    const char* matrixKey;
    const char* distortionKey;
    const CameraModel& camera;
  } cameras[] = {{"M1", "D1", rig.left}, {"M2", "D2", rig.right}, {"M3", "D3", rig.rgb}};
  for (const auto& camera : cameras) {
    const cv::Mat k = matrix(camera.matrixKey, 3, 3);
    const cv::Mat expectedK = (cv::Mat_<double>(3, 3) << camera.camera.fx, 0.0, camera.camera.cx,
                               0.0, camera.camera.fy, camera.camera.cy, 0.0, 0.0, 1.0);
    CHECK(cv::norm(k, expectedK, cv::NORM_INF) == 0.0);
    const cv::Mat d = matrix(camera.distortionKey, 1, 5);
    const auto& expected = camera.camera.distortion;
    CHECK(d.at<double>(0) == expected.k1);
    CHECK(d.at<double>(1) == expected.k2);
    CHECK(d.at<double>(2) == expected.p1);
    CHECK(d.at<double>(3) == expected.p2);
    CHECK(d.at<double>(4) == expected.k3);
  }
  // X_right = R X_left + T, the convention of cv::stereoCalibrate.
  const cv::Mat r = matrix("R", 3, 3);
  const cv::Mat t = matrix("T", 3, 1);
  const Eigen::Vector3d point(12.0, -40.0, 300.0);
  const Eigen::Vector3d expected = rig.rightFromLeft * point;
  const cv::Mat mapped = r * (cv::Mat_<double>(3, 1) << point.x(), point.y(), point.z()) + t;
  for (int i = 0; i < 3; ++i) CHECK(mapped.at<double>(i) == Approx(expected(i)).margin(1e-9));
  matrix("R3", 3, 3);
  matrix("T3", 3, 1);
  const cv::Mat plane = matrix("laser_plane", 1, 4);
  CHECK(plane.at<double>(2) == rig.laserPlane->normal.z());
  CHECK(plane.at<double>(3) == rig.laserPlane->offset);
}

TEST_CASE("a hand-written rig.yaml loads with the values it states", "[io][rig]") {
  TempDir directory;
  REQUIRE(loadError(directory, yamlText(handWrittenEntries())).empty());
  const Rig rig = loadRig(directory / "rig.yaml");
  CHECK(rig.left.widthPx == 64);
  CHECK(rig.right.heightPx == 48);
  CHECK(rig.rgb.widthPx == 32);
  CHECK(rig.rgb.heightPx == 24);
  CHECK(rig.left.fx == 56.0);
  CHECK(rig.right.cx == 32.5);
  CHECK(rig.right.cy == 23.0);
  CHECK(rig.left.distortion.k1 == -0.12);
  CHECK(rig.right.distortion.k2 == 0.021);
  CHECK(rig.left.distortion.k3 == -0.002);
  CHECK(rig.rgb.cy == 11.5);
  CHECK(rig.rightFromLeft.translation == Eigen::Vector3d(-60.0, 0.0, 0.0));
  CHECK(rig.rgbFromLeft.translation == Eigen::Vector3d(-30.0, 10.0, 0.0));
  CHECK(rig.encoderCountsPerRev == 4096);
  CHECK(rig.wheelCircumferenceMm == 219.9);
  REQUIRE(rig.laserPlane);
  CHECK(rig.laserPlane->offset == -300.0);
  REQUIRE(rig.nominalDiameterMm);
  CHECK(*rig.nominalDiameterMm == 300.0);
}

TEST_CASE("rig.yaml accepts transposed vectors, integer literals, a non-unit plane normal",
          "[io][rig]") {
  TempDir directory;
  Entries entries = handWrittenEntries();
  entries = with(entries, "T", opencvMatrix(1, 3, "-60., 0.5, 0."));
  entries = with(entries, "D2", opencvMatrix(5, 1, "-0.13, 0.021, 0.001, 0., -0.002"));
  entries = with(entries, "wheel_circumference_mm", "220");
  entries = with(entries, "laser_plane", opencvMatrix(4, 1, "0., 0., 2., -600."));
  entries.emplace_back("operator", "Jane Doe");  // keys FORMAT.md does not name are ignored
  REQUIRE(loadError(directory, yamlText(entries)).empty());
  const Rig rig = loadRig(directory / "rig.yaml");
  CHECK(rig.rightFromLeft.translation == Eigen::Vector3d(-60.0, 0.5, 0.0));
  CHECK(rig.right.distortion.p1 == 0.001);
  CHECK(rig.wheelCircumferenceMm == 220.0);
  // The same plane z = 300 mm, with the unit normal FORMAT.md promises.
  REQUIRE(rig.laserPlane);
  CHECK(rig.laserPlane->normal == Eigen::Vector3d(0.0, 0.0, 1.0));
  CHECK(rig.laserPlane->offset == -300.0);
}

TEST_CASE("each malformed rig.yaml key gives an error naming the file and the key", "[io][rig]") {
  const std::string identity = opencvMatrix(3, 3, "1., 0., 0., 0., 1., 0., 0., 0., 1.");
  const Entries valid = handWrittenEntries();
  const struct {
    std::string what;
    Entries entries;
    std::string key;
    std::vector<std::string> phrases;
  } cases[] = {
      {"missing matrix", without(valid, "M1"), "M1", {"is missing", "3x3"}},
      {"missing size", without(valid, "rgb_width"), "rgb_width", {"is missing"}},
      {"short distortion",
       with(valid, "D1", opencvMatrix(1, 4, "0., 0., 0., 0.")),
       "D1",
       {"1x5 matrix of doubles (distortion k1 k2 p1 p2 k3)", "got 1x4"}},
      {"matrix for a vector", with(valid, "T", identity), "T", {"3x1", "got 3x3"}},
      {"float matrix",
       with(valid, "M2", opencvMatrix(3, 3, "56,0,32,0,56,23,0,0,1", "f")),
       "M2",
       {"dt 'f'", "expected dt 'd'"}},
      {"plain sequence for a matrix",
       with(valid, "M1", "[ 56., 0., 31.5 ]"),
       "M1",
       {"opencv-matrix", "a sequence of 3 items"}},
      {"too little matrix data",
       with(valid, "M1", opencvMatrix(3, 3, "56., 0., 31.5, 0., 56.")),
       "M1",
       {"data holds 5 numbers for 3x3"}},
      {"real size", with(valid, "ir_width", "64.5"), "ir_width", {"integer", "64.5"}},
      {"text size", with(valid, "ir_height", "tall"), "ir_height", {"integer", "'tall'"}},
      {"zero size", with(valid, "rgb_height", "0"), "rgb_height", {"16..16384", "got 0"}},
      {"tiny size", with(valid, "rgb_height", "8"), "rgb_height", {"16..16384", "got 8"}},
      // Once ended in std::bad_alloc, naming no key.
      {"huge size",
       with(valid, "ir_width", "2147483647"),
       "ir_width",
       {"16..16384 (image size, px)", "got 2147483647"}},
      {"negative focal length",
       with(valid, "M1", opencvMatrix(3, 3, "-56., 0., 31.5, 0., 56., 23.5, 0., 0., 1.")),
       "M1",
       {"positive focal lengths", "-56"}},
      {"skew",
       with(valid, "M1", opencvMatrix(3, 3, "56., 0.5, 31.5, 0., 56., 23.5, 0., 0., 1.")),
       "M1",
       {"skew", "0.5"}},
      {"bad bottom row",
       with(valid, "M3", opencvMatrix(3, 3, "30., 0., 15.5, 0., 30., 11.5, 0., 0., 2.")),
       "M3",
       {"(2,2) = 2"}},
      {"principal point off the image",
       with(valid, "M1", opencvMatrix(3, 3, "56., 0., 70., 0., 56., 23.5, 0., 0., 1.")),
       "M1",
       {"principal point", "64x48"}},
      {"nan in a matrix",
       with(valid, "M1", opencvMatrix(3, 3, "56., 0., .Nan, 0., 56., 23.5, 0., 0., 1.")),
       "M1",
       {"non-finite", "(0,2)"}},
      {"infinite distortion",
       with(valid, "D2", opencvMatrix(1, 5, "-0.1, .Inf, 0., 0., 0.")),
       "D2",
       {"non-finite"}},
      {"scaled rotation",
       with(valid, "R", opencvMatrix(3, 3, "1.01, 0., 0., 0., 1.01, 0., 0., 0., 1.01")),
       "R",
       {"rotation matrix"}},
      {"reflection",
       with(valid, "R3", opencvMatrix(3, 3, "1., 0., 0., 0., 1., 0., 0., 0., -1.")),
       "R3",
       {"rotation matrix", "det R = -1"}},
      {"zero baseline",
       with(valid, "T", opencvMatrix(3, 1, "0., 0., 0.")),
       "T",
       {"5..1000 mm from the left one", "got 0 mm"}},
      {"nan translation",
       with(valid, "T3", opencvMatrix(3, 1, "0., .Nan, 0.")),
       "T3",
       {"non-finite"}},
      {"zero encoder counts",
       with(valid, "encoder_counts_per_rev", "0"),
       "encoder_counts_per_rev",
       {"positive", "got 0"}},
      {"fractional encoder counts",
       with(valid, "encoder_counts_per_rev", "4096.5"),
       "encoder_counts_per_rev",
       {"integer"}},
      {"negative circumference",
       with(valid, "wheel_circumference_mm", "-219.9"),
       "wheel_circumference_mm",
       {"positive", "-219.9"}},
      {"text circumference",
       with(valid, "wheel_circumference_mm", "abc"),
       "wheel_circumference_mm",
       {"number", "'abc'"}},
      {"infinite circumference",
       with(valid, "wheel_circumference_mm", ".Inf"),
       "wheel_circumference_mm",
       {"non-finite"}},
      {"zero plane normal",
       with(valid, "laser_plane", opencvMatrix(1, 4, "0., 0., 0., -300.")),
       "laser_plane",
       {"non-zero normal"}},
      {"short plane",
       with(valid, "laser_plane", opencvMatrix(1, 3, "0., 0., 1.")),
       "laser_plane",
       {"1x4", "got 1x3"}},
      {"telephoto focal length",
       with(valid, "M1", opencvMatrix(3, 3, "5600., 0., 31.5, 0., 5600., 23.5, 0., 0., 1.")),
       "M1",
       {"fx 0.1..20 times the image width, 6.4..1280 px for 64 px", "got fx 5600"}},
      {"fisheye focal length",
       with(valid, "M3", opencvMatrix(3, 3, "2., 0., 15.5, 0., 2., 11.5, 0., 0., 1.")),
       "M3",
       {"fx 0.1..20 times the image width", "got fx 2"}},
      {"non-square pixels",
       with(valid, "M1", opencvMatrix(3, 3, "56., 0., 31.5, 0., 168., 23.5, 0., 0., 1.")),
       "M1",
       {"fy 0.5..2 times fx", "fy 168"}},
      {"absurd distortion",
       with(valid, "D1", opencvMatrix(1, 5, "1e300, 1e300, 1e300, 1e300, 1e300")),
       "D1",
       {"scales the image corner's radius by", "within 0.25..4", "k1 1e+300"}},
      {"folding distortion",
       with(valid, "D2", opencvMatrix(1, 5, "-0.6, 0., 0., 0., 0.")),
       "D2",
       {"folds the lens model back", "increasing over the image", "k1 -0.6"}},
      {"strong tangential distortion",
       with(valid, "D3", opencvMatrix(1, 5, "0., 0., 0.2, 0., 0.")),
       "D3",
       {"tangential terms", "at most 10 %", "p1 0.2"}},
      {"stereo pair turned 180 deg",
       with(valid, "R", opencvMatrix(3, 3, "-1., 0., 0., 0., 1., 0., 0., 0., -1.")),
       "R",
       {"turns the right camera by 180 deg", "at most 30 deg"}},
      {"stereo pair turned 45 deg",
       with(valid, "R",
            opencvMatrix(3, 3,
                         "0.70710678118654757, 0., 0.70710678118654757, 0., 1., 0., "
                         "-0.70710678118654757, 0., 0.70710678118654757")),
       "R",
       {"turns the right camera by 45", "at most 30 deg"}},
      {"short baseline",
       with(valid, "T", opencvMatrix(3, 1, "-1., 0., 0.")),
       "T",
       {"5..1000 mm", "got 1 mm"}},
      {"long baseline",
       with(valid, "T", opencvMatrix(3, 1, "-1e6, 0., 0.")),
       "T",
       {"5..1000 mm", "got 1000000 mm"}},
      {"right camera on the left",
       with(valid, "T", opencvMatrix(3, 1, "60., 0., 0.")),
       "T",
       {"+x side", "180 deg off +x"}},
      {"vertical stereo pair",
       with(valid, "T", opencvMatrix(3, 1, "0., -60., 0.")),
       "T",
       {"+x side", "(0 60 0) mm, 90 deg off +x"}},
      {"colour camera looking back",
       with(valid, "R3", opencvMatrix(3, 3, "-1., 0., 0., 0., 1., 0., 0., 0., -1.")),
       "R3",
       {"turns the colour camera by 180 deg", "less than 90 deg"}},
      {"colour camera far away",
       with(valid, "T3", opencvMatrix(3, 1, "-3000., 0., 0.")),
       "T3",
       {"within 1000 mm", "got |T3| = 3000 mm"}},
      {"laser sheet along the optical axis",
       with(valid, "laser_plane", opencvMatrix(1, 4, "1., 0., 0.1, -30.")),
       "laser_plane",
       {"tilted 84.", "at most 45 deg"}},
      {"laser sheet behind the camera",
       with(valid, "laser_plane", opencvMatrix(1, 4, "0., 0., 1., 300.")),
       "laser_plane",
       {"10..10000 mm in front of it", "got z = -300 mm"}},
      {"laser sheet through the camera",
       with(valid, "laser_plane", opencvMatrix(1, 4, "0., 0., 2., 0.")),
       "laser_plane",
       {"10..10000 mm in front of it"}},
      {"absurd wheel",
       with(valid, "wheel_circumference_mm", "1e300"),
       "wheel_circumference_mm",
       {"up to 10000 (mm)", "got 1e+300"}},
      {"absurd nominal diameter",
       with(valid, "nominal_diameter_mm", "3e5"),
       "nominal_diameter_mm",
       {"10..10000 (mm)", "got 300000"}},
      {"zero nominal diameter",
       with(valid, "nominal_diameter_mm", "0."),
       "nominal_diameter_mm",
       {"positive"}},
  };
  TempDir directory;
  for (const auto& testCase : cases) {
    INFO(testCase.what);
    const std::string message = loadError(directory, yamlText(testCase.entries));
    INFO(message);
    CHECK(message.find((directory / "rig.yaml").string()) != std::string::npos);
    CHECK(message.find("key '" + testCase.key + "'") != std::string::npos);
    for (const std::string& phrase : testCase.phrases) {
      INFO(phrase);
      CHECK(message.find(phrase) != std::string::npos);
    }
  }
}

TEST_CASE("a rig at the physical bounds loads, one just beyond them does not", "[io][rig]") {
  using pipescan::geometry::rotationFromYawPitchRoll;
  using pipescan::io::validateRig;
  Rig edge = pipescan::testing::smallRig();
  // The right camera 5 mm to the right, turned 29.9 deg.
  edge.rightFromLeft.rotation = rotationFromYawPitchRoll(29.9, 0.0, 0.0);
  edge.rightFromLeft.translation = -(edge.rightFromLeft.rotation * Eigen::Vector3d(5.01, 0, 0));
  // A 16 px colour camera with a 157 deg pinhole field of view, turned 89 deg, 999 mm away.
  edge.rgb.widthPx = edge.rgb.heightPx = 16;
  edge.rgb.fx = 1.6;
  edge.rgb.fy = 3.2;
  edge.rgb.cx = edge.rgb.cy = 7.5;
  edge.rgb.distortion = {};
  edge.rgbFromLeft.rotation = rotationFromYawPitchRoll(89.0, 0.0, 0.0);
  edge.rgbFromLeft.translation = {999.0, 0.0, 0.0};
  // The laser sheet tilted 44.9 deg, crossing the optical axis 10 mm ahead.
  const Eigen::Vector3d normal =
      rotationFromYawPitchRoll(0.0, 44.9, 0.0) * Eigen::Vector3d::UnitZ();
  edge.laserPlane = pipescan::geometry::Plane{normal, -10.01 * normal.z()};
  TempDir directory;
  saveRig(edge, directory / "rig.yaml");
  requireSameRig(loadRig(directory / "rig.yaml"), edge);

  Rig beyond = edge;
  beyond.rightFromLeft.rotation = rotationFromYawPitchRoll(30.1, 0.0, 0.0);
  beyond.rightFromLeft.translation =
      -(beyond.rightFromLeft.rotation * Eigen::Vector3d(5.01, 0.0, 0.0));
  CHECK_THROWS_WITH(validateRig(beyond, "edge"), Catch::Contains("key 'R' turns"));
  beyond = edge;
  beyond.rightFromLeft.translation = -(edge.rightFromLeft.rotation * Eigen::Vector3d(4.99, 0, 0));
  CHECK_THROWS_WITH(validateRig(beyond, "edge"), Catch::Contains("key 'T' must place"));
  beyond = edge;
  beyond.rgb.fx = 1.5;
  CHECK_THROWS_WITH(validateRig(beyond, "edge"), Catch::Contains("key 'M3' must have fx"));
  beyond = edge;
  beyond.rgb.fy = 3.3;
  CHECK_THROWS_WITH(validateRig(beyond, "edge"), Catch::Contains("key 'M3' must have fy"));
  beyond = edge;
  beyond.rgbFromLeft.rotation = rotationFromYawPitchRoll(90.5, 0.0, 0.0);
  CHECK_THROWS_WITH(validateRig(beyond, "edge"), Catch::Contains("key 'R3' turns"));
  beyond = edge;
  beyond.rgbFromLeft.translation = {1001.0, 0.0, 0.0};
  CHECK_THROWS_WITH(validateRig(beyond, "edge"), Catch::Contains("key 'T3' must place"));
  beyond = edge;
  beyond.laserPlane->offset = -9.99 * normal.z();
  CHECK_THROWS_WITH(validateRig(beyond, "edge"), Catch::Contains("key 'laser_plane' must cross"));
  beyond = edge;
  const Eigen::Vector3d steeper =
      rotationFromYawPitchRoll(0.0, 45.1, 0.0) * Eigen::Vector3d::UnitZ();
  beyond.laserPlane = pipescan::geometry::Plane{steeper, -10.01 * steeper.z()};
  CHECK_THROWS_WITH(validateRig(beyond, "edge"), Catch::Contains("key 'laser_plane' is tilted"));
  beyond = edge;
  beyond.rgb.widthPx = 15;
  CHECK_THROWS_WITH(validateRig(beyond, "edge"), Catch::Contains("key 'rgb_width' must be 16.."));
}

TEST_CASE("the simulator's rigs and their lenses pass the physical checks", "[io][rig]") {
  for (const std::string& name : pipescan::sim::rigNames()) {
    INFO(name);
    CHECK_NOTHROW(pipescan::io::validateRig(pipescan::sim::makeRig(name), name));
  }
  // A lens as strong as the wide rig's but folding inside the image is refused: k3 turns the
  // polynomial back before the corner (normalised radius 1.84).
  Rig rig = pipescan::sim::makeRig("wide_600");
  rig.left.distortion.k3 = -0.02;
  CHECK_THROWS_WITH(pipescan::io::validateRig(rig, "wide"),
                    Catch::Contains("key 'D1' folds the lens model back"));
}

TEST_CASE("a key given twice in rig.yaml is refused", "[io][rig]") {
  TempDir directory;
  Entries entries = handWrittenEntries();
  entries.emplace_back("ir_width", "640");
  const std::string message = loadError(directory, yamlText(entries));
  CHECK_THAT(message, Catch::Contains("key 'ir_width'") && Catch::Contains("more than once"));
}

TEST_CASE("a rig.yaml that is no FileStorage YAML, or absent, is refused by name", "[io][rig]") {
  TempDir directory;
  const std::string path = (directory / "rig.yaml").string();
  for (const std::string& text : {std::string("ir_width = 64\nthis is not YAML: [\n"),
                                  std::string(""), std::string("\x89PNG\r\n\x1a\n\0\0", 10)}) {
    const std::string message = loadError(directory, text);
    INFO(message);
    CHECK_THAT(message, Catch::StartsWith(path) && Catch::Contains("not an OpenCV FileStorage"));
  }
  CHECK_THAT(loadError(directory, "%YAML:1.0\n---\n- 1\n- 2\n"), Catch::Contains("holds no keys"));
  CHECK_THAT(loadError(directory, "%YAML:1.0\n---\n"), Catch::Contains("holds no keys"));
  CHECK_THROWS_WITH(loadRig(directory / "absent.yaml"),
                    Catch::Contains("absent.yaml") && Catch::Contains("does not exist"));
  CHECK_THROWS_AS(loadRig(directory.path()), InputError);
}

TEST_CASE("saveRig refuses a rig it could not load back and names the key", "[io][rig]") {
  TempDir directory;
  Rig rig = pipescan::testing::smallRig();
  rig.rightFromLeft.rotation(0, 0) = 1.5;
  CHECK_THROWS_AS(saveRig(rig, directory / "rig.yaml"), InputError);
  CHECK_THROWS_WITH(saveRig(rig, directory / "rig.yaml"), Catch::Contains("key 'R'"));
  CHECK_FALSE(std::filesystem::exists(directory / "rig.yaml"));

  rig = pipescan::testing::smallRig();
  rig.right.widthPx = 32;  // rig.yaml has one IR size for both cameras
  CHECK_THROWS_WITH(saveRig(rig, directory / "rig.yaml"), Catch::Contains("key 'ir_width'"));
}

TEST_CASE("saveRig replaces an existing rig.yaml and reports unwritable paths", "[io][rig]") {
  TempDir directory;
  Rig rig = pipescan::testing::smallRig();
  saveRig(rig, directory / "rig.yaml");
  rig.encoderCountsPerRev = 1024;
  saveRig(rig, directory / "rig.yaml");
  CHECK(loadRig(directory / "rig.yaml").encoderCountsPerRev == 1024);
  const auto unwritable = directory / "no-such-folder" / "rig.yaml";
  CHECK_THROWS_WITH(saveRig(rig, unwritable), Catch::Contains(unwritable.string()));
}
