#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace pipescan::vision {

/// One camera's ring in rectified coordinates: one slot per ray, in ray order (a closed curve).
struct RectifiedRing {
  std::vector<Eigen::Vector2f> pointPx;  ///< Rectified pixel of each ray's stripe centre.
  std::vector<float> sigmaPx;            ///< Its 1-sigma error across the stripe, px.
  std::vector<unsigned char> valid;      ///< 0: the ray found nothing.
  Eigen::Vector2f centrePx = Eigen::Vector2f::Zero();  ///< Ring centre, rectified px.

  void resize(std::size_t rays) {
    pointPx.resize(rays);
    sigmaPx.resize(rays);
    valid.resize(rays);
  }
};

/// Tuning of the row matcher.
struct StereoMatchOptions {
  float maxSegmentLengthPx = 4.0f;    ///< Longer gaps between right points are not bridged.
  float minRowSlope = 0.08f;          ///< |sin| of the stripe-to-row angle below which the row
                                      ///< crossing is too ill-conditioned to use (top/bottom).
  float maxDisparityErrorPx = 25.0f;  ///< Candidates farther from the prediction are rejected.
};

/// The right image's crossing of one left point's epipolar row.
struct StereoMatch {
  float xRightPx = 0.0f;          ///< Rectified column of the crossing in the right image.
  float sigmaDisparityPx = 0.0f;  ///< 1-sigma disparity error from both stripes' errors.
  float rowSlope = 0.0f;          ///< |sin| of the right stripe's angle to the row.
  bool found = false;             ///< A crossing on the same side of the ring exists.
  bool wellConditioned = false;   ///< found and rowSlope >= minRowSlope.
};

/// Stereo correspondence along rectified rows without remapping images: the right ring's
/// polyline (its stripe centres in rectified coordinates) is indexed by row once per frame, and
/// each left point's row is intersected with it. Of the (usually two) crossings, the one on the
/// same side of the ring centre and nearest the predicted disparity wins; the crossing is
/// interpolated between the two right stripe points that straddle the row, so its precision is
/// the stripe's sub-pixel precision divided by the sine of the stripe's angle to the row.
/// Preallocated for `maxRays` right points and rows [minRow, maxRow); no allocation per frame.
/// Bound to one thread (or one instance per thread).
class RowStereoMatcher {
 public:
  RowStereoMatcher(int maxRays, int minRow, int maxRow, const StereoMatchOptions& options);

  /// Builds the row index of `right`'s polyline; `right` must outlive the matches made.
  void indexRight(const RectifiedRing& right);

  /// The crossing for left point `leftPx` (rectified) whose own across-stripe error is
  /// `leftSigmaPx`; `leftCentreX` is the left ring centre's rectified column and
  /// `predictedDisparityPx` the expected disparity (e.g. from the laser plane or the ring centres).
  StereoMatch match(const Eigen::Vector2f& leftPx, float leftSigmaPx, float leftCentreX,
                    float predictedDisparityPx) const;

 private:
  StereoMatchOptions options_;
  int minRow_;
  int maxRow_;
  const RectifiedRing* right_ = nullptr;
  std::vector<std::int32_t> rowStart_;  // CSR offsets, (rows + 1)
  std::vector<std::int32_t> rowFill_;
  struct RowSegment {
    std::int32_t first;  // index of the segment's first point (the second follows, cyclically)
    float yLow;          // the segment's rectified row range, px
    float yHigh;
  };
  std::vector<RowSegment> segments_;  // grouped by row (CSR)
};

}  // namespace pipescan::vision
