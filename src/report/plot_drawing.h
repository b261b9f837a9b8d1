#pragma once

#include <string>

#include "pipescan/common/finite_number.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

// Small drawing helpers shared by the report's pictures (used only inside src/report).
namespace pipescan::report::detail {

inline const cv::Scalar kInk(40, 40, 40);
inline const cv::Scalar kGridGrey(215, 215, 215);
inline const cv::Scalar kWhite(255, 255, 255);
inline const cv::Vec3b kNoDataGrey(150, 150, 150);
inline constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

/// A "nice" tick step (1, 2, 2.5 or 5 times a power of ten) giving about `targetTicks` ticks
/// over `range` (> 0).
double niceStep(double range, int targetTicks);
/// Decimals needed to print multiples of `step` exactly enough (0..4).
int decimalsFor(double step);
/// A picture's number label: appendFiniteNumber's text (locale-independent, no "-0", scientific
/// from 1e15 on), or "n/a" for NaN and infinities (the pictures' Hershey font has no dash).
std::string fixedText(double value, int decimals);

/// The most ticks an axis draws.
inline constexpr int kMaxTicks = 100;
/// True when ticks every `step` from `lo` to `hi` can be drawn: all finite, step > 0, at most
/// kMaxTicks of them, and adding a step moves the value (a range of 1e300 +- 1 does not).
/// Guards the tick loops against values that would never end them.
bool drawableTicks(double lo, double hi, double step);

enum class Align { Left, Centre, Right };
/// Draws `text` with its vertical middle at `anchor.y` and aligned to `anchor.x`.
void drawText(cv::Mat& image, const std::string& text, cv::Point anchor, double scale,
              const cv::Scalar& colour, Align align = Align::Left, int thickness = 1);
/// As drawText, with a white outline so that it reads on any background.
void drawTextWithHalo(cv::Mat& image, const std::string& text, cv::Point anchor, double scale,
                      const cv::Scalar& colour, Align align = Align::Left);
/// Text turned 90 deg anticlockwise (reading upwards), centred at `centre`.
void drawVerticalText(cv::Mat& image, const std::string& text, cv::Point centre, double scale,
                      const cv::Scalar& colour);

}  // namespace pipescan::report::detail
