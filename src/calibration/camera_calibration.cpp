#include "pipescan/calibration/camera_calibration.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "pipescan/common/input_error.h"
#include "view_selection.h"

namespace pipescan::calibration {

namespace {

struct MonoSolution {
  cv::Mat cameraMatrix;
  cv::Mat distortion;
  std::vector<cv::Mat> rotations;
  std::vector<cv::Mat> translations;
  cv::Mat sigmaIntrinsics;
  std::vector<double> viewRmsPx;
  double rmsPx = 0.0;
};

MonoSolution solve(const std::vector<std::vector<cv::Point3f>>& objectPoints,
                   const std::vector<std::vector<cv::Point2f>>& imagePoints, cv::Size imageSize,
                   CameraRole role) {
  MonoSolution solution;
  cv::Mat sigmaExtrinsics;
  cv::Mat viewErrors;
  try {
    solution.rmsPx = cv::calibrateCamera(
        objectPoints, imagePoints, imageSize, solution.cameraMatrix, solution.distortion,
        solution.rotations, solution.translations, solution.sigmaIntrinsics, sigmaExtrinsics,
        viewErrors, 0,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, DBL_EPSILON));
  } catch (const cv::Exception& error) {
    throw InputError(std::string(cameraName(role)) +
                     " camera: the calibration did not converge (OpenCV: " + error.err +
                     "); the views are probably degenerate (all boards parallel to the image)");
  }
  solution.viewRmsPx.assign(viewErrors.begin<double>(), viewErrors.end<double>());
  if (!cv::checkRange(solution.cameraMatrix) || !cv::checkRange(solution.distortion) ||
      !std::isfinite(solution.rmsPx)) {
    throw InputError(std::string(cameraName(role)) +
                     " camera: the calibration diverged (non-finite parameters); the views are "
                     "probably degenerate (all boards parallel to the image)");
  }
  return solution;
}

// `used` without the positions `outliers` lists.
std::vector<std::size_t> withoutOutliers(const std::vector<std::size_t>& used,
                                         const std::vector<std::size_t>& outliers) {
  std::vector<std::size_t> kept;
  for (std::size_t k = 0; k < used.size(); ++k) {
    if (std::find(outliers.begin(), outliers.end(), k) == outliers.end()) kept.push_back(used[k]);
  }
  return kept;
}

// Names every capture's view and classifies its detection; returns the captures whose board
// was found, and sets the image size, which every image of the camera must share.
std::vector<std::size_t> foundViews(const std::vector<CaptureDetections>& captures, CameraRole role,
                                    std::vector<ViewReport>& views, int& widthPx, int& heightPx) {
  widthPx = 0;
  heightPx = 0;
  std::string sizeSource;
  std::vector<std::size_t> candidates;
  for (std::size_t i = 0; i < captures.size(); ++i) {
    ViewReport& view = views[i];
    view.name = captures[i].name;
    const std::optional<BoardDetection>& detection = captures[i].of(role);
    if (!detection) continue;  // NoImage
    if (widthPx == 0) {
      widthPx = detection->imageWidthPx;
      heightPx = detection->imageHeightPx;
      sizeSource = captures[i].name;
    } else if (detection->imageWidthPx != widthPx || detection->imageHeightPx != heightPx) {
      throw InputError(std::string(cameraName(role)) + " image of capture '" + captures[i].name +
                       "' is " + std::to_string(detection->imageWidthPx) + "x" +
                       std::to_string(detection->imageHeightPx) + ", but that of '" + sizeSource +
                       "' is " + std::to_string(widthPx) + "x" + std::to_string(heightPx) +
                       ": one camera's images must all be the same size");
    }
    if (classifyDetection(*detection, view)) candidates.push_back(i);
  }
  return candidates;
}

// Throws InputError when fewer than options.minViews views are usable, saying why the others
// are not (and hinting at the board size when the board was found nowhere).
void requireEnoughViews(const std::vector<CaptureDetections>& captures, CameraRole role,
                        const Chessboard& board, const ViewSelectionOptions& options,
                        const std::vector<ViewReport>& views, std::size_t usedCount) {
  if (static_cast<int>(usedCount) >= options.minViews) return;
  const bool neverFound =
      std::none_of(captures.begin(), captures.end(), [&](const CaptureDetections& capture) {
        const auto& detection = capture.of(role);
        return detection && detection->status != DetectionStatus::NotFound;
      });
  throw InputError(
      std::string(cameraName(role)) + " camera: only " + std::to_string(usedCount) +
      " usable views of " + std::to_string(captures.size()) + " captures (" +
      summariseViews(views) + "), at least " + std::to_string(options.minViews) + " are needed" +
      (neverFound ? "; the board was found in no image: check that --board " +
                        std::to_string(board.columns) + "x" + std::to_string(board.rows) +
                        " counts the inner corners (squares minus one)"
                  : std::string()));
}

// Solves with the views `used`, drops outlier views (marked in `views`) and solves again, at
// most four times; `used` keeps the views of the returned solution.
MonoSolution solveWithoutOutliers(const std::vector<CaptureDetections>& captures, CameraRole role,
                                  const Chessboard& board, const ViewSelectionOptions& options,
                                  cv::Size imageSize, std::vector<ViewReport>& views,
                                  std::vector<std::size_t>& used) {
  const std::vector<cv::Point3f> boardPoints = boardObjectPoints(board);
  MonoSolution solution;
  for (int round = 0;; ++round) {
    std::vector<std::vector<cv::Point3f>> objectPoints(used.size(), boardPoints);
    std::vector<std::vector<cv::Point2f>> imagePoints;
    imagePoints.reserve(used.size());
    for (std::size_t i : used) imagePoints.push_back(toPoints(*captures[i].of(role)));
    solution = solve(objectPoints, imagePoints, imageSize, role);
    if (round >= 4) break;
    const std::vector<std::size_t> outliers =
        findOutliers(solution.viewRmsPx, options, static_cast<int>(used.size()));
    if (outliers.empty()) break;
    for (std::size_t k : outliers) markOutlier(views[used[k]], solution.viewRmsPx, k, options);
    used = withoutOutliers(used, outliers);
  }
  return solution;
}

// The camera model and the used views' reports and board poses of `solution`.
void storeSolution(const MonoSolution& solution, const std::vector<CaptureDetections>& captures,
                   const Chessboard& board, const std::vector<std::size_t>& used, int widthPx,
                   int heightPx, CameraCalibration& result) {
  geometry::CameraModel& camera = result.camera;
  camera.widthPx = widthPx;
  camera.heightPx = heightPx;
  camera.fx = solution.cameraMatrix.at<double>(0, 0);
  camera.fy = solution.cameraMatrix.at<double>(1, 1);
  camera.cx = solution.cameraMatrix.at<double>(0, 2);
  camera.cy = solution.cameraMatrix.at<double>(1, 2);
  const cv::Mat d = solution.distortion.reshape(1, 1);
  camera.distortion = {d.at<double>(0), d.at<double>(1), d.at<double>(2), d.at<double>(3),
                       d.at<double>(4)};
  for (int k = 0; k < 9 && k < solution.sigmaIntrinsics.rows; ++k) {
    result.sigma[static_cast<std::size_t>(k)] = solution.sigmaIntrinsics.at<double>(k);
  }
  result.rmsPx = solution.rmsPx;
  result.coverage = CornerCoverage(widthPx, heightPx);
  for (std::size_t k = 0; k < used.size(); ++k) {
    const std::size_t i = used[k];
    ViewReport& view = result.views[i];
    view.status = ViewStatus::Used;
    view.rmsPx = solution.viewRmsPx[k];
    view.detail.clear();
    cv::Mat rotation;
    cv::Rodrigues(solution.rotations[k], rotation);
    cv::cv2eigen(rotation, result.cameraFromBoard[i].rotation);
    cv::Mat translation = solution.translations[k];
    result.cameraFromBoard[i].translation = {translation.at<double>(0), translation.at<double>(1),
                                             translation.at<double>(2)};
    result.coverage.add(captures[i].of(result.role)->cornersPx);
    result.cornersUsed += board.cornerCount();
  }
  result.viewsUsed = static_cast<int>(used.size());
}

}  // namespace

