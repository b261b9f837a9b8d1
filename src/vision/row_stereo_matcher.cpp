#include "pipescan/vision/row_stereo_matcher.h"

#include <algorithm>
#include <cmath>

namespace pipescan::vision {

namespace {
// A segment no longer than maxSegmentLengthPx spans at most that many rows plus its ends.
int rowsPerSegment(float maxSegmentLengthPx) {
  return static_cast<int>(std::ceil(maxSegmentLengthPx)) + 2;
}
}  // namespace

RowStereoMatcher::RowStereoMatcher(int maxRays, int minRow, int maxRow,
                                   const StereoMatchOptions& options)
    : options_(options),
      minRow_(minRow),
      maxRow_(std::max(maxRow, minRow + 1)),
      rowStart_(static_cast<std::size_t>(maxRow_ - minRow_ + 1)),
      rowFill_(static_cast<std::size_t>(maxRow_ - minRow_)),
      segments_(static_cast<std::size_t>(maxRays) *
                static_cast<std::size_t>(rowsPerSegment(options.maxSegmentLengthPx))) {}

void RowStereoMatcher::indexRight(const RectifiedRing& right) {
  right_ = &right;
  const std::size_t n = right.pointPx.size();
  const int rows = maxRow_ - minRow_;
  std::fill(rowStart_.begin(), rowStart_.end(), 0);
  const float maxLengthSquared = options_.maxSegmentLengthPx * options_.maxSegmentLengthPx;
  auto forEachSegment = [&](auto&& visit) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = i + 1 == n ? 0 : i + 1;
      if (!right.valid[i] || !right.valid[j]) continue;
      const Eigen::Vector2f& a = right.pointPx[i];
      const Eigen::Vector2f& b = right.pointPx[j];
      if ((b - a).squaredNorm() > maxLengthSquared) continue;
      const int first = std::max(static_cast<int>(std::floor(std::min(a.y(), b.y()))), minRow_);
      const int last = std::min(static_cast<int>(std::floor(std::max(a.y(), b.y()))), maxRow_ - 1);
      for (int row = first; row <= last; ++row) visit(row - minRow_, static_cast<std::int32_t>(i));
    }
  };
  forEachSegment([&](int row, std::int32_t) { ++rowStart_[static_cast<std::size_t>(row) + 1]; });
  for (int row = 0; row < rows; ++row) {
    rowStart_[static_cast<std::size_t>(row) + 1] += rowStart_[static_cast<std::size_t>(row)];
  }
  std::copy(rowStart_.begin(), rowStart_.end() - 1, rowFill_.begin());
  forEachSegment([&](int row, std::int32_t segment) {
    const auto i = static_cast<std::size_t>(segment);
    const float ay = right.pointPx[i].y();
    const float by = right.pointPx[i + 1 == n ? 0 : i + 1].y();
    segments_[static_cast<std::size_t>(rowFill_[static_cast<std::size_t>(row)]++)] = {
        segment, std::min(ay, by), std::max(ay, by)};
  });
}

StereoMatch RowStereoMatcher::match(const Eigen::Vector2f& leftPx, float leftSigmaPx,
                                    float leftCentreX, float predictedDisparityPx) const {
  StereoMatch best;
  if (right_ == nullptr) return best;
  const int row = static_cast<int>(std::floor(leftPx.y()));
  if (row < minRow_ || row >= maxRow_) return best;
  const RectifiedRing& right = *right_;
  const std::size_t n = right.pointPx.size();
  const float y = leftPx.y();
  const bool leftSide = leftPx.x() < leftCentreX;
  float bestError = options_.maxDisparityErrorPx;
  const auto begin = static_cast<std::size_t>(rowStart_[static_cast<std::size_t>(row - minRow_)]);
  const auto end = static_cast<std::size_t>(rowStart_[static_cast<std::size_t>(row - minRow_) + 1]);
  for (std::size_t k = begin; k < end; ++k) {
    // Most segments in a row's bucket do not straddle the point's exact row: rejected from the
    // bucket's own copy of their y range, without touching the points.
    if (y < segments_[k].yLow || y > segments_[k].yHigh) continue;
    const auto i = static_cast<std::size_t>(segments_[k].first);
    const std::size_t j = i + 1 == n ? 0 : i + 1;
    const Eigen::Vector2f& a = right.pointPx[i];
    const Eigen::Vector2f& b = right.pointPx[j];
    const float dy = b.y() - a.y();
    if ((y - a.y()) * (y - b.y()) > 0.0f || dy == 0.0f) continue;
    const float t = (y - a.y()) / dy;
    const float x = a.x() + t * (b.x() - a.x());
    if ((x < right.centrePx.x()) != leftSide) continue;  // the other crossing of this row
    const float error = std::abs((leftPx.x() - x) - predictedDisparityPx);
    if (error >= bestError) continue;
    bestError = error;
    const float length = (b - a).norm();
    const float slope = std::abs(dy) / length;
    const float rightSigma = right.sigmaPx[i] + t * (right.sigmaPx[j] - right.sigmaPx[i]);
    best.xRightPx = x;
    best.rowSlope = slope;
    best.sigmaDisparityPx =
        std::sqrt(leftSigmaPx * leftSigmaPx + rightSigma * rightSigma) / std::max(slope, 1e-3f);
    best.found = true;
    best.wellConditioned = slope >= options_.minRowSlope;
  }
  return best;
}

}  // namespace pipescan::vision
