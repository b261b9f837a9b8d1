#include "pipescan/map/map_overview.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pipescan::map {

namespace {

std::int16_t toCentiMm(float deviationMm) {
  const float centi = std::round(deviationMm * 100.0f);
  return static_cast<std::int16_t>(std::clamp(centi, -32767.0f, 32767.0f));
}

}  // namespace

MapOverview::MapOverview(int clockBins, double rowMm, int maxRows)
    : clockBins_(clockBins), rowMm_(rowMm), maxRows_(std::max(2, maxRows - maxRows % 2)) {
  const auto bins = static_cast<std::size_t>(clockBins_);
  cells_.resize(static_cast<std::size_t>(maxRows_) * bins);
  pendingDeviation_.assign(bins, std::numeric_limits<float>::quiet_NaN());
  pendingColour_.assign(3 * bins, 0);
  pendingColourCount_.assign(bins, 0);
}

std::optional<float> MapOverview::deviationMm(int row, int column) const {
  const OverviewCell& c = cell(row, column);
  if (c.deviationCentiMm == OverviewCell::kNoData) return std::nullopt;
  return static_cast<float>(c.deviationCentiMm) * 0.01f;
}

void MapOverview::pushRow(std::int64_t row, std::span<const float> deviationMm,
                          std::span<const std::uint8_t> bgr,
                          std::span<const std::uint8_t> hasColour) {
  const auto bins = static_cast<std::size_t>(clockBins_);
  bool hasData = false;
  for (std::size_t c = 0; c < bins && c < deviationMm.size(); ++c) {
    if (std::isfinite(deviationMm[c])) {
      hasData = true;
      break;
    }
  }
  if (!started_) {
    if (!hasData) return;
    started_ = true;
    firstRow_ = row;
    pendingRow_ = 0;
  }
  // Close the rows before this one; when the overview is full, halve its axial resolution
  // instead (the pending row then continues as the first half of a merged row).
  while ((row - firstRow_) / rowsPerCell_ > pendingRow_) {
    if (rows_ == maxRows_) {
      mergePairs();
    } else {
      commitPending();
    }
  }
  for (std::size_t c = 0; c < bins && c < deviationMm.size(); ++c) {
    const float value = deviationMm[c];
    if (std::isfinite(value)) {
      float& extreme = pendingDeviation_[c];
      if (!std::isfinite(extreme) || std::abs(value) > std::abs(extreme)) extreme = value;
      pendingHasData_ = true;
    }
    if (c < hasColour.size() && hasColour[c] != 0 && 3 * c + 2 < bgr.size()) {
      for (std::size_t k = 0; k < 3; ++k) pendingColour_[3 * c + k] += bgr[3 * c + k];
      ++pendingColourCount_[c];
    }
  }
}

void MapOverview::commitPending() {
  const auto bins = static_cast<std::size_t>(clockBins_);
  OverviewCell* out = cells_.data() + static_cast<std::size_t>(rows_) * bins;
  for (std::size_t c = 0; c < bins; ++c) {
    OverviewCell cellOut;
    if (std::isfinite(pendingDeviation_[c]))
      cellOut.deviationCentiMm = toCentiMm(pendingDeviation_[c]);
    if (pendingColourCount_[c] > 0) {
      const std::uint32_t n = pendingColourCount_[c];
      cellOut.blue = static_cast<std::uint8_t>((pendingColour_[3 * c] + n / 2) / n);
      cellOut.green = static_cast<std::uint8_t>((pendingColour_[3 * c + 1] + n / 2) / n);
      cellOut.red = static_cast<std::uint8_t>((pendingColour_[3 * c + 2] + n / 2) / n);
      cellOut.hasColour = 1;
    }
    out[c] = cellOut;
    pendingDeviation_[c] = std::numeric_limits<float>::quiet_NaN();
    pendingColour_[3 * c] = pendingColour_[3 * c + 1] = pendingColour_[3 * c + 2] = 0;
    pendingColourCount_[c] = 0;
  }
  if (pendingHasData_) lastDataRow_ = rows_;
  pendingHasData_ = false;
  ++rows_;
  ++pendingRow_;
}

void MapOverview::mergePairs() {
  const auto bins = static_cast<std::size_t>(clockBins_);
  const int merged = rows_ / 2;
  for (int r = 0; r < merged; ++r) {
    const OverviewCell* a = cells_.data() + static_cast<std::size_t>(2 * r) * bins;
    const OverviewCell* b = a + bins;
    OverviewCell* out = cells_.data() + static_cast<std::size_t>(r) * bins;
    for (std::size_t c = 0; c < bins; ++c) {
      OverviewCell result;
      const bool aData = a[c].deviationCentiMm != OverviewCell::kNoData;
      const bool bData = b[c].deviationCentiMm != OverviewCell::kNoData;
      if (aData && bData) {
        result.deviationCentiMm = std::abs(a[c].deviationCentiMm) >= std::abs(b[c].deviationCentiMm)
                                      ? a[c].deviationCentiMm
                                      : b[c].deviationCentiMm;
      } else if (aData || bData) {
        result.deviationCentiMm = aData ? a[c].deviationCentiMm : b[c].deviationCentiMm;
      }
      if (a[c].hasColour != 0 && b[c].hasColour != 0) {
        result.blue = static_cast<std::uint8_t>((a[c].blue + b[c].blue + 1) / 2);
        result.green = static_cast<std::uint8_t>((a[c].green + b[c].green + 1) / 2);
        result.red = static_cast<std::uint8_t>((a[c].red + b[c].red + 1) / 2);
        result.hasColour = 1;
      } else if (a[c].hasColour != 0 || b[c].hasColour != 0) {
        const OverviewCell& source = a[c].hasColour != 0 ? a[c] : b[c];
        result.blue = source.blue;
        result.green = source.green;
        result.red = source.red;
        result.hasColour = 1;
      }
      out[c] = result;
    }
  }
  rows_ = merged;
  if (lastDataRow_ >= 0) lastDataRow_ /= 2;
  rowsPerCell_ *= 2;
  // The pending row (index maxRows before) becomes the first half of merged row maxRows / 2.
  pendingRow_ = rows_;
}

void MapOverview::finish() {
  if (!started_) return;
  if (pendingHasData_) {
    if (rows_ == maxRows_) mergePairs();
    commitPending();
  }
  rows_ = static_cast<int>(lastDataRow_ + 1);
  pendingRow_ = rows_;
  // Further rows would continue after the trailing gap; a finished overview is final.
}

std::size_t MapOverview::memoryBytes() const {
  return cells_.capacity() * sizeof(OverviewCell) + pendingDeviation_.capacity() * sizeof(float) +
         (pendingColour_.capacity() + pendingColourCount_.capacity()) * sizeof(std::uint32_t);
}

}  // namespace pipescan::map