double meanCornerDistancePx(const BoardDetection& a, const BoardDetection& b) {
  const std::size_t count = std::min(a.cornersPx.size(), b.cornersPx.size());
  if (count == 0) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < count; ++i) sum += (a.cornersPx[i] - b.cornersPx[i]).norm();
  return sum / static_cast<double>(count);
}

CameraCalibration calibrateCamera(const std::vector<CaptureDetections>& captures, CameraRole role,
                                  const Chessboard& board, const ViewSelectionOptions& options) {
  CameraCalibration result;
  result.role = role;
  result.views.resize(captures.size());
  result.cameraFromBoard.resize(captures.size());

  int widthPx = 0;
  int heightPx = 0;
  const std::vector<std::size_t> candidates =
      foundViews(captures, role, result.views, widthPx, heightPx);
  const double minSeparationPx = options.minViewSeparation * std::hypot(widthPx, heightPx);
  std::vector<std::size_t> used = selectDistinctViews(
      candidates, result.views,
      [&](std::size_t i) -> const BoardDetection& { return *captures[i].of(role); },
      minSeparationPx);
  for (std::size_t i : used) result.views[i].status = ViewStatus::Used;
  requireEnoughViews(captures, role, board, options, result.views, used.size());

  const MonoSolution solution = solveWithoutOutliers(
      captures, role, board, options, cv::Size(widthPx, heightPx), result.views, used);
  storeSolution(solution, captures, board, used, widthPx, heightPx, result);
  return result;
}

}  // namespace pipescan::calibration
