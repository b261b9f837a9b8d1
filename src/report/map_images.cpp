#include "pipescan/report/map_images.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "plot_drawing.h"

namespace pipescan::report {

namespace {

using detail::Align;

constexpr int kLeftMarginPx = 120;
constexpr int kTopMarginPx = 116;
constexpr int kRightMarginHeatmapPx = 250;
constexpr int kRightMarginTexturePx = 170;
constexpr int kBottomMarginPx = 24;

// ColorBrewer RdBu (11 classes), from -1 (dark blue) to +1 (dark red), as RGB.
constexpr std::array<std::array<int, 3>, 11> kRdBu = {{{5, 48, 97},
                                                       {33, 102, 172},
                                                       {67, 147, 195},
                                                       {146, 197, 222},
                                                       {209, 229, 240},
                                                       {247, 247, 247},
                                                       {253, 219, 199},
                                                       {244, 165, 130},
                                                       {214, 96, 77},
                                                       {178, 24, 43},
                                                       {103, 0, 31}}};

int plotHeight(const map::MapOverview& overview, const MapImageOptions& options) {
  return std::clamp(overview.rows(), options.minPlotHeightPx, options.maxPlotHeightPx);
}

// Draws the frame, the clock axis (top) and the distance axis (left) around layout.plot.
void drawUnrolledAxes(cv::Mat& image, const UnrolledLayout& layout, const std::string& title) {
  const cv::Rect& plot = layout.plot;
  detail::drawText(image, title, {plot.x, 24}, 0.8, detail::kInk, Align::Left, 2);
  detail::drawText(image, "clock position (o'clock, looking along the direction of travel)",
                   {plot.x + plot.width / 2, 58}, 0.55, detail::kInk, Align::Centre);
  for (int hour = 0; hour <= 12; ++hour) {
    const int x = plot.x + static_cast<int>(std::lround(hour / 12.0 * plot.width));
    const bool major = hour % 3 == 0;
    cv::line(image, {x, plot.y - (major ? 10 : 5)}, {x, plot.y}, detail::kInk, 1);
    const int label = hour == 0 ? 12 : hour;
    detail::drawText(image, std::to_string(label), {x, plot.y - (major ? 24 : 18)},
                     major ? 0.7 : 0.5, detail::kInk, Align::Centre, major ? 2 : 1);
  }
  const double spanMm = layout.endMm - layout.startMm;
  const double stepM = detail::niceStep(spanMm / 1000.0, std::max(2, plot.height / 70));
  const int decimals = detail::decimalsFor(stepM);
  const double firstM = std::ceil(layout.startMm / 1000.0 / stepM - 1e-9) * stepM;
  const double lastM = layout.endMm / 1000.0 + 1e-9;
  for (double m = firstM; detail::drawableTicks(firstM, lastM, stepM) && m <= lastM; m += stepM) {
    const int y = static_cast<int>(std::lround(layout.pixelOf(0.0, m * 1000.0).y));
    cv::line(image, {plot.x - 6, y}, {plot.x, y}, detail::kInk, 1);
    detail::drawText(image, detail::fixedText(m, decimals), {plot.x - 10, y}, 0.52, detail::kInk,
                     Align::Right);
  }
  detail::drawVerticalText(image, "distance along the pipe (m)", {24, plot.y + plot.height / 2},
                           0.6, detail::kInk);
  cv::rectangle(image, plot, detail::kInk, 1);
}

void drawDefectOutlines(cv::Mat& image, const UnrolledLayout& layout,
                        const std::vector<map::Defect>& defects) {
  const cv::Rect& plot = layout.plot;
  for (const map::Defect& defect : defects) {
    const int y0 = static_cast<int>(std::floor(layout.pixelOf(0, defect.startMm).y));
    const int y1 = std::max(y0 + 3, static_cast<int>(std::ceil(layout.pixelOf(0, defect.endMm).y)));
    const int x0 = static_cast<int>(std::floor(layout.pixelOf(defect.clockFromDeg, 0).x));
    const int x1 = static_cast<int>(std::ceil(layout.pixelOf(defect.clockToDeg, 0).x));
    std::array<cv::Rect, 2> boxes;
    int count = 0;
    if (defect.clockToDeg > defect.clockFromDeg) {
      boxes[count++] =
          cv::Rect(cv::Point(x0 - 1, y0 - 1), cv::Point(std::max(x1, x0 + 2) + 1, y1 + 1));
    } else {  // across 12 o'clock: the right part and the left part
      boxes[count++] = cv::Rect(cv::Point(x0 - 1, y0 - 1), cv::Point(plot.x + plot.width, y1 + 1));
      boxes[count++] =
          cv::Rect(cv::Point(plot.x, y0 - 1), cv::Point(std::max(x1, plot.x + 2) + 1, y1 + 1));
    }
    for (int i = 0; i < count; ++i) {
      cv::rectangle(image, boxes[i], detail::kWhite, 3);
      cv::rectangle(image, boxes[i], cv::Scalar(0, 0, 0), 1);
    }
    const cv::Rect& labelled = boxes[0];
    const bool roomAbove = labelled.y - 12 > plot.y;
    const cv::Point anchor(labelled.x,
                           roomAbove ? labelled.y - 9 : labelled.y + labelled.height + 10);
    detail::drawTextWithHalo(image, std::to_string(defect.id), anchor, 0.6, cv::Scalar(0, 0, 0));
  }
}

}  // namespace

UnrolledLayout unrolledLayout(const map::MapOverview& overview, const MapImageOptions& options) {
  UnrolledLayout layout;
  layout.plot =
      cv::Rect(kLeftMarginPx, kTopMarginPx, options.plotWidthPx, plotHeight(overview, options));
  layout.startMm = overview.startMm();
  layout.endMm = overview.startMm() + std::max(1, overview.rows()) * overview.rowLengthMm();
  return layout;
}

cv::Vec3b deviationColour(double deviationMm, double rangeMm) {
  // A NaN would index the palette with garbage; show it as no data.
  if (std::isnan(deviationMm) || !(rangeMm > 0.0)) return detail::kNoDataGrey;
  const double t = std::clamp((deviationMm / rangeMm + 1.0) * 0.5, 0.0, 1.0) * 10.0;
  const int index = std::min(static_cast<int>(t), 9);
  const double f = t - index;
  cv::Vec3b bgr;
  for (int channel = 0; channel < 3; ++channel) {
    const double value =
        (1.0 - f) * kRdBu[static_cast<std::size_t>(index)][static_cast<std::size_t>(channel)] +
        f * kRdBu[static_cast<std::size_t>(index + 1)][static_cast<std::size_t>(channel)];
    bgr[2 - channel] = static_cast<std::uint8_t>(std::lround(value));
  }
  return bgr;
}

double heatmapRangeMm(const map::MapOverview& overview, double thresholdMm,
                      const MapImageOptions& options) {
  if (options.colourRangeMm > 0.0) return options.colourRangeMm;
  std::vector<float> magnitudes;
  magnitudes.reserve(static_cast<std::size_t>(overview.rows()) *
                     static_cast<std::size_t>(overview.clockBins()));
  for (int r = 0; r < overview.rows(); ++r) {
    for (int c = 0; c < overview.clockBins(); ++c) {
      const auto value = overview.deviationMm(r, c);
      if (value && std::isfinite(*value)) magnitudes.push_back(std::abs(*value));
    }
  }
  double range = 2.0 * thresholdMm;
  if (!magnitudes.empty()) {
    const auto rank =
        static_cast<std::ptrdiff_t>(0.999 * static_cast<double>(magnitudes.size() - 1));
    std::nth_element(magnitudes.begin(), magnitudes.begin() + rank, magnitudes.end());
    range = std::max(range, static_cast<double>(magnitudes[static_cast<std::size_t>(rank)]));
  }
  // Defect peaks beyond the 99.9th percentile saturate to the darkest colour rather than
  // stretching the scale until the smaller defects fade.
  // Up to a whole number of a nice step (about five steps), so that 10.1 mm becomes 12.5, not 20.
  const double step = detail::niceStep(range, 5);
  return std::ceil(range / step - 1e-9) * step;
}

cv::Mat renderHeatmap(const map::MapOverview& overview, const std::vector<map::Defect>& defects,
                      double thresholdMm, const MapImageOptions& options) {
  const UnrolledLayout layout = unrolledLayout(overview, options);
  const cv::Rect& plot = layout.plot;
  cv::Mat image(plot.y + plot.height + kBottomMarginPx, plot.x + plot.width + kRightMarginHeatmapPx,
                CV_8UC3, cv::Scalar::all(255));
  const double range = heatmapRangeMm(overview, thresholdMm, options);
  const int rows = overview.rows();
  const int bins = overview.clockBins();
  for (int y = 0; y < plot.height; ++y) {
    cv::Vec3b* out = image.ptr<cv::Vec3b>(plot.y + y) + plot.x;
    if (rows == 0) {
      for (int x = 0; x < plot.width; ++x) out[x] = detail::kNoDataGrey;
      continue;
    }
    const int r0 = y * rows / plot.height;
    const int r1 = std::max(r0 + 1, (y + 1) * rows / plot.height);
    for (int x = 0; x < plot.width; ++x) {
      const int c0 = x * bins / plot.width;
      const int c1 = std::max(c0 + 1, (x + 1) * bins / plot.width);
      // The value of largest magnitude under the pixel, so that small defects stay visible.
      bool any = false;
      float extreme = 0.0f;
      for (int r = r0; r < r1; ++r) {
        for (int c = c0; c < c1; ++c) {
          const auto value = overview.deviationMm(r, c);
          if (value && (!any || std::abs(*value) > std::abs(extreme))) extreme = *value;
          any = any || value.has_value();
        }
      }
      out[x] = any ? deviationColour(extreme, range) : detail::kNoDataGrey;
    }
  }
  if (rows == 0) {
    detail::drawText(image, "no valid rings", {plot.x + plot.width / 2, plot.y + plot.height / 2},
                     0.8, detail::kInk, Align::Centre, 2);
  }
  drawUnrolledAxes(image, layout, "Radial wall deviation (mm)");
  drawDefectOutlines(image, layout, defects);

  // Colour bar: +range at the top (cavity, red) to -range at the bottom (protrusion, blue).
  const int barX = plot.x + plot.width + 30;
  const int barHeight = std::min(plot.height, 300);
  const int barY = plot.y + 18;
  constexpr int kBarWidth = 24;
  detail::drawText(image, "deviation (mm)", {barX - 8, plot.y + 2}, 0.55, detail::kInk);
  for (int y = 0; y < barHeight; ++y) {
    const double value = range * (1.0 - 2.0 * y / (barHeight - 1.0));
    cv::line(image, {barX, barY + y}, {barX + kBarWidth - 1, barY + y},
             deviationColour(value, range));
  }
  cv::rectangle(image, cv::Rect(barX, barY, kBarWidth, barHeight), detail::kInk, 1);
  const double tickStep = detail::niceStep(2.0 * range, 6);
  const int tickDecimals = std::max(1, detail::decimalsFor(tickStep));
  const double firstTick = -std::floor(range / tickStep) * tickStep;
  for (double value = firstTick;
       detail::drawableTicks(firstTick, range, tickStep) && value <= range + 1e-9;
       value += tickStep) {
    const int y =
        barY + static_cast<int>(std::lround((range - value) / (2.0 * range) * (barHeight - 1)));
    cv::line(image, {barX + kBarWidth, y}, {barX + kBarWidth + 5, y}, detail::kInk, 1);
    const std::string text = (value > 1e-9 ? "+" : "") + detail::fixedText(value, tickDecimals);
    detail::drawText(image, text, {barX + kBarWidth + 9, y}, 0.52, detail::kInk);
  }
  int legendY = barY + barHeight + 26;
  auto legend = [&](const cv::Vec3b& swatch, const std::string& line1, const std::string& line2,
                    bool outline) {
    const cv::Rect box(barX, legendY - 8, 16, 16);
    cv::rectangle(image, box, cv::Scalar(swatch[0], swatch[1], swatch[2]), cv::FILLED);
    cv::rectangle(image, box, outline ? cv::Scalar(0, 0, 0) : detail::kInk, 1);
    detail::drawText(image, line1, {barX + 24, legendY}, 0.52, detail::kInk);
    if (!line2.empty())
      detail::drawText(image, line2, {barX + 24, legendY + 20}, 0.46, detail::kInk);
    legendY += line2.empty() ? 30 : 50;
  };
  legend(deviationColour(range, range), "cavity (+)", "wall further out", false);
  legend(deviationColour(-range, range), "protrusion (-)", "wall further in", false);
  legend(detail::kNoDataGrey, "no data", "", false);
  legend(cv::Vec3b(255, 255, 255), "defect, by id", "", true);
  return image;
}

cv::Mat renderTexture(const map::MapOverview& overview, const MapImageOptions& options) {
  const UnrolledLayout layout = unrolledLayout(overview, options);
  const cv::Rect& plot = layout.plot;
  cv::Mat image(plot.y + plot.height + kBottomMarginPx, plot.x + plot.width + kRightMarginTexturePx,
                CV_8UC3, cv::Scalar::all(255));
  const int rows = overview.rows();
  const int bins = overview.clockBins();
  for (int y = 0; y < plot.height; ++y) {
    cv::Vec3b* out = image.ptr<cv::Vec3b>(plot.y + y) + plot.x;
    if (rows == 0) {
      for (int x = 0; x < plot.width; ++x) out[x] = detail::kNoDataGrey;
      continue;
    }
    const int r0 = y * rows / plot.height;
    const int r1 = std::max(r0 + 1, (y + 1) * rows / plot.height);
    for (int x = 0; x < plot.width; ++x) {
      const int c0 = x * bins / plot.width;
      const int c1 = std::max(c0 + 1, (x + 1) * bins / plot.width);
      std::array<int, 3> sum{};
      int count = 0;
      for (int r = r0; r < r1; ++r) {
        for (int c = c0; c < c1; ++c) {
          const map::OverviewCell& cell = overview.cell(r, c);
          if (cell.hasColour == 0) continue;
          sum[0] += cell.blue;
          sum[1] += cell.green;
          sum[2] += cell.red;
          ++count;
        }
      }
      out[x] = count == 0 ? detail::kNoDataGrey
                          : cv::Vec3b(static_cast<std::uint8_t>((sum[0] + count / 2) / count),
                                      static_cast<std::uint8_t>((sum[1] + count / 2) / count),
                                      static_cast<std::uint8_t>((sum[2] + count / 2) / count));
    }
  }
  drawUnrolledAxes(image, layout, "Wall colour (unrolled)");
  const int legendX = plot.x + plot.width + 24;
  const cv::Rect box(legendX, plot.y + 10, 16, 16);
  cv::rectangle(image, box,
                cv::Scalar(detail::kNoDataGrey[0], detail::kNoDataGrey[1], detail::kNoDataGrey[2]),
                cv::FILLED);
  cv::rectangle(image, box, detail::kInk, 1);
  detail::drawText(image, "no colour", {legendX + 24, plot.y + 18}, 0.52, detail::kInk);
  return image;
}

}  // namespace pipescan::report
