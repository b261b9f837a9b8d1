#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "pipescan/common/finite_number.h"
#include "pipescan/profile/slip_detector.h"

namespace pipescan::report {

/// slip.csv's header line (docs/outputs.md), without the newline.
inline constexpr std::string_view kSlipCsvHeader =
    "from_distance_mm,to_distance_mm,from_t_ns,to_t_ns,encoder_travel_mm,visual_travel_mm,"
    "slip_pct,open";

/// slip.csv's whole content: the header, then one row per wheel-slip stretch in the given
/// order. A number that cannot be written leaves its field empty and is named once in
/// `warnings` ("slip.csv slip_pct").
std::string slipCsv(const std::vector<profile::WheelSlip>& stretches, NumberWarnings& warnings);

}  // namespace pipescan::report
