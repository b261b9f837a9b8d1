#pragma once
// printf-style formatting for the calibration module's messages and report lines. Private to
// the calibration module.

#include <string>

namespace pipescan::calibration {

/// The printf-formatted text, whole (however long; nothing is cut).
std::string formatText(const char* pattern, ...) __attribute__((format(printf, 1, 2)));

/// A number of the calibration report: appendFiniteNumber's text (fixed-point with `decimals`,
/// scientific from 1e15 on, no "-0"), or "n/a" for NaN and infinities. Use it with "%s" rather
/// than "%.3f", which would print 300 digits for 1e300 and "nan" for a failed solve.
std::string numberText(double value, int decimals);

}  // namespace pipescan::calibration
