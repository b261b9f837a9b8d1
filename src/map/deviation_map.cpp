#include "pipescan/map/deviation_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "pipescan/common/input_error.h"
#include "pipescan/map/cross_section_frame.h"

namespace pipescan::map {

namespace {

int clockBinsOf(const DeviationMapOptions& options) {
  const double bins = 360.0 / options.clockBinDeg;
  if (!(options.clockBinDeg >= 0.05 && options.clockBinDeg <= 10.0) ||
      std::abs(bins - std::round(bins)) > 1e-6) {
    throw InputError("deviation map option clock_bin_deg = " + std::to_string(options.clockBinDeg) +
                     ": must be in [0.05, 10] and divide 360 into a whole number of bins");
  }
  return static_cast<int>(std::lround(bins));
}

const DeviationMapOptions& validated(const DeviationMapOptions& options) {
  if (!(options.rowMm >= 0.05 && options.rowMm <= 100.0)) {
    throw InputError("deviation map option row_mm = " + std::to_string(options.rowMm) +
                     ": must be in [0.05, 100]");
  }
  if (options.windowRows < 8 || options.windowRows > 100000) {
    throw InputError("deviation map option window_rows = " + std::to_string(options.windowRows) +
                     ": must be in [8, 100000]");
  }
  if (options.gapFillRows < 0 || options.gapFillRows > options.windowRows / 2) {
    throw InputError("deviation map option gap_fill_rows = " + std::to_string(options.gapFillRows) +
                     ": must be in [0, window_rows / 2]");
  }
  if (options.clockGapFillColumns < 0 || options.clockGapFillColumns > 16) {
    throw InputError("deviation map option clock_gap_fill_columns = " +
                     std::to_string(options.clockGapFillColumns) + ": must be in [0, 16]");
  }
  if (!(options.bandWindowMm >= 0.0) ||
      options.bandWindowMm > static_cast<double>(options.windowRows) * options.rowMm) {
    throw InputError(
        "deviation map option band_window_mm = " + std::to_string(options.bandWindowMm) +
        ": must be in [0, window_rows * row_mm]");
  }
  if (!(options.minPointQuality >= 0.0 && options.minPointQuality <= 1.0)) {
    throw InputError("deviation map option min_point_quality = " +
                     std::to_string(options.minPointQuality) + ": must be in [0, 1]");
  }
  if (options.overviewMaxRows < 2 || options.overviewMaxRows > 1000000) {
    throw InputError("deviation map option overview_max_rows = " +
                     std::to_string(options.overviewMaxRows) + ": must be in [2, 1000000]");
  }
  return options;
}

constexpr std::int64_t kNoRow = std::numeric_limits<std::int64_t>::min();

}  // namespace

DeviationMap::DeviationMap(const DeviationMapOptions& options)
    : options_(validated(options)),
      clockBins_(clockBinsOf(options)),
      filter_(options.filter),
      segmenter_(clockBins_, options.rowMm, options.defects),
      overview_(clockBins_, options.rowMm, options.overviewMaxRows) {
  const auto bins = static_cast<std::size_t>(clockBins_);
  const std::size_t cells = bins * static_cast<std::size_t>(options.windowRows);
  rawSum_.assign(cells, 0.0f);
  localSum_.assign(cells, 0.0f);
  count_.assign(cells, 0);
  colourSum_.assign(3 * cells, 0);
  colourCount_.assign(cells, 0);
  rowRadiusSum_.assign(static_cast<std::size_t>(options.windowRows), 0.0);
  rowRadiusCount_.assign(static_cast<std::size_t>(options.windowRows), 0);
  lastRow_.assign(bins, kNoRow);
  lastRaw_.assign(bins, 0.0f);
  lastLocal_.assign(bins, 0.0f);
  lastColour_.assign(3 * bins, 0);
  lastHasColour_.assign(bins, 0);
  rowRaw_.assign(bins, 0.0f);
  rowLocal_.assign(bins, 0.0f);
  rowColour_.assign(3 * bins, 0);
  rowHasColour_.assign(bins, 0);
  rowFilled_.assign(bins, 0);
  bandHalfRows_ =
      static_cast<std::int64_t>(std::lround(0.5 * options.bandWindowMm / options.rowMm));
  if (bandHalfRows_ > 0) {
    pastRadius_.assign(static_cast<std::size_t>(bandHalfRows_),
                       std::numeric_limits<double>::quiet_NaN());
    pastRow_.assign(static_cast<std::size_t>(bandHalfRows_), kNoRow);
    bandScratch_.assign(static_cast<std::size_t>(2 * bandHalfRows_ + 1), 0.0);
  }
}

std::size_t DeviationMap::slotOf(std::int64_t row) const {
  const std::int64_t window = options_.windowRows;
  return static_cast<std::size_t>(((row % window) + window) % window);
}

void DeviationMap::addRing(const profile::RingScan& ring) {
  if (finished_ || !ring.valid || ring.points.empty()) return;
  ++ringsAdded_;
  const std::size_t n = ring.points.size();
  if (samples_.size() != n) samples_.resize(n);
  const CrossSectionFrame frame(ring.centerMm, ring.axis);
  for (std::size_t i = 0; i < n; ++i) {
    const profile::RingPoint& point = ring.points[i];
    SectionSample& sample = samples_[i];
    sample.valid = point.valid && point.positionMm.allFinite() &&
                   std::isfinite(point.deviationMm) && std::isfinite(point.localDeviationMm);
    if (sample.valid && static_cast<double>(point.quality) < options_.minPointQuality) {
      sample.valid = false;
      ++pointsLowQuality_;
    }
    if (!sample.valid) continue;
    const Eigen::Vector3f section = frame.toSection(point.positionMm);
    sample.clockDeg = CrossSectionFrame::clockDeg(section.x(), section.y());
    sample.axialMm = section.z();
    sample.deviationMm = point.deviationMm;
    sample.localMm = point.localDeviationMm;
  }
  const std::size_t accepted = filter_.apply(samples_);
  std::size_t valid = 0;
  for (const SectionSample& sample : samples_) valid += sample.valid ? 1 : 0;
  spikesRejected_ += static_cast<std::int64_t>(valid - accepted);
  if (accepted == 0) return;

  const double radiusMm = ring.diameterMm > 0.0 && std::isfinite(ring.diameterMm)
                              ? 0.5 * ring.diameterMm
                              : lastRadiusMm_;
  if (radiusMm > 0.0) lastRadiusMm_ = radiusMm;
  const double rowMm = options_.rowMm;
  const double binDeg = options_.clockBinDeg;
  auto rowOf = [&](const SectionSample& sample) {
    return static_cast<std::int64_t>(
        std::floor((ring.distanceMm + static_cast<double>(sample.axialMm)) / rowMm));
  };
  if (!started_) {
    std::int64_t minRow = std::numeric_limits<std::int64_t>::max();
    for (const SectionSample& sample : samples_) {
      if (sample.accepted) minRow = std::min(minRow, rowOf(sample));
    }
    // Leave a quarter of the window behind the first ring for the robot backing up.
    baseRow_ = minRow - options_.windowRows / 4;
    maxRowWithData_ = minRow;
    firstRowWithData_ = minRow;
    started_ = true;
  }
  const auto bins = static_cast<std::size_t>(clockBins_);
  for (std::size_t i = 0; i < n; ++i) {
    const SectionSample& sample = samples_[i];
    if (!sample.accepted) continue;
    const std::int64_t row = rowOf(sample);
    if (row < baseRow_) {
      ++pointsLate_;
      continue;
    }
    if (row >= baseRow_ + options_.windowRows) finalizeThrough(row - options_.windowRows);
    const auto column = std::min(
        static_cast<std::size_t>(std::max(0.0, static_cast<double>(sample.clockDeg) / binDeg)),
        bins - 1);
    const std::size_t slot = slotOf(row);
    const std::size_t cell = slot * bins + column;
    rawSum_[cell] += sample.deviationMm;
    localSum_[cell] += sample.localMm;
    ++count_[cell];
    const profile::RingPoint& point = ring.points[i];
    if (point.hasColour) {
      colourSum_[3 * cell] += point.blue;
      colourSum_[3 * cell + 1] += point.green;
      colourSum_[3 * cell + 2] += point.red;
      ++colourCount_[cell];
    }
    if (radiusMm > 0.0) {
      rowRadiusSum_[slot] += radiusMm;
      ++rowRadiusCount_[slot];
    }
    maxRowWithData_ = std::max(maxRowWithData_, row);
    ++pointsBinned_;
  }
}

void DeviationMap::finalizeThrough(std::int64_t lastRow) {
  while (baseRow_ <= lastRow) {
    if (baseRow_ > maxRowWithData_) {
      // Nothing but empty rows left up to lastRow (a jump in distance): skip them at once.
      baseRow_ = lastRow + 1;
      return;
    }
    finalizeRow(baseRow_);
    ++baseRow_;
  }
}

void DeviationMap::finalizeRow(std::int64_t row) {
  const auto bins = static_cast<std::size_t>(clockBins_);
  const std::size_t slot = slotOf(row);
  const std::int64_t gapFill = options_.gapFillRows;
  const auto jumpMm = static_cast<float>(options_.defects.thresholdMm);
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t c = 0; c < bins; ++c) {
    const std::size_t cell = slot * bins + c;
    rowHasColour_[c] = 0;
    if (count_[cell] > 0) {
      const auto n = static_cast<float>(count_[cell]);
      rowRaw_[c] = rawSum_[cell] / n;
      rowLocal_[c] = localSum_[cell] / n;
      if (colourCount_[cell] > 0) {
        const std::uint32_t m = colourCount_[cell];
        for (std::size_t k = 0; k < 3; ++k) {
          rowColour_[3 * c + k] = static_cast<std::uint8_t>((colourSum_[3 * cell + k] + m / 2) / m);
        }
        rowHasColour_[c] = 1;
      }
      continue;
    }
    rowRaw_[c] = kNaN;
    rowLocal_[c] = kNaN;
    if (gapFill == 0 || lastRow_[c] == kNoRow || row - lastRow_[c] > gapFill) continue;
    // Linear interpolation between the last measured row of this column and the next one in
    // the window (the rows ahead of a final row are nearly complete: data keeps arriving up to
    // windowRows ahead before a row is finalised).
    for (std::int64_t ahead = 1; ahead <= gapFill && row + ahead <= maxRowWithData_; ++ahead) {
      const std::int64_t next = row + ahead;
      if (next - lastRow_[c] > gapFill + 1) break;
      const std::size_t nextCell = slotOf(next) * bins + c;
      if (count_[nextCell] == 0) continue;
      const auto n = static_cast<float>(count_[nextCell]);
      // A jump of a defect's threshold or more is an edge (or the shadow behind a protrusion,
      // which the cameras cannot see): not bridged.
      if (!(std::abs(localSum_[nextCell] / n - lastLocal_[c]) < jumpMm)) break;
      const float t =
          static_cast<float>(row - lastRow_[c]) / static_cast<float>(next - lastRow_[c]);
      rowRaw_[c] = (1.0f - t) * lastRaw_[c] + t * rawSum_[nextCell] / n;
      rowLocal_[c] = (1.0f - t) * lastLocal_[c] + t * localSum_[nextCell] / n;
      if (lastHasColour_[c] != 0 && colourCount_[nextCell] > 0) {
        const auto m = static_cast<float>(colourCount_[nextCell]);
        for (std::size_t k = 0; k < 3; ++k) {
          const float value = (1.0f - t) * lastColour_[3 * c + k] +
                              t * static_cast<float>(colourSum_[3 * nextCell + k]) / m;
          rowColour_[3 * c + k] =
              static_cast<std::uint8_t>(std::clamp(std::round(value), 0.0f, 255.0f));
        }
        rowHasColour_[c] = 1;
      }
      break;
    }
  }
  fillAcrossClock();
  double radiusMm = lastRadiusMm_;
  const bool rowHasRadius = rowRadiusCount_[slot] > 0;
  if (rowHasRadius) radiusMm = rowRadiusSum_[slot] / rowRadiusCount_[slot];
  if (bandHalfRows_ > 0) {
    const double band = rowHasRadius ? bandResidualMm(row, radiusMm) : 0.0;
    if (band != 0.0) {
      const auto bandF = static_cast<float>(band);
      for (std::size_t c = 0; c < bins; ++c) {
        if (!std::isfinite(rowLocal_[c])) continue;
        rowRaw_[c] += bandF;
        rowLocal_[c] += bandF;
      }
    }
    const auto past =
        static_cast<std::size_t>(((row % bandHalfRows_) + bandHalfRows_) % bandHalfRows_);
    pastRadius_[past] = rowHasRadius ? radiusMm : std::numeric_limits<double>::quiet_NaN();
    pastRow_[past] = row;
  }
  segmenter_.pushRow(row, rowLocal_, radiusMm);
  overview_.pushRow(row, rowRaw_, rowColour_, rowHasColour_);

