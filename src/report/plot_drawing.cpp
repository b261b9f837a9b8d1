#include "plot_drawing.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace pipescan::report::detail {

double niceStep(double range, int targetTicks) {
  const double raw = range / std::max(1, targetTicks);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double factor : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (factor * magnitude >= raw) return factor * magnitude;
  }
  return 10.0 * magnitude;
}

int decimalsFor(double step) {
  for (int decimals = 0; decimals < 4; ++decimals) {
    const double scaled = step * std::pow(10.0, decimals);
    if (std::abs(scaled - std::round(scaled)) < 1e-6) return decimals;
  }
  return 4;
}

std::string fixedText(double value, int decimals) {
  return finiteNumberText(value, decimals).value_or("n/a");
}

bool drawableTicks(double lo, double hi, double step) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !std::isfinite(step) || !(step > 0.0)) {
    return false;
  }
  const double count = (hi - lo) / step;
  return std::isfinite(count) && count <= kMaxTicks && lo + step != lo && hi + step != hi;
}

void drawText(cv::Mat& image, const std::string& text, cv::Point anchor, double scale,
              const cv::Scalar& colour, Align align, int thickness) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, thickness, &baseline);
  int x = anchor.x;
  if (align == Align::Centre) x -= size.width / 2;
  if (align == Align::Right) x -= size.width;
  const int y = anchor.y + size.height / 2;
  cv::putText(image, text, {x, y}, kFont, scale, colour, thickness, cv::LINE_AA);
}

void drawTextWithHalo(cv::Mat& image, const std::string& text, cv::Point anchor, double scale,
                      const cv::Scalar& colour, Align align) {
  drawText(image, text, anchor, scale, kWhite, align, 4);
  drawText(image, text, anchor, scale, colour, align, 1);
}

void drawVerticalText(cv::Mat& image, const std::string& text, cv::Point centre, double scale,
                      const cv::Scalar& colour) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &baseline);
  cv::Mat strip(size.height + baseline + 6, size.width + 6, image.type(), cv::Scalar::all(255));
  drawText(strip, text, {3, strip.rows / 2}, scale, colour);
  cv::Mat turned;
  cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect target(centre.x - turned.cols / 2, centre.y - turned.rows / 2, turned.cols, turned.rows);
  target &= cv::Rect(0, 0, image.cols, image.rows);
  if (target.area() == 0) return;
  // Darker of the two, so the white strip does not cover what is already drawn.
  cv::Mat region = image(target);
  cv::min(region, turned(cv::Rect(0, 0, target.width, target.height)), region);
}

}  // namespace pipescan::report::detail
