#include "pipescan/calibration/stereo_calibration.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "pipescan/common/input_error.h"
#include "view_selection.h"

namespace pipescan::calibration {

namespace {

cv::Mat intrinsicMat(const geometry::CameraModel& camera) {
  cv::Mat matrix;
  cv::eigen2cv(camera.intrinsicMatrix(), matrix);
  return matrix;
}

cv::Mat distortionMat(const geometry::CameraModel& camera) {
  const geometry::Distortion& d = camera.distortion;
  return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
}

geometry::CameraModel withIntrinsics(geometry::CameraModel camera, const cv::Mat& matrix,
                                     const cv::Mat& distortion) {
  camera.fx = matrix.at<double>(0, 0);
  camera.fy = matrix.at<double>(1, 1);
  camera.cx = matrix.at<double>(0, 2);
  camera.cy = matrix.at<double>(1, 2);
  const cv::Mat d = distortion.reshape(1, 1);
  camera.distortion = {d.at<double>(0), d.at<double>(1), d.at<double>(2), d.at<double>(3),
                       d.at<double>(4)};
  return camera;
}

std::string pairName(CameraRole first, CameraRole second) {
  return std::string(cameraName(first)) + " / " + cameraName(second);
}

// Why a capture cannot serve as a pair, from each camera's own view report; true if it can.
bool classifyPair(const ViewReport& firstView, const ViewReport& secondView, CameraRole first,
                  CameraRole second, ViewReport& pairView) {
  // A camera without an image says more than the other camera's rejection.
  for (const auto& [view, role] : {std::pair{&firstView, first}, std::pair{&secondView, second}}) {
    if (view->status != ViewStatus::NoImage) continue;
    pairView.status = ViewStatus::NoImage;
    pairView.detail = std::string(cameraName(role)) + ": no image";
    return false;
  }
  for (const auto& [view, role] : {std::pair{&firstView, first}, std::pair{&secondView, second}}) {
    const ViewStatus status = view->status;
    if (status == ViewStatus::Used || status == ViewStatus::TooSimilar) continue;
    pairView.status = status;
    pairView.detail = std::string(cameraName(role)) + ": " + view->detail;
    return false;
  }
  return true;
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

// One cv::stereoCalibrate of the captures `used`, and each pair's combined RMS.
struct PairSolution {
  cv::Mat firstMatrix;
  cv::Mat firstDistortion;
  cv::Mat secondMatrix;
  cv::Mat secondDistortion;
  cv::Mat rotation;
  cv::Mat translation;
  double rmsPx = 0.0;
  std::vector<double> pairRmsPx;
};

// Solves the pose of the second camera from the first with the captures `used`, each time
// starting from the cameras' own calibrations, so that an outlier's pull on a refined lens
// model does not outlive the outlier. Throws InputError when it does not converge.
void solvePair(const std::vector<CaptureDetections>& captures, const StereoCalibration& result,
               const CameraCalibration& firstCamera, const CameraCalibration& secondCamera,
               const std::vector<cv::Point3f>& boardPoints, int flags,
               const std::vector<std::size_t>& used, PairSolution& solution) {
  std::vector<std::vector<cv::Point3f>> objectPoints(used.size(), boardPoints);
  std::vector<std::vector<cv::Point2f>> firstPoints;
  std::vector<std::vector<cv::Point2f>> secondPoints;
  for (std::size_t i : used) {
    firstPoints.push_back(toPoints(*captures[i].of(result.first)));
    secondPoints.push_back(toPoints(*captures[i].of(result.second)));
  }
  cv::Mat essential;
  cv::Mat fundamental;
  cv::Mat viewErrors;
  solution.firstMatrix = intrinsicMat(firstCamera.camera);
  solution.firstDistortion = distortionMat(firstCamera.camera);
  solution.secondMatrix = intrinsicMat(secondCamera.camera);
  solution.secondDistortion = distortionMat(secondCamera.camera);
  try {
    solution.rmsPx = cv::stereoCalibrate(
        objectPoints, firstPoints, secondPoints, solution.firstMatrix, solution.firstDistortion,
        solution.secondMatrix, solution.secondDistortion,
        cv::Size(firstCamera.camera.widthPx, firstCamera.camera.heightPx), solution.rotation,
        solution.translation, essential, fundamental, viewErrors, flags,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, DBL_EPSILON));
  } catch (const cv::Exception& error) {
    throw InputError(pairName(result.first, result.second) +
                     ": the pose did not converge (OpenCV: " + error.err + ")");
  }
  if (!cv::checkRange(solution.rotation) || !cv::checkRange(solution.translation) ||
      !std::isfinite(solution.rmsPx)) {
    throw InputError(pairName(result.first, result.second) +
                     ": the pose diverged (non-finite); check that the captures are "
                     "synchronised pairs of the same board pose");
  }
  // perViewErrors holds each camera's RMS for the pair; the pair's RMS combines both.
  solution.pairRmsPx.clear();
  for (int k = 0; k < viewErrors.rows; ++k) {
    const double a = viewErrors.at<double>(k, 0);
    const double b = viewErrors.at<double>(k, 1);
    solution.pairRmsPx.push_back(std::sqrt(0.5 * (a * a + b * b)));
  }
}

}  // namespace

StereoCalibration calibrateStereoPair(const std::vector<CaptureDetections>& captures,
                                      const CameraCalibration& firstCamera,
                                      const CameraCalibration& secondCamera,
                                      const Chessboard& board, PairIntrinsics intrinsics,
                                      const ViewSelectionOptions& options) {
  StereoCalibration result;
  result.first = firstCamera.role;
  result.second = secondCamera.role;
  result.views.resize(captures.size());
  std::vector<std::size_t> candidates;
  for (std::size_t i = 0; i < captures.size(); ++i) {
    result.views[i].name = captures[i].name;
    if (i < firstCamera.views.size() && i < secondCamera.views.size() &&
        classifyPair(firstCamera.views[i], secondCamera.views[i], result.first, result.second,
                     result.views[i])) {
      candidates.push_back(i);
    }
  }
  const double minSeparationPx =
      options.minViewSeparation *
      std::hypot(firstCamera.camera.widthPx, firstCamera.camera.heightPx);
  std::vector<std::size_t> used = selectDistinctViews(
      candidates, result.views,
      [&](std::size_t i) -> const BoardDetection& { return *captures[i].of(result.first); },
      minSeparationPx);
  for (std::size_t i : used) result.views[i].status = ViewStatus::Used;
  if (static_cast<int>(used.size()) < options.minViews) {
    throw InputError(
        pairName(result.first, result.second) + ": only " + std::to_string(used.size()) +
        " captures with the whole board usable in both cameras (" + summariseViews(result.views) +
        "), at least " + std::to_string(options.minViews) + " are needed");
  }

  // Solve, drop outlier pairs and solve again, at most four times.
  const bool refine = intrinsics == PairIntrinsics::Refined;
  const int flags = refine ? cv::CALIB_USE_INTRINSIC_GUESS : cv::CALIB_FIX_INTRINSIC;
  const std::vector<cv::Point3f> boardPoints = boardObjectPoints(board);
  PairSolution solution;
  for (int round = 0;; ++round) {
    solvePair(captures, result, firstCamera, secondCamera, boardPoints, flags, used, solution);
    if (round >= 4) break;
    const std::vector<std::size_t> outliers =
        findOutliers(solution.pairRmsPx, options, static_cast<int>(used.size()));
    if (outliers.empty()) break;
    for (std::size_t k : outliers) {
      markOutlier(result.views[used[k]], solution.pairRmsPx, k, options);
    }
    used = withoutOutliers(used, outliers);
  }
  result.rmsPx = solution.rmsPx;
  cv::cv2eigen(solution.rotation, result.secondFromFirst.rotation);
  result.secondFromFirst.translation = {solution.translation.at<double>(0),
                                        solution.translation.at<double>(1),
                                        solution.translation.at<double>(2)};
  for (std::size_t k = 0; k < used.size(); ++k) result.views[used[k]].rmsPx = solution.pairRmsPx[k];
  result.pairsUsed = static_cast<int>(used.size());
  result.refinedIntrinsics = refine;
  result.firstCamera =
      withIntrinsics(firstCamera.camera, solution.firstMatrix, solution.firstDistortion);
  result.secondCamera =
      withIntrinsics(secondCamera.camera, solution.secondMatrix, solution.secondDistortion);
  return result;
}

}  // namespace pipescan::calibration
