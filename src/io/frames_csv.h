#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace pipescan::io {

/// frames.csv's header line (FORMAT.md), without the line end.
inline constexpr std::string_view kFramesCsvHeader = "index,t_ns,encoder_counts,left,right,rgb";
/// Number of comma-separated fields of a frames.csv row.
inline constexpr int kFramesCsvFields = 6;

/// The image name of frame `index` inside its camera folder: the index zero-padded to 6 digits
/// (more when it needs them), e.g. "000012.png". `index` must be >= 0.
inline std::string frameImageName(std::int64_t index) {
  std::string digits = std::to_string(index);
  if (digits.size() < 6) digits.insert(0, 6 - digits.size(), '0');
  return digits + ".png";
}

}  // namespace pipescan::io
