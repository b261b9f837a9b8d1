#include "pipescan/calibration/rig_calibration.h"

#include <algorithm>
#include <cmath>

#include "pipescan/common/input_error.h"
#include "text_format.h"

namespace pipescan::calibration {

namespace {

// The lens polynomial must be invertible over the whole image, or rays near the border are
// undefined: a fit extrapolated beyond its corners can fold back inside the image.
std::optional<Eigen::Vector2d> firstFoldedBorderPixel(const geometry::CameraModel& camera) {
  const double right = camera.widthPx - 1.0;
  const double bottom = camera.heightPx - 1.0;
  const auto invertible = [&](double u, double v) {
    const Eigen::Vector2d pixel(u, v);
    const auto ray = camera.unproject(pixel);
    return ray && (camera.normalizedToPixel(camera.distort(*ray)) - pixel).norm() < 1e-3;
  };
  for (double u = 0.0; u <= right; u += 4.0) {
    if (!invertible(u, 0.0)) return Eigen::Vector2d(u, 0.0);
    if (!invertible(u, bottom)) return Eigen::Vector2d(u, bottom);
  }
  for (double v = 0.0; v <= bottom; v += 4.0) {
    if (!invertible(0.0, v)) return Eigen::Vector2d(0.0, v);
    if (!invertible(right, v)) return Eigen::Vector2d(right, v);
  }
  if (!invertible(right, bottom)) return Eigen::Vector2d(right, bottom);
  return std::nullopt;
}

void judgeCamera(const CameraCalibration& calibration, const RigCalibrationOptions& options,
                 std::vector<CalibrationProblem>& problems) {
  const std::string name = std::string(cameraName(calibration.role)) + " camera: ";
  const geometry::CameraModel& camera = calibration.camera;
  if (calibration.rmsPx > options.maxRmsPx) {
    problems.push_back({true, name + formatText("RMS reprojection error %.2f px exceeds %.2f px: "
                                                "check the views (sharp, board flat, well lit)",
                                                calibration.rmsPx, options.maxRmsPx)});
  }
  if (calibration.viewsUsed < options.minViewsPerCamera) {
    problems.push_back({true, name + "only " + std::to_string(calibration.viewsUsed) +
                                  " views used, at least " +
                                  std::to_string(options.minViewsPerCamera) +
                                  " are needed: take more views at different tilts and places"});
  }
  if (const auto folded = firstFoldedBorderPixel(camera)) {
    problems.push_back(
        {true, name + formatText("the fitted lens distortion folds back at pixel (%.0f, %.0f), so "
                                 "rays near the image border are undefined: add views with the "
                                 "board in the image corners",
                                 folded->x(), folded->y())});
  }
  if (calibration.coverage.coveredPct() < options.minCoveragePct) {
    const std::string hint = calibration.coverage.hint();
    problems.push_back({false, name +
                                   formatText("corners cover only %.0f %% of the image",
                                              calibration.coverage.coveredPct()) +
                                   (hint.empty() ? std::string() : "; " + hint)});
  }
  const double offCentreX = std::abs(camera.cx - (camera.widthPx - 1) / 2.0) / camera.widthPx;
  const double offCentreY = std::abs(camera.cy - (camera.heightPx - 1) / 2.0) / camera.heightPx;
  if (offCentreX > 0.1 || offCentreY > 0.1) {
    problems.push_back({false, name + formatText("principal point (%.1f, %.1f) px is far from the "
                                                 "image centre: unusual for this lens, check the "
                                                 "coverage",
                                                 camera.cx, camera.cy)});
  }
  if (std::abs(camera.fx / camera.fy - 1.0) > 0.02) {
    problems.push_back({false, name + formatText("fx %.1f and fy %.1f px differ by more than 2 %%: "
                                                 "unusual for square pixels, check the views",
                                                 camera.fx, camera.fy)});
  }
}

void judgePair(const StereoCalibration& pair, const RigCalibrationOptions& options,
               std::vector<CalibrationProblem>& problems) {
  const std::string name =
      std::string(cameraName(pair.first)) + " / " + cameraName(pair.second) + " pair: ";
  if (pair.rmsPx > options.maxRmsPx) {
    problems.push_back({true, name + formatText("RMS reprojection error %.2f px exceeds %.2f px: "
                                                "are the images synchronised pairs?",
                                                pair.rmsPx, options.maxRmsPx)});
  }
  if (pair.pairsUsed < options.minPairs) {
    problems.push_back({true, name + "only " + std::to_string(pair.pairsUsed) +
                                  " captures show the whole board in both cameras, at least " +
                                  std::to_string(options.minPairs) + " are needed"});
  }
}

}  // namespace

bool RigCalibration::acceptable() const {
  return std::none_of(problems.begin(), problems.end(),
                      [](const CalibrationProblem& problem) { return problem.blocking; });
}

geometry::Rig RigCalibration::apply(const geometry::Rig& base) const {
  geometry::Rig rig = base;
  rig.left = stereo.firstCamera;
  rig.right = stereo.secondCamera;
  rig.rightFromLeft = stereo.secondFromFirst;
  if (rgb && rgbPose) {
    rig.rgb = rgb->camera;
    rig.rgbFromLeft = rgbPose->secondFromFirst;
  }
  return rig;
}

RigCalibration calibrateRig(const std::vector<CaptureDetections>& captures, const Chessboard& board,
                            const RigCalibrationOptions& options) {
  RigCalibration result;
  result.board = board;
  result.left = calibrateCamera(captures, CameraRole::Left, board, options.views);
  result.right = calibrateCamera(captures, CameraRole::Right, board, options.views);
  result.stereo = calibrateStereoPair(captures, result.left, result.right, board,
                                      PairIntrinsics::Refined, options.views);

  std::vector<CalibrationProblem> problems;
  judgeCamera(result.left, options, problems);
  judgeCamera(result.right, options, problems);
  judgePair(result.stereo, options, problems);
  for (const auto& [camera, role] : {std::pair{&result.stereo.firstCamera, CameraRole::Left},
                                     std::pair{&result.stereo.secondCamera, CameraRole::Right}}) {
    if (const auto folded = firstFoldedBorderPixel(*camera)) {
      problems.push_back({true, formatText("%s camera as refined with the pair: the lens "
                                           "distortion folds back at pixel (%.0f, %.0f): add "
                                           "pairs with the board near the image corners",
                                           cameraName(role), folded->x(), folded->y())});
    }
  }
  const Eigen::Vector3d& t = result.stereo.secondFromFirst.translation;
  if (!(t.x() < 0.0 && std::abs(t.x()) > 0.8 * t.norm())) {
    problems.push_back(
        {true,
         formatText("left IR / right IR pair: T = (%.1f, %.1f, %.1f) mm, but the right camera "
                    "must sit to the right of the left one (T.x < 0, |T.x| dominant): are the "
                    "left and right images swapped?",
                    t.x(), t.y(), t.z())});
  }
  if (options.expectedBaselineMm) {
    const double expectedMm = *options.expectedBaselineMm;
    const double baselineMm = result.stereo.baselineMm();
    if (std::abs(baselineMm - expectedMm) > std::max(1.0, 0.02 * expectedMm)) {
      problems.push_back(
          {true,
           formatText("left IR / right IR pair: baseline %.2f mm, but the rig's is %.2f mm: a "
                      "rig does not change its baseline, a wrong --square scales it "
                      "(measured/expected = %.4f)",
                      baselineMm, expectedMm, baselineMm / expectedMm)});
    }
  }

  const bool anyColour = std::any_of(captures.begin(), captures.end(),
                                     [](const CaptureDetections& capture) { return capture.rgb; });
  if (anyColour) {
    try {
      result.rgb = calibrateCamera(captures, CameraRole::Rgb, board, options.views);
      judgeCamera(*result.rgb, options, problems);
      // The colour pose is solved against the left camera as the IR pair refined it.
      CameraCalibration left = result.left;
      left.camera = result.stereo.firstCamera;
      result.rgbPose = calibrateStereoPair(captures, left, *result.rgb, board,
                                           PairIntrinsics::Fixed, options.views);
      judgePair(*result.rgbPose, options, problems);
    } catch (const InputError& error) {
      problems.push_back({true, std::string(error.what())});
    }
  }
  std::stable_partition(problems.begin(), problems.end(),
                        [](const CalibrationProblem& problem) { return problem.blocking; });
  result.problems = std::move(problems);
  return result;
}

}  // namespace pipescan::calibration