  for (std::size_t c = 0; c < bins; ++c) {
    const std::size_t cell = slot * bins + c;
    if (count_[cell] > 0) {
      lastRow_[c] = row;
      lastRaw_[c] = rowRaw_[c];
      lastLocal_[c] = rowLocal_[c];
      lastHasColour_[c] = rowHasColour_[c];
      for (std::size_t k = 0; k < 3; ++k) lastColour_[3 * c + k] = rowColour_[3 * c + k];
    }
    rawSum_[cell] = 0.0f;
    localSum_[cell] = 0.0f;
    count_[cell] = 0;
    colourSum_[3 * cell] = colourSum_[3 * cell + 1] = colourSum_[3 * cell + 2] = 0;
    colourCount_[cell] = 0;
  }
  rowRadiusSum_[slot] = 0.0;
  rowRadiusCount_[slot] = 0;
}

double DeviationMap::bandResidualMm(std::int64_t row, double radiusMm) {
  // A centred window, as wide behind as ahead (trimmed at both ends of the run, so that a step
  // in diameter near an end is not mistaken for a band).
  const std::int64_t half =
      std::min({bandHalfRows_, row - firstRowWithData_, maxRowWithData_ - row});
  constexpr std::int64_t kMinRows = 8;
  if (half < kMinRows) return 0.0;
  std::size_t count = 0;
  for (std::int64_t k = 1; k <= half; ++k) {
    const auto past =
        static_cast<std::size_t>((((row - k) % bandHalfRows_) + bandHalfRows_) % bandHalfRows_);
    if (pastRow_[past] == row - k && std::isfinite(pastRadius_[past])) {
      bandScratch_[count++] = pastRadius_[past];
    }
    const std::size_t ahead = slotOf(row + k);
    if (rowRadiusCount_[ahead] > 0) {
      bandScratch_[count++] = rowRadiusSum_[ahead] / rowRadiusCount_[ahead];
    }
  }
  bandScratch_[count++] = radiusMm;
  if (count < static_cast<std::size_t>(kMinRows)) return 0.0;
  const auto middle = bandScratch_.begin() + static_cast<std::ptrdiff_t>(count / 2);
  std::nth_element(bandScratch_.begin(), middle,
                   bandScratch_.begin() + static_cast<std::ptrdiff_t>(count));
  return radiusMm - *middle;
}

