#include "pipescan/map/defect_segmenter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "pipescan/common/input_error.h"

namespace pipescan::map {

std::string_view defectKindName(DefectKind kind) {
  return kind == DefectKind::Cavity ? "cavity" : "protrusion";
}

namespace {

// Half the number of cells of `cellMm` that best fill `windowMm` with an odd count, 0..2.
// Clockwise angle from `from` to `to`, [0, 360).
double clockwise(double from, double to) {
  const double angle = std::fmod(to - from, 360.0);
  return angle < 0.0 ? angle + 360.0 : angle;
}

// Whether the clock extents of a and b overlap or come within `gapDeg` of each other.
bool clockTouches(const Defect& a, const Defect& b, double gapDeg) {
  return clockwise(a.clockFromDeg, b.clockFromDeg) <= a.clockExtentDeg() + gapDeg ||
         clockwise(b.clockFromDeg, a.clockFromDeg) <= b.clockExtentDeg() + gapDeg;
}

// The smallest clockwise extent covering both a and b (which touch).
void unionClock(const Defect& a, const Defect& b, double& from, double& extent) {
  const double fromA =
      std::max(a.clockExtentDeg(), clockwise(a.clockFromDeg, b.clockFromDeg) + b.clockExtentDeg());
  const double fromB =
      std::max(b.clockExtentDeg(), clockwise(b.clockFromDeg, a.clockFromDeg) + a.clockExtentDeg());
  if (fromA <= fromB) {
    from = a.clockFromDeg;
    extent = fromA;
  } else {
    from = b.clockFromDeg;
    extent = fromB;
  }
  extent = std::min(extent, 360.0);
}

int halfWindow(double windowMm, double cellMm) {
  if (!(windowMm > 0.0) || !(cellMm > 0.0)) return 0;
  return static_cast<int>(std::clamp(std::lround((windowMm / cellMm - 1.0) / 2.0), 0L, 2L));
}

}  // namespace

DefectSegmenter::DefectSegmenter(int clockBins, double rowMm, const DefectOptions& options)
    : clockBins_(clockBins), rowMm_(rowMm), options_(options), lag_(0) {
  if (clockBins < 8) {
    throw InputError("defect segmentation: " + std::to_string(clockBins) +
                     " clock bins; need at least 8");
  }
  if (!(rowMm > 0.0)) {
    throw InputError("defect segmentation: row length " + std::to_string(rowMm) +
                     " mm; must be > 0");
  }
  if (!(options.thresholdMm > 0.0)) {
    throw InputError("defect option threshold_mm = " + std::to_string(options.thresholdMm) +
                     ": must be > 0");
  }
  if (!(options.extentThresholdMm > 0.0) || options.extentThresholdMm > options.thresholdMm) {
    throw InputError(
        "defect option extent_threshold_mm = " + std::to_string(options.extentThresholdMm) +
        ": must be > 0 and <= " + "threshold_mm (" + std::to_string(options.thresholdMm) + ")");
  }
  if (!(options.minAreaMm2 >= 0.0)) {
    throw InputError("defect option min_area_mm2 = " + std::to_string(options.minAreaMm2) +
                     ": must be >= 0");
  }
  if (!(options.broadAreaMm2 >= 0.0)) {
    throw InputError("defect option broad_area_mm2 = " + std::to_string(options.broadAreaMm2) +
                     ": must be >= 0 (0: off)");
  }
  if (!(options.peakWindowMm >= 0.0 && options.peakWindowMm <= 50.0)) {
    throw InputError("defect option peak_window_mm = " + std::to_string(options.peakWindowMm) +
                     ": must be in [0, 50]");
  }
  if (options.maxDefects < 1) {
    throw InputError("defect option max_defects = " + std::to_string(options.maxDefects) +
                     ": must be >= 1");
  }
  lag_ = halfWindow(options.peakWindowMm, rowMm);
  const auto bins = static_cast<std::size_t>(clockBins);
  const std::size_t bufferRows = static_cast<std::size_t>(2 * lag_ + 1);
  rows_.assign(bufferRows * bins, std::numeric_limits<float>::quiet_NaN());
  rowRadius_.assign(bufferRows, 0.0);
  rowIndex_.assign(bufferRows, 0);
  previousLabels_.assign(bins, -1);
  currentLabels_.assign(bins, -1);
  smoothed_.assign(bins, 0.0f);
  // At most bins / 2 separate regions touch a row (8-connected regions need a free cell
  // between them), so the previous and the current row together need at most `bins` entries.
  const std::size_t pool = 2 * bins + 4;
  regions_.resize(pool);
  wordsPerRegion_ = (bins + 63) / 64;
  occupancy_.assign(pool * wordsPerRegion_, 0);
  freeList_.reserve(pool);
  for (std::size_t i = pool; i-- > 0;) freeList_.push_back(static_cast<std::int32_t>(i));
  live_.reserve(pool);
  liveNext_.reserve(pool);
}

void DefectSegmenter::pushRow(std::int64_t row, std::span<const float> localMm,
                              double wallRadiusMm) {
  if (started_ && row != nextRow_) finish();
  if (!started_) {
    started_ = true;
    rowsBuffered_ = 0;
    lastLabelledRow_ = row - 1;
  }
  const std::int64_t bufferRows = 2 * lag_ + 1;
  const auto slot = static_cast<std::size_t>(((row % bufferRows) + bufferRows) % bufferRows);
  const auto bins = static_cast<std::size_t>(clockBins_);
  float* stored = rows_.data() + slot * bins;
  const std::size_t count = std::min(bins, localMm.size());
  for (std::size_t c = 0; c < count; ++c) stored[c] = localMm[c];
  for (std::size_t c = count; c < bins; ++c) stored[c] = std::numeric_limits<float>::quiet_NaN();
  rowRadius_[slot] = wallRadiusMm;
  rowIndex_[slot] = row;
  ++rowsBuffered_;
  nextRow_ = row + 1;
  if (rowsBuffered_ > lag_) {
    const std::int64_t labelRowIndex = row - lag_;
    const auto labelSlot =
        static_cast<std::size_t>(((labelRowIndex % bufferRows) + bufferRows) % bufferRows);
    smoothRow(static_cast<int>(labelSlot), smoothed_);
    labelRow(labelRowIndex, std::span<const float>(rows_.data() + labelSlot * bins, bins),
             smoothed_, rowRadius_[labelSlot]);
    lastLabelledRow_ = labelRowIndex;
  }
}

void DefectSegmenter::smoothRow(int bufferRow, std::span<float> out) const {
  const auto bins = static_cast<std::ptrdiff_t>(clockBins_);
  const std::int64_t bufferRows = 2 * lag_ + 1;
  const std::int64_t centreRow = rowIndex_[static_cast<std::size_t>(bufferRow)];
  const float* centre =
      rows_.data() + static_cast<std::size_t>(bufferRow) * static_cast<std::size_t>(bins);
  const float extent = static_cast<float>(options_.extentThresholdMm);
  const double cellArcMm =
      rowRadius_[static_cast<std::size_t>(bufferRow)] * 2.0 * std::numbers::pi / clockBins_;
  const std::ptrdiff_t columns = halfWindow(options_.peakWindowMm, cellArcMm);
  for (std::ptrdiff_t c = 0; c < bins; ++c) {
    const float value = centre[c];
    out[static_cast<std::size_t>(c)] = value;
    if ((lag_ == 0 && columns == 0) || !(std::abs(value) >= extent)) continue;
    double sum = 0.0;
    int count = 0;
    for (std::int64_t dr = -lag_; dr <= lag_; ++dr) {
      const std::int64_t row = centreRow + dr;
      // Only rows of this field that have arrived (the first rows and, at the end, the last
      // rows have a one-sided window).
      if (row > nextRow_ - 1 || row <= nextRow_ - 1 - rowsBuffered_) continue;
      const auto slot = static_cast<std::size_t>(((row % bufferRows) + bufferRows) % bufferRows);
      if (rowIndex_[slot] != row) continue;
      const float* values = rows_.data() + slot * static_cast<std::size_t>(bins);
      for (std::ptrdiff_t dc = -columns; dc <= columns; ++dc) {
        const std::ptrdiff_t column = ((c + dc) % bins + bins) % bins;
        const float v = values[column];
        if (std::isfinite(v)) {
          sum += static_cast<double>(v);
          ++count;
        }
      }
    }
    out[static_cast<std::size_t>(c)] = static_cast<float>(sum / count);
  }
}

void DefectSegmenter::labelRow(std::int64_t row, std::span<const float> local,
                               std::span<const float> smoothed, double wallRadiusMm) {
  const std::int32_t bins = clockBins_;
  const float extent = static_cast<float>(options_.extentThresholdMm);
  auto signOf = [extent](float v) -> std::int8_t {
    if (v >= extent) return 1;
    if (v <= -extent) return -1;
    return 0;  // also NaN
  };
  for (std::int32_t c = 0; c < bins; ++c) {
    const float value = local[static_cast<std::size_t>(c)];
    const std::int8_t sign = signOf(value);
    currentLabels_[static_cast<std::size_t>(c)] = -1;
    if (sign == 0) continue;
    std::int32_t label = -1;
    auto consider = [&](std::int32_t candidate) {
      if (candidate < 0) return;
      const std::int32_t root = find(candidate);
      if (regions_[static_cast<std::size_t>(root)].sign != sign) return;
      label = label < 0 ? root : unite(label, root);
    };
    if (c > 0) consider(currentLabels_[static_cast<std::size_t>(c - 1)]);
    consider(previousLabels_[static_cast<std::size_t>((c - 1 + bins) % bins)]);
    consider(previousLabels_[static_cast<std::size_t>(c)]);
    consider(previousLabels_[static_cast<std::size_t>((c + 1) % bins)]);
    if (label < 0) label = allocate(sign, row);
    if (label < 0) {
      ++cellsUnlabelled_;
      continue;
    }
    currentLabels_[static_cast<std::size_t>(c)] = label;
    addCell(find(label), row, c, value, smoothed[static_cast<std::size_t>(c)], wallRadiusMm);
  }
  // The row closes on itself at 0/360 deg.
  const std::int32_t first = currentLabels_.front();
  const std::int32_t last = currentLabels_.back();
  if (first >= 0 && last >= 0) {
    const std::int32_t a = find(first);
    const std::int32_t b = find(last);
    if (a != b &&
        regions_[static_cast<std::size_t>(a)].sign == regions_[static_cast<std::size_t>(b)].sign) {
      unite(a, b);
    }
  }
  for (std::int32_t& label : currentLabels_) {
    if (label < 0) continue;
    label = find(label);
    regions_[static_cast<std::size_t>(label)].stampRow = row;
  }
  // Regions that no cell of this row continues are complete; merged-away entries are free.
  liveNext_.clear();
  for (const std::int32_t index : live_) {
    Region& region = regions_[static_cast<std::size_t>(index)];
    if (region.parent != index) {
      release(index);
    } else if (region.stampRow != row) {
      emit(index);
      release(index);
    } else {
      liveNext_.push_back(index);
    }
  }
  live_.swap(liveNext_);
  previousLabels_.swap(currentLabels_);
}

std::int32_t DefectSegmenter::allocate(std::int8_t sign, std::int64_t row) {
  if (freeList_.empty()) return -1;
  const std::int32_t index = freeList_.back();
  freeList_.pop_back();
  Region& region = regions_[static_cast<std::size_t>(index)];
  region = Region{};
  region.parent = index;
  region.sign = sign;
  region.firstRow = row;
  region.lastRow = row;
  region.stampRow = row;
  region.peakMm = 0.0f;
  region.peakRow = row;
  std::fill_n(occupancy_.begin() +
                  static_cast<std::ptrdiff_t>(static_cast<std::size_t>(index) * wordsPerRegion_),
              wordsPerRegion_, 0);
  live_.push_back(index);
  return index;
}

std::int32_t DefectSegmenter::find(std::int32_t index) {
  std::int32_t root = index;
  while (regions_[static_cast<std::size_t>(root)].parent != root) {
    root = regions_[static_cast<std::size_t>(root)].parent;
  }
  while (regions_[static_cast<std::size_t>(index)].parent != root) {
    const std::int32_t next = regions_[static_cast<std::size_t>(index)].parent;
    regions_[static_cast<std::size_t>(index)].parent = root;
    index = next;
  }
  return root;
}

std::int32_t DefectSegmenter::unite(std::int32_t a, std::int32_t b) {
  a = find(a);
  b = find(b);
  if (a == b) return a;
  Region& keep = regions_[static_cast<std::size_t>(a)];
  Region& gone = regions_[static_cast<std::size_t>(b)];
  gone.parent = a;
  keep.seeded = keep.seeded || gone.seeded;
  keep.firstRow = std::min(keep.firstRow, gone.firstRow);
  keep.lastRow = std::max(keep.lastRow, gone.lastRow);
  keep.stampRow = std::max(keep.stampRow, gone.stampRow);
  keep.areaMm2 += gone.areaMm2;
  keep.radiusSumMm += gone.radiusSumMm;
  if (gone.cells > 0 && (keep.cells == 0 || keep.sign * gone.peakMm > keep.sign * keep.peakMm)) {
    keep.peakMm = gone.peakMm;
    keep.peakRow = gone.peakRow;
    keep.peakColumn = gone.peakColumn;
  }
  keep.cells += gone.cells;
  const std::size_t keepWords = static_cast<std::size_t>(a) * wordsPerRegion_;
  const std::size_t goneWords = static_cast<std::size_t>(b) * wordsPerRegion_;
  for (std::size_t w = 0; w < wordsPerRegion_; ++w)
    occupancy_[keepWords + w] |= occupancy_[goneWords + w];
  return a;
}

void DefectSegmenter::addCell(std::int32_t root, std::int64_t row, std::int32_t column, float value,
                              float smoothed, double wallRadiusMm) {
  Region& region = regions_[static_cast<std::size_t>(root)];
  const double binRad = 2.0 * std::numbers::pi / clockBins_;
  const float peakCandidate = options_.peakWindowMm > 0.0 ? smoothed : value;
  if (region.cells == 0 || region.sign * peakCandidate > region.sign * region.peakMm) {
    region.peakMm = peakCandidate;
    region.peakRow = row;
    region.peakColumn = column;
  }
  ++region.cells;
  region.areaMm2 += wallRadiusMm * binRad * rowMm_;
  region.radiusSumMm += wallRadiusMm;
  region.firstRow = std::min(region.firstRow, row);
  region.lastRow = std::max(region.lastRow, row);
  if (std::abs(value) >= static_cast<float>(options_.thresholdMm)) region.seeded = true;
  occupancy_[static_cast<std::size_t>(root) * wordsPerRegion_ +
             static_cast<std::size_t>(column) / 64] |= std::uint64_t{1}
                                                       << (static_cast<unsigned>(column) % 64);
}

void DefectSegmenter::emit(std::int32_t root) {
  const Region& region = regions_[static_cast<std::size_t>(root)];
  // The averaged peak must reach the extent threshold on the region's own side: a few cells
  // past the seed threshold inside a neighbourhood of the other sign (an artefact at another
  // defect's edge) are not a defect.
  const bool peakOnItsSide =
      region.sign * region.peakMm >= static_cast<float>(options_.extentThresholdMm);
  const bool broad = options_.broadAreaMm2 > 0.0 && region.areaMm2 >= options_.broadAreaMm2;
  if (!(region.seeded || broad) || region.cells == 0 || region.areaMm2 < options_.minAreaMm2 ||
      !peakOnItsSide) {
    return;
  }
  if (defects_.size() >= static_cast<std::size_t>(options_.maxDefects)) {
    ++defectsDropped_;
    return;
  }
  const std::uint64_t* bits = occupancy_.data() + static_cast<std::size_t>(root) * wordsPerRegion_;
  auto occupied = [bits](std::int32_t column) {
    return ((bits[static_cast<std::size_t>(column) / 64] >> (static_cast<unsigned>(column) % 64)) &
            1U) != 0;
  };
  // The clock extent is the complement of the longest circular run of unoccupied bins.
  const std::int32_t bins = clockBins_;
  std::int32_t anyOccupied = 0;
  while (!occupied(anyOccupied)) ++anyOccupied;
  std::int32_t bestStart = -1;
  std::int32_t bestLength = 0;
  std::int32_t runStart = -1;
  std::int32_t runLength = 0;
  for (std::int32_t step = 1; step <= bins; ++step) {
    const std::int32_t column = (anyOccupied + step) % bins;
    if (!occupied(column)) {
      if (runLength == 0) runStart = column;
      ++runLength;
      if (runLength > bestLength) {
        bestLength = runLength;
        bestStart = runStart;
      }
    } else {
      runLength = 0;
    }
  }
  const double binDeg = 360.0 / bins;
  Defect defect;
  defect.kind = region.sign > 0 ? DefectKind::Cavity : DefectKind::Protrusion;
  defect.startMm = static_cast<double>(region.firstRow) * rowMm_;
  defect.endMm = static_cast<double>(region.lastRow + 1) * rowMm_;
  if (bestLength == 0) {
    defect.clockFromDeg = 0.0;
    defect.clockToDeg = 360.0;
  } else {
    defect.clockFromDeg = ((bestStart + bestLength) % bins) * binDeg;
    defect.clockToDeg = bestStart * binDeg;
    if (defect.clockToDeg == 0.0) defect.clockToDeg = 360.0;
  }
  defect.peakMm = static_cast<double>(region.peakMm);
  defect.peakDistanceMm = (static_cast<double>(region.peakRow) + 0.5) * rowMm_;
  defect.peakClockDeg = (region.peakColumn + 0.5) * binDeg;
  defect.areaMm2 = region.areaMm2;
  const double meanRadiusMm = region.radiusSumMm / static_cast<double>(region.cells);
  defect.widthMm = defect.clockExtentDeg() * std::numbers::pi / 180.0 * meanRadiusMm;
  defect.cells = region.cells;
  defects_.push_back(defect);
}

void DefectSegmenter::release(std::int32_t index) {
  freeList_.push_back(index);
}

void DefectSegmenter::finish() {
  if (!started_) return;
  const std::int64_t bufferRows = 2 * lag_ + 1;
  const auto bins = static_cast<std::size_t>(clockBins_);
  for (std::int64_t row = lastLabelledRow_ + 1; row < nextRow_; ++row) {
    const auto slot = static_cast<std::size_t>(((row % bufferRows) + bufferRows) % bufferRows);
    smoothRow(static_cast<int>(slot), smoothed_);
    labelRow(row, std::span<const float>(rows_.data() + slot * bins, bins), smoothed_,
             rowRadius_[slot]);
    lastLabelledRow_ = row;
  }
  for (const std::int32_t index : live_) {
    if (regions_[static_cast<std::size_t>(index)].parent == index) emit(index);
    release(index);
  }
  live_.clear();
  std::fill(previousLabels_.begin(), previousLabels_.end(), -1);
  started_ = false;
  rowsBuffered_ = 0;
}

std::size_t DefectSegmenter::memoryBytes() const {
  return rows_.capacity() * sizeof(float) + rowRadius_.capacity() * sizeof(double) +
         rowIndex_.capacity() * sizeof(std::int64_t) +
         (previousLabels_.capacity() + currentLabels_.capacity()) * sizeof(std::int32_t) +
         smoothed_.capacity() * sizeof(float) + regions_.capacity() * sizeof(Region) +
         occupancy_.capacity() * sizeof(std::uint64_t) +
         (freeList_.capacity() + live_.capacity() + liveNext_.capacity()) * sizeof(std::int32_t);
}

void mergeTouchingDefects(std::vector<Defect>& defects, double gapMm, double gapDeg) {
  for (bool merged = true; merged;) {
    merged = false;
    for (std::size_t i = 0; i < defects.size() && !merged; ++i) {
      for (std::size_t j = i + 1; j < defects.size() && !merged; ++j) {
        Defect& a = defects[i];
        const Defect& b = defects[j];
        if (a.kind != b.kind) continue;
        if (b.startMm > a.endMm + gapMm || a.startMm > b.endMm + gapMm) continue;
        if (!clockTouches(a, b, gapDeg)) continue;
        double from = 0.0;
        double extent = 0.0;
        unionClock(a, b, from, extent);
        const double radiusA = a.widthMm / std::max(a.clockExtentDeg(), 1e-9);  // mm per deg
        if (std::abs(b.peakMm) > std::abs(a.peakMm)) {
          a.peakMm = b.peakMm;
          a.peakDistanceMm = b.peakDistanceMm;
          a.peakClockDeg = b.peakClockDeg;
        }
        a.startMm = std::min(a.startMm, b.startMm);
        a.endMm = std::max(a.endMm, b.endMm);
        a.clockFromDeg = from;
        a.clockToDeg = extent >= 360.0 ? from : std::fmod(from + extent, 360.0);
        if (extent >= 360.0) {
          a.clockFromDeg = 0.0;
          a.clockToDeg = 360.0;
        } else if (a.clockToDeg == 0.0) {
          a.clockToDeg = 360.0;
        }
        a.areaMm2 += b.areaMm2;
        a.cells += b.cells;
        a.widthMm = a.clockExtentDeg() * radiusA;
        defects.erase(defects.begin() + static_cast<std::ptrdiff_t>(j));
        merged = true;
      }
    }
  }
}

}  // namespace pipescan::map
