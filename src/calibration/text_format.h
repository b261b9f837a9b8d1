#pragma once
// printf-style formatting for the calibration module's messages and report lines. Private to
// the calibration module.

#include <string>

namespace pipescan::calibration {

/// The printf-formatted text (at most 511 characters; longer text is cut).
std::string formatText(const char* pattern, ...) __attribute__((format(printf, 1, 2)));

}  // namespace pipescan::calibration