void DeviationMap::fillAcrossClock() {
  const int gap = options_.clockGapFillColumns;
  if (gap == 0) return;
  const auto jumpMm = static_cast<float>(options_.defects.thresholdMm);
  const int bins = clockBins_;
  for (int c = 0; c < bins; ++c)
    rowFilled_[static_cast<std::size_t>(c)] =
        std::isfinite(rowLocal_[static_cast<std::size_t>(c)]) ? 1 : 0;
  for (int c = 0; c < bins; ++c) {
    const auto cell = static_cast<std::size_t>(c);
    if (rowFilled_[cell] != 0) continue;
    // Nearest filled cells on either side (wrapping at 0/360 deg), from the cells filled before
    // this pass only.
    int left = 0;
    int right = 0;
    for (int k = 1; k <= gap && left == 0; ++k) {
      if (rowFilled_[static_cast<std::size_t>((c - k + bins) % bins)] != 0) left = k;
    }
    for (int k = 1; k <= gap && right == 0; ++k) {
      if (rowFilled_[static_cast<std::size_t>((c + k) % bins)] != 0) right = k;
    }
    if (left == 0 || right == 0 || left + right > gap + 1) continue;
    const auto a = static_cast<std::size_t>((c - left + bins) % bins);
    const auto b = static_cast<std::size_t>((c + right) % bins);
    if (!(std::abs(rowLocal_[a] - rowLocal_[b]) < jumpMm)) continue;  // an edge: not bridged
    const float t = static_cast<float>(left) / static_cast<float>(left + right);
    rowRaw_[cell] = (1.0f - t) * rowRaw_[a] + t * rowRaw_[b];
    rowLocal_[cell] = (1.0f - t) * rowLocal_[a] + t * rowLocal_[b];
    if (rowHasColour_[a] != 0 && rowHasColour_[b] != 0) {
      for (std::size_t k = 0; k < 3; ++k) {
        const float value = (1.0f - t) * rowColour_[3 * a + k] + t * rowColour_[3 * b + k];
        rowColour_[3 * cell + k] =
            static_cast<std::uint8_t>(std::clamp(std::round(value), 0.0f, 255.0f));
      }
      rowHasColour_[cell] = 1;
    }
  }
}

