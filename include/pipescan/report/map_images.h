#pragma once

#include <vector>

#include <opencv2/core/mat.hpp>

#include "pipescan/map/defect.h"
#include "pipescan/map/map_overview.h"

namespace pipescan::report {

/// Size and scale of heatmap.png and texture.png. Plain value type.
struct MapImageOptions {
  int plotWidthPx = 720;       ///< Width of the unrolled wall (360 deg), px.
  int minPlotHeightPx = 360;   ///< Short runs are stretched to at least this height.
  int maxPlotHeightPx = 1200;  ///< Long runs are condensed to at most this height.
  /// Half-range of the colour scale, mm; 0 picks it from the data: the larger of twice the
  /// defect threshold and the 99.9th percentile of |deviation|, rounded up to a whole number of
  /// a 1, 2, 2.5 or 5 x 10^k step (about five steps: 3.2 -> 4, 10.1 -> 12.5). Larger
  /// deviations saturate to the darkest colour.
  double colourRangeMm = 0.0;
};

/// Where the unrolled wall lies in heatmap.png / texture.png: clock 0..360 deg maps linearly to
/// plot.x .. plot.x + plot.width, distance startMm..endMm to plot.y .. plot.y + plot.height.
struct UnrolledLayout {
  cv::Rect plot;
  double startMm = 0.0;
  double endMm = 0.0;
  /// Pixel of a wall position (clock deg, distance mm).
  cv::Point2d pixelOf(double clockDeg, double distanceMm) const {
    return {plot.x + clockDeg / 360.0 * plot.width,
            plot.y + (distanceMm - startMm) / (endMm - startMm) * plot.height};
  }
};

/// The layout both pictures of `overview` use.
UnrolledLayout unrolledLayout(const map::MapOverview& overview, const MapImageOptions& options);

/// The diverging colour (BGR) of a deviation on a scale of +-rangeMm: white at 0, through reds
/// to dark red at +range (cavity, wall further out) and through blues to dark blue at -range
/// (protrusion, wall further in), saturating beyond (ColorBrewer RdBu). A NaN deviation, or a
/// range that is not > 0, gives the no-data grey.
cv::Vec3b deviationColour(double deviationMm, double rangeMm);

/// The colour-scale half-range heatmap.png uses (see MapImageOptions::colourRangeMm).
double heatmapRangeMm(const map::MapOverview& overview, double thresholdMm,
                      const MapImageOptions& options);

/// heatmap.png: the unrolled deviation (clock across in hours, distance down in m), colour bar
/// in mm with the sign legend, grey where there is no data, each defect outlined by its extent
/// and labelled with its id. 8-bit BGR.
cv::Mat renderHeatmap(const map::MapOverview& overview, const std::vector<map::Defect>& defects,
                      double thresholdMm, const MapImageOptions& options);

/// texture.png: the unrolled colour of the wall on the same axes; grey where no colour was
/// seen. 8-bit BGR.
cv::Mat renderTexture(const map::MapOverview& overview, const MapImageOptions& options);

}  // namespace pipescan::report
