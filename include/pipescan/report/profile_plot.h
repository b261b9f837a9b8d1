#pragma once

#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "pipescan/map/profile_series.h"

namespace pipescan::report {

/// profile.png: two panels over distance along the pipe (m): the diameter (mean fitted
/// diameter as a line, the band between the min and max diameter through the centre, the
/// nominal diameter dashed when known) and the ASTM F1216 ovality (largest per stretch), with
/// axes, ticks and labels. Lines break over gaps without rings. 8-bit BGR, 1000 x 640 px.
cv::Mat renderProfilePlot(const std::vector<map::ProfileBin>& bins,
                          std::optional<double> nominalDiameterMm);

}  // namespace pipescan::report
