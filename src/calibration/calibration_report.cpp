#include "pipescan/calibration/calibration_report.h"

#include <algorithm>
#include <cmath>

#include "text_format.h"

namespace pipescan::calibration {

namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

int countViews(const std::vector<ViewReport>& views, ViewStatus status) {
  return static_cast<int>(std::count_if(
      views.begin(), views.end(), [&](const ViewReport& view) { return view.status == status; }));
}

void appendViews(std::string& text, const std::vector<ViewReport>& views) {
  const int noImage = countViews(views, ViewStatus::NoImage);
  const int rejected =
      static_cast<int>(views.size()) - noImage - countViews(views, ViewStatus::Used);
  text += formatText(
      "  views (%d rejected%s):\n", rejected,
      noImage > 0 ? (", " + std::to_string(noImage) + " captures without an image").c_str() : "");
  for (const ViewReport& view : views) {
    if (view.status == ViewStatus::NoImage) continue;
    if (view.status == ViewStatus::Used) {
      text += formatText("    %-16s used      %6s px\n", view.name.c_str(),
                         numberText(view.rmsPx, 3).c_str());
    } else {
      text += formatText("    %-16s rejected  %s: %s\n", view.name.c_str(), toString(view.status),
                         view.detail.c_str());
    }
  }
}

void appendCamera(std::string& text, const CameraCalibration& calibration) {
  const geometry::CameraModel& camera = calibration.camera;
  text += formatText("%s camera, %dx%d: %d views used, RMS reprojection error %s px\n",
                     cameraName(calibration.role), camera.widthPx, camera.heightPx,
                     calibration.viewsUsed, numberText(calibration.rmsPx, 3).c_str());
  const auto& s = calibration.sigma;
  text += formatText("  fx %s +- %s  fy %s +- %s  cx %s +- %s  cy %s +- %s px\n",
                     numberText(camera.fx, 2).c_str(), numberText(s[0], 2).c_str(),
                     numberText(camera.fy, 2).c_str(), numberText(s[1], 2).c_str(),
                     numberText(camera.cx, 2).c_str(), numberText(s[2], 2).c_str(),
                     numberText(camera.cy, 2).c_str(), numberText(s[3], 2).c_str());
  const geometry::Distortion& d = camera.distortion;
  text += formatText("  k1 %s  k2 %s  p1 %s  p2 %s  k3 %s\n", numberText(d.k1, 5).c_str(),
                     numberText(d.k2, 5).c_str(), numberText(d.p1, 6).c_str(),
                     numberText(d.p2, 6).c_str(), numberText(d.k3, 6).c_str());
  text += formatText("  coverage: corners in %s %% of the image\n",
                     numberText(calibration.coverage.coveredPct(), 0).c_str());
  const std::string map = calibration.coverage.map();
  std::size_t start = 0;
  while (start < map.size()) {
    const std::size_t end = map.find('\n', start);
    text += formatText("    %s\n", map.substr(start, end - start).c_str());
    start = end + 1;
  }
  const std::string hint = calibration.coverage.hint();
  if (!hint.empty()) text += formatText("  %s\n", hint.c_str());
  appendViews(text, calibration.views);
}

void appendLens(std::string& text, const char* name, const geometry::CameraModel& camera) {
  const geometry::Distortion& d = camera.distortion;
  text += formatText("    %-8s fx %s  fy %s  cx %s  cy %s px;  k1 %s  k2 %s  p1 %s  p2 %s  k3 %s\n",
                     name, numberText(camera.fx, 2).c_str(), numberText(camera.fy, 2).c_str(),
                     numberText(camera.cx, 2).c_str(), numberText(camera.cy, 2).c_str(),
                     numberText(d.k1, 5).c_str(), numberText(d.k2, 5).c_str(),
                     numberText(d.p1, 6).c_str(), numberText(d.p2, 6).c_str(),
                     numberText(d.k3, 6).c_str());
}

void appendPair(std::string& text, const StereoCalibration& pair) {
  text += formatText("%s / %s pair: %d captures used, RMS reprojection error %s px\n",
                     cameraName(pair.first), cameraName(pair.second), pair.pairsUsed,
                     numberText(pair.rmsPx, 3).c_str());
  if (pair.refinedIntrinsics) {
    text += "  both cameras refined with the pair (these are written to the rig):\n";
    appendLens(text, cameraName(pair.first), pair.firstCamera);
    appendLens(text, cameraName(pair.second), pair.secondCamera);
  }
  const Eigen::Vector3d& t = pair.secondFromFirst.translation;
  const Eigen::Vector3d angles = yawPitchRollDeg(pair.secondFromFirst.rotation);
  text += formatText("  baseline %s mm  T (%s, %s, %s) mm\n",
                     numberText(pair.baselineMm(), 3).c_str(), numberText(t.x(), 3).c_str(),
                     numberText(t.y(), 3).c_str(), numberText(t.z(), 3).c_str());
  text += formatText("  R: yaw %s  pitch %s  roll %s deg\n", numberText(angles.x(), 3).c_str(),
                     numberText(angles.y(), 3).c_str(), numberText(angles.z(), 3).c_str());
  appendViews(text, pair.views);
}

}  // namespace

Eigen::Vector3d yawPitchRollDeg(const Eigen::Matrix3d& rotation) {
  // R = Ry(a) Rx(b) Rz(c): R(1,2) = -sin b, R(0,2) / R(2,2) = tan a, R(1,0) / R(1,1) = tan c.
  const double pitch = std::asin(std::clamp(-rotation(1, 2), -1.0, 1.0));
  const double yaw = std::atan2(rotation(0, 2), rotation(2, 2));
  const double roll = std::atan2(rotation(1, 0), rotation(1, 1));
  return Eigen::Vector3d(yaw, pitch, roll) * kDegPerRad;
}

std::string formatCalibrationReport(const RigCalibration& calibration) {
  std::string text;
  text += formatText("board: %s\n\n", calibration.board.describe().c_str());
  appendCamera(text, calibration.left);
  text += '\n';
  appendCamera(text, calibration.right);
  text += '\n';
  appendPair(text, calibration.stereo);
  if (calibration.rgb) {
    text += '\n';
    appendCamera(text, *calibration.rgb);
  }
  if (calibration.rgbPose) {
    text += '\n';
    appendPair(text, *calibration.rgbPose);
  }
  text += '\n';
  if (calibration.problems.empty()) {
    text += "no problems found\n";
  }
  for (const CalibrationProblem& problem : calibration.problems) {
    text +=
        formatText("%s: %s\n", problem.blocking ? "REFUSED" : "warning", problem.message.c_str());
  }
  return text;
}

}  // namespace pipescan::calibration
