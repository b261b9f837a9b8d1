#pragma once
// Helpers shared by the camera and the stereo calibration: which views to use, and the
// OpenCV point lists. Private to the calibration module.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "pipescan/calibration/camera_calibration.h"

namespace pipescan::calibration {

/// Board corners in the board frame as OpenCV's object points (mm).
std::vector<cv::Point3f> boardObjectPoints(const Chessboard& board);

/// A detection's corners as OpenCV's image points.
std::vector<cv::Point2f> toPoints(const BoardDetection& detection);

/// Records why `detection` cannot be used in `view` (BoardNotFound, Blurred) and returns false,
/// or returns true, leaving `view` untouched, when it is Found.
bool classifyDetection(const BoardDetection& detection, ViewReport& view);

/// Of the candidate captures (in order), those whose corners (as `detectionOf` gives them) moved
/// at least `minSeparationPx` on average from every earlier selected one; marks the others
/// TooSimilar in `views`. Returns the selected capture indices.
std::vector<std::size_t> selectDistinctViews(
    const std::vector<std::size_t>& candidates, std::vector<ViewReport>& views,
    const std::function<const BoardDetection&(std::size_t)>& detectionOf, double minSeparationPx);

/// Indices (into viewRmsPx) of outlier views (ViewSelectionOptions), none if removing them would
/// leave fewer than options.minViews of `usedCount`.
std::vector<std::size_t> findOutliers(const std::vector<double>& viewRmsPx,
                                      const ViewSelectionOptions& options, int usedCount);

/// Marks `view` an Outlier, explaining it against the median of `viewRmsPx`.
void markOutlier(ViewReport& view, const std::vector<double>& viewRmsPx, std::size_t index,
                 const ViewSelectionOptions& options);

/// "3 board not found, 1 blurred, 2 too similar" over the views that were not used.
std::string summariseViews(const std::vector<ViewReport>& views);

/// Median of `values` (copied); 0 when empty.
double median(std::vector<double> values);

}  // namespace pipescan::calibration