void DeviationMap::finish() {
  if (finished_) return;
  if (started_) finalizeThrough(maxRowWithData_);
  segmenter_.finish();
  overview_.finish();
  defects_ = segmenter_.defects();
  // Fragments split off by a row of missing cells (occlusion) rejoin their defect.
  mergeTouchingDefects(defects_, 2.0 * options_.rowMm, 3.0 * 360.0 / clockBins_);
  std::sort(defects_.begin(), defects_.end(), [](const Defect& a, const Defect& b) {
    if (a.startMm != b.startMm) return a.startMm < b.startMm;
    return a.clockFromDeg < b.clockFromDeg;
  });
  for (std::size_t i = 0; i < defects_.size(); ++i) defects_[i].id = static_cast<int>(i + 1);
  finished_ = true;
}

DeviationMap DeviationMap::finishedCopy() const {
  DeviationMap copy(*this);
  copy.finish();
  return copy;
}

const std::vector<Defect>& DeviationMap::defects() const {
  return finished_ ? defects_ : segmenter_.defects();
}

std::size_t DeviationMap::memoryBytes() const {
  return segmenter_.memoryBytes() + overview_.memoryBytes() +
         samples_.capacity() * sizeof(SectionSample) +
         (rawSum_.capacity() + localSum_.capacity()) * sizeof(float) +
         (count_.capacity() + colourSum_.capacity() + colourCount_.capacity() +
          rowRadiusCount_.capacity()) *
             sizeof(std::uint32_t) +
         rowRadiusSum_.capacity() * sizeof(double) + lastRow_.capacity() * sizeof(std::int64_t) +
         (lastRaw_.capacity() + lastLocal_.capacity() + rowRaw_.capacity() + rowLocal_.capacity()) *
             sizeof(float) +
         lastColour_.capacity() + lastHasColour_.capacity() + rowColour_.capacity() +
         rowHasColour_.capacity() + rowFilled_.capacity() +
         (pastRadius_.capacity() + bandScratch_.capacity()) * sizeof(double) +
         pastRow_.capacity() * sizeof(std::int64_t);
}

}  // namespace pipescan::map
