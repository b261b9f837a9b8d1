#include "pipescan/report/profile_plot.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "plot_drawing.h"

namespace pipescan::report {

namespace {

using detail::Align;

constexpr int kWidthPx = 1000;
constexpr int kHeightPx = 640;
constexpr int kLeftPx = 90;
constexpr int kRightPx = 30;
constexpr int kTopPx = 56;
constexpr int kBottomPx = 56;
constexpr int kPanelGapPx = 56;

const cv::Scalar kMeanBlue(160, 80, 20);
const cv::Scalar kBandBlue(235, 205, 170);
const cv::Scalar kOvalityOrange(20, 120, 230);
const cv::Scalar kNominalGrey(110, 110, 110);

struct Axis {
  double lo = 0.0;
  double hi = 1.0;
  int pixelLo = 0;  // pixel of lo
  int pixelHi = 1;  // pixel of hi
  int toPixel(double value) const {
    return static_cast<int>(std::lround(pixelLo + (value - lo) / (hi - lo) * (pixelHi - pixelLo)));
  }
};

// Pads [lo, hi] by 8 % (at least minSpan wide) and widens it to whole tick steps.
Axis niceRange(double lo, double hi, double minSpan, int ticks, double& step) {
  double span = std::max(hi - lo, minSpan);
  const double middle = 0.5 * (lo + hi);
  lo = middle - 0.54 * span;
  hi = middle + 0.54 * span;
  step = detail::niceStep(hi - lo, ticks);
  Axis axis;
  axis.lo = std::floor(lo / step) * step;
  axis.hi = std::ceil(hi / step) * step;
  return axis;
}

void drawYAxis(cv::Mat& image, const Axis& y, double step, int left, int right,
               const std::string& label) {
  const int decimals = detail::decimalsFor(step);
  for (double value = y.lo; detail::drawableTicks(y.lo, y.hi, step) && value <= y.hi + 1e-9 * step;
       value += step) {
    const int py = y.toPixel(value);
    cv::line(image, {left, py}, {right, py}, detail::kGridGrey, 1);
    cv::line(image, {left - 5, py}, {left, py}, detail::kInk, 1);
    detail::drawText(image, detail::fixedText(value, decimals), {left - 9, py}, 0.42, detail::kInk,
                     Align::Right);
  }
  detail::drawVerticalText(image, label, {20, (y.pixelLo + y.pixelHi) / 2}, 0.5, detail::kInk);
}

void drawXAxis(cv::Mat& image, const Axis& x, double stepM, int top, int bottom, bool labels) {
  const int decimals = detail::decimalsFor(stepM);
  const double first = std::ceil(x.lo / stepM - 1e-9) * stepM;
  for (double m = first; detail::drawableTicks(first, x.hi, stepM) && m <= x.hi + 1e-9 * stepM;
       m += stepM) {
    const int px = x.toPixel(m);
    cv::line(image, {px, top}, {px, bottom}, detail::kGridGrey, 1);
    cv::line(image, {px, bottom}, {px, bottom + 5}, detail::kInk, 1);
    if (labels) {
      detail::drawText(image, detail::fixedText(m, decimals), {px, bottom + 16}, 0.42, detail::kInk,
                       Align::Centre);
    }
  }
}

// Runs of bins without a gap wider than `maxGapMm` between them.
template <typename Function>
void forEachRun(const std::vector<map::ProfileBin>& bins, double maxGapMm, Function function) {
  std::size_t start = 0;
  for (std::size_t i = 1; i <= bins.size(); ++i) {
    if (i == bins.size() || bins[i].startMm - bins[i - 1].startMm > maxGapMm) {
      function(start, i);
      start = i;
    }
  }
}

}  // namespace

cv::Mat renderProfilePlot(const std::vector<map::ProfileBin>& bins,
                          std::optional<double> nominalDiameterMm) {
  cv::Mat image(kHeightPx, kWidthPx, CV_8UC3, cv::Scalar::all(255));
  const int left = kLeftPx;
  const int right = kWidthPx - kRightPx;
  const int panelHeight = (kHeightPx - kTopPx - kBottomPx - kPanelGapPx) / 2;
  const cv::Rect top(left, kTopPx, right - left, panelHeight);
  const cv::Rect bottom(left, kTopPx + panelHeight + kPanelGapPx, right - left, panelHeight);
  detail::drawText(image, "Diameter and ovality along the pipe", {left, 22}, 0.62, detail::kInk);

  if (bins.empty()) {
    cv::rectangle(image, top, detail::kInk, 1);
    cv::rectangle(image, bottom, detail::kInk, 1);
    detail::drawText(image, "no valid rings", {kWidthPx / 2, kHeightPx / 2}, 0.8, detail::kInk,
                     Align::Centre, 2);
    return image;
  }

  const double binMm = bins.front().lengthMm;
  const double firstM = bins.front().startMm / 1000.0;
  const double lastM = (bins.back().startMm + binMm) / 1000.0;
  Axis x;
  x.lo = firstM;
  x.hi = std::max(lastM, firstM + 0.01);
  x.pixelLo = left;
  x.pixelHi = right;
  const double xStep = detail::niceStep(x.hi - x.lo, 10);

  double dLo = bins.front().minDiameterMm;
  double dHi = bins.front().maxDiameterMm;
  double ovalityHi = 0.0;
  for (const map::ProfileBin& bin : bins) {
    dLo = std::min({dLo, bin.minDiameterMm, bin.meanDiameterMm});
    dHi = std::max({dHi, bin.maxDiameterMm, bin.meanDiameterMm});
    ovalityHi = std::max(ovalityHi, bin.maxOvalityPct);
  }
  if (nominalDiameterMm) {
    dLo = std::min(dLo, *nominalDiameterMm);
    dHi = std::max(dHi, *nominalDiameterMm);
  }
  double dStep = 0.0;
  Axis yDiameter = niceRange(dLo, dHi, 2.0, 6, dStep);
  yDiameter.pixelLo = top.y + top.height;
  yDiameter.pixelHi = top.y;
  double oStep = 0.0;
  Axis yOvality = niceRange(0.0, std::max(ovalityHi, 0.5), 0.5, 5, oStep);
  yOvality.lo = 0.0;
  yOvality.pixelLo = bottom.y + bottom.height;
  yOvality.pixelHi = bottom.y;

  drawYAxis(image, yDiameter, dStep, left, right, "diameter (mm)");
  drawYAxis(image, yOvality, oStep, left, right, "ovality (%)");
  drawXAxis(image, x, xStep, top.y, top.y + top.height, false);
  drawXAxis(image, x, xStep, bottom.y, bottom.y + bottom.height, true);
  detail::drawText(image, "distance along the pipe (m)", {(left + right) / 2, kHeightPx - 16}, 0.5,
                   detail::kInk, Align::Centre);

  auto centreX = [&](const map::ProfileBin& bin) {
    return x.toPixel((bin.startMm + 0.5 * bin.lengthMm) / 1000.0);
  };
  const double maxGapMm = std::max(25.0, 3.0 * binMm);
  forEachRun(bins, maxGapMm, [&](std::size_t begin, std::size_t end) {
    std::vector<cv::Point> band;
    std::vector<cv::Point> mean;
    std::vector<cv::Point> ovality;
    for (std::size_t i = begin; i < end; ++i) {
      band.emplace_back(centreX(bins[i]), yDiameter.toPixel(bins[i].maxDiameterMm));
      mean.emplace_back(centreX(bins[i]), yDiameter.toPixel(bins[i].meanDiameterMm));
      ovality.emplace_back(centreX(bins[i]), yOvality.toPixel(bins[i].maxOvalityPct));
    }
    for (std::size_t i = end; i-- > begin;) {
      band.emplace_back(centreX(bins[i]), yDiameter.toPixel(bins[i].minDiameterMm));
    }
    if (end - begin == 1) {
      cv::line(image, band[0], band[1], kBandBlue, 5);
      cv::circle(image, mean[0], 3, kMeanBlue, cv::FILLED, cv::LINE_AA);
      cv::circle(image, ovality[0], 3, kOvalityOrange, cv::FILLED, cv::LINE_AA);
      return;
    }
    cv::fillPoly(image, std::vector<std::vector<cv::Point>>{band}, kBandBlue, cv::LINE_AA);
    cv::polylines(image, mean, false, kMeanBlue, 2, cv::LINE_AA);
    cv::polylines(image, ovality, false, kOvalityOrange, 2, cv::LINE_AA);
  });
  if (nominalDiameterMm) {
    const int py = yDiameter.toPixel(*nominalDiameterMm);
    for (int px = left; px < right; px += 14) {
      cv::line(image, {px, py}, {std::min(px + 8, right), py}, kNominalGrey, 1, cv::LINE_AA);
    }
    detail::drawTextWithHalo(image, "nominal " + detail::fixedText(*nominalDiameterMm, 1) + " mm",
                             {right - 6, py - 10}, 0.42, kNominalGrey, Align::Right);
  }
  cv::rectangle(image, top, detail::kInk, 1);
  cv::rectangle(image, bottom, detail::kInk, 1);

  // Legends above each panel.
  auto key = [&](int px, int py, const cv::Scalar& colour, int thickness, const std::string& text) {
    cv::line(image, {px, py}, {px + 24, py}, colour, thickness, cv::LINE_AA);
    detail::drawText(image, text, {px + 30, py}, 0.42, detail::kInk);
  };
  key(left + 330, top.y - 12, kMeanBlue, 2, "mean fitted diameter");
  key(left + 540, top.y - 12, kBandBlue, 8, "min - max through the centre");
  key(left, bottom.y - 12, kOvalityOrange, 2, "ovality, ASTM F1216: 100 (max - mean) / mean");
  return image;
}

}  // namespace pipescan::report
