#pragma once

#include <string>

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
/// Fixed-point text, locale-independent, without "-0".
std::string fixedText(double value, int decimals);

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
