#include "view_selection.h"

#include <algorithm>
#include <cstdio>

namespace pipescan::calibration {

std::vector<cv::Point3f> boardObjectPoints(const Chessboard& board) {
  std::vector<cv::Point3f> points;
  points.reserve(static_cast<std::size_t>(board.cornerCount()));
  for (int index = 0; index < board.cornerCount(); ++index) {
    const Eigen::Vector3d corner = board.cornerMm(index);
    points.emplace_back(static_cast<float>(corner.x()), static_cast<float>(corner.y()), 0.0f);
  }
  return points;
}

std::vector<cv::Point2f> toPoints(const BoardDetection& detection) {
  std::vector<cv::Point2f> points;
  points.reserve(detection.cornersPx.size());
  for (const Eigen::Vector2d& corner : detection.cornersPx) {
    points.emplace_back(static_cast<float>(corner.x()), static_cast<float>(corner.y()));
  }
  return points;
}

bool classifyDetection(const BoardDetection& detection, ViewReport& view) {
  switch (detection.status) {
    case DetectionStatus::Found:
      return true;
    case DetectionStatus::NotFound:
      view.status = ViewStatus::BoardNotFound;
      view.detail = "the whole board is not in the image, or not recognisable";
      return false;
    case DetectionStatus::Blurred: {
      char detail[96];
      std::snprintf(detail, sizeof detail, "edges %.1f px wide (a sharp view: 2 to 3 px)",
                    detection.edgeWidthPx);
      view.status = ViewStatus::Blurred;
      view.detail = detail;
      return false;
    }
  }
  return false;
}

std::vector<std::size_t> selectDistinctViews(
    const std::vector<std::size_t>& candidates, std::vector<ViewReport>& views,
    const std::function<const BoardDetection&(std::size_t)>& detectionOf, double minSeparationPx) {
  std::vector<std::size_t> selected;
  for (std::size_t candidate : candidates) {
    const BoardDetection& detection = detectionOf(candidate);
    double nearestPx = -1.0;
    std::size_t nearest = 0;
    for (std::size_t earlier : selected) {
      const double distancePx = meanCornerDistancePx(detection, detectionOf(earlier));
      if (nearestPx < 0.0 || distancePx < nearestPx) {
        nearestPx = distancePx;
        nearest = earlier;
      }
    }
    if (nearestPx >= 0.0 && nearestPx < minSeparationPx) {
      char detail[160];
      std::snprintf(detail, sizeof detail,
                    "corners %.1f px from those of '%s' on average (a new pose moves them at "
                    "least %.1f px)",
                    nearestPx, views[nearest].name.c_str(), minSeparationPx);
      views[candidate].status = ViewStatus::TooSimilar;
      views[candidate].detail = detail;
      continue;
    }
    selected.push_back(candidate);
  }
  return selected;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const std::size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(middle),
                   values.end());
  const double upper = values[middle];
  if (values.size() % 2 == 1) return upper;
  const double lower =
      *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(middle));
  return 0.5 * (lower + upper);
}

std::vector<std::size_t> findOutliers(const std::vector<double>& viewRmsPx,
                                      const ViewSelectionOptions& options, int usedCount) {
  const double thresholdPx =
      std::max(options.outlierFactor * median(viewRmsPx), options.outlierFloorPx);
  std::vector<std::size_t> outliers;
  for (std::size_t k = 0; k < viewRmsPx.size(); ++k) {
    if (viewRmsPx[k] > thresholdPx) outliers.push_back(k);
  }
  if (usedCount - static_cast<int>(outliers.size()) < options.minViews) outliers.clear();
  return outliers;
}

void markOutlier(ViewReport& view, const std::vector<double>& viewRmsPx, std::size_t index,
                 const ViewSelectionOptions& options) {
  char detail[128];
  std::snprintf(detail, sizeof detail,
                "RMS %.2f px when included, over %.0fx the median view's %.2f px", viewRmsPx[index],
                options.outlierFactor, median(viewRmsPx));
  view.status = ViewStatus::Outlier;
  view.rmsPx = viewRmsPx[index];
  view.detail = detail;
}

std::string summariseViews(const std::vector<ViewReport>& views) {
  const ViewStatus reasons[] = {ViewStatus::Used,    ViewStatus::BoardNotFound,
                                ViewStatus::Blurred, ViewStatus::TooSimilar,
                                ViewStatus::Outlier, ViewStatus::NoImage};
  std::string text;
  for (ViewStatus reason : reasons) {
    const auto count = std::count_if(views.begin(), views.end(),
                                     [&](const ViewReport& view) { return view.status == reason; });
    if (count == 0) continue;
    if (!text.empty()) text += ", ";
    text += std::to_string(count) + " " + toString(reason);
  }
  return text.empty() ? "no views" : text;
}

}  // namespace pipescan::calibration
