#include "io/io_test_data.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include <opencv2/core.hpp>

#include "pipescan/geometry/rigid_transform.h"

namespace pipescan::testing {

geometry::Rig smallRig() {
  geometry::Rig rig;
  geometry::CameraModel camera;
  camera.widthPx = 64;
  camera.heightPx = 48;
  camera.fx = 56.0 + 1.0 / 3.0;
  camera.fy = 56.0 + 2.0 / 3.0;
  camera.cx = 31.5 + 1e-7;
  camera.cy = 23.5 - 1.0 / 7.0;
  camera.distortion = {-0.12 + 1e-13, 0.02, 1.0 / 3.0 * 1e-4, -2.0 / 7.0 * 1e-4, -0.002};
  rig.left = camera;
  camera.cx = 32.1;
  camera.cy = 23.9;
  camera.distortion = {-0.125, 0.021, 0.0, 1e-5, -0.0021};
  rig.right = camera;
  camera.widthPx = 32;
  camera.heightPx = 24;
  camera.fx = camera.fy = 30.0 + 1.0 / 9.0;
  camera.cx = 15.5;
  camera.cy = 11.75;
  camera.distortion = {0.05, -0.01, 0.0, 0.0, 0.0};
  rig.rgb = camera;
  rig.rightFromLeft.rotation = geometry::rotationFromYawPitchRoll(-0.31, 0.22, 0.17);
  rig.rightFromLeft.translation = {-60.0 - 1.0 / 3.0, 0.25, -0.1};
  rig.rgbFromLeft.rotation = geometry::rotationFromYawPitchRoll(0.4, -0.5, 1.0 / 3.0);
  rig.rgbFromLeft.translation = {-30.0, 12.0 + 1.0 / 3.0, 2.0};
  rig.laserPlane = geometry::Plane::fromCoefficients(0.0087, -0.004, 1.0, -300.0 - 1.0 / 3.0);
  rig.encoderCountsPerRev = 4096;
  rig.wheelCircumferenceMm = 219.9114857512855;
  rig.nominalDiameterMm = 300.0 + 1.0 / 3.0;
  return rig;
}

FrameSet syntheticFrame(const geometry::Rig& rig, std::int64_t index, bool withColour) {
  cv::RNG random(static_cast<std::uint64_t>(index) * 7919u + 17u);
  FrameSet frame;
  frame.index = index;
  frame.timestampNs = 1'000'000'000 + 33'333'333 * index;
  frame.encoderCounts = -500 + 137 * index;
  frame.left.create(rig.left.heightPx, rig.left.widthPx, CV_8UC1);
  frame.right.create(rig.right.heightPx, rig.right.widthPx, CV_8UC1);
  random.fill(frame.left, cv::RNG::UNIFORM, 0, 256);
  random.fill(frame.right, cv::RNG::UNIFORM, 0, 256);
  if (withColour) {
    frame.rgb.create(rig.rgb.heightPx, rig.rgb.widthPx, CV_8UC3);
    random.fill(frame.rgb, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
  }
  return frame;
}

std::string readText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("test cannot read " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void writeText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("test cannot write " + path.string());
}

std::vector<std::string> readLines(const std::filesystem::path& path) {
  std::istringstream text(readText(path));
  std::vector<std::string> lines;
  for (std::string line; std::getline(text, line);) lines.push_back(line);
  return lines;
}

void writeLines(const std::filesystem::path& path, const std::vector<std::string>& lines,
                const std::string& lineEnd) {
  std::string text;
  for (const std::string& line : lines) text += line + lineEnd;
  writeText(path, text);
}

}  // namespace pipescan::testing
