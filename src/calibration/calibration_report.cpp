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
      text += formatText("    %-16s used      %6.3f px\n", view.name.c_str(), view.rmsPx);
    } else {
      text += formatText("    %-16s rejected  %s: %s\n", view.name.c_str(), toString(view.status),
                         view.detail.c_str());
    }
  }
}

void appendCamera(std::string& text, const CameraCalibration& calibration) {
  const geometry::CameraModel& camera = calibration.camera;
  text += formatText("%s camera, %dx%d: %d views used, RMS reprojection error %.3f px\n",
                     cameraName(calibration.role), camera.widthPx, camera.heightPx,
                     calibration.viewsUsed, calibration.rmsPx);
  const auto& s = calibration.sigma;
  text += formatText("  fx %.2f +- %.2f  fy %.2f +- %.2f  cx %.2f +- %.2f  cy %.2f +- %.2f px\n",
                     camera.fx, s[0], camera.fy, s[1], camera.cx, s[2], camera.cy, s[3]);
  const geometry::Distortion& d = camera.distortion;
  text +=
      formatText("  k1 %.5f  k2 %.5f  p1 %.6f  p2 %.6f  k3 %.6f\n", d.k1, d.k2, d.p1, d.p2, d.k3);
  text += formatText("  coverage: corners in %.0f %% of the image\n",
                     calibration.coverage.coveredPct());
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
  text += formatText(
      "    %-8s fx %.2f  fy %.2f  cx %.2f  cy %.2f px;  k1 %.5f  k2 %.5f  p1 %.6f  "
      "p2 %.6f  k3 %.6f\n",
      name, camera.fx, camera.fy, camera.cx, camera.cy, d.k1, d.k2, d.p1, d.p2, d.k3);
}

void appendPair(std::string& text, const StereoCalibration& pair) {
  text += formatText("%s / %s pair: %d captures used, RMS reprojection error %.3f px\n",
                     cameraName(pair.first), cameraName(pair.second), pair.pairsUsed, pair.rmsPx);
  if (pair.refinedIntrinsics) {
    text += "  both cameras refined with the pair (these are written to the rig):\n";
    appendLens(text, cameraName(pair.first), pair.firstCamera);
    appendLens(text, cameraName(pair.second), pair.secondCamera);
  }
  const Eigen::Vector3d& t = pair.secondFromFirst.translation;
  const Eigen::Vector3d angles = yawPitchRollDeg(pair.secondFromFirst.rotation);
  text += formatText("  baseline %.3f mm  T (%.3f, %.3f, %.3f) mm\n", pair.baselineMm(), t.x(),
                     t.y(), t.z());
  text +=
      formatText("  R: yaw %.3f  pitch %.3f  roll %.3f deg\n", angles.x(), angles.y(), angles.z());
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
