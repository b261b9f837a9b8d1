#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "pipescan/map/defect.h"

namespace pipescan::map {

/// How the deviation field is segmented into defects. Plain value type; validated by
/// DefectSegmenter's constructor.
struct DefectOptions {
  /// A region is a defect only if some cell's |local deviation| reaches this (mm, > 0).
  double thresholdMm = 1.0;
  /// Hysteresis: the region is the connected set of cells of the same sign with
  /// |local deviation| >= this (mm, 0 < extent <= threshold); it sets the reported extents.
  double extentThresholdMm = 0.5;
  /// Regions with less wall area (mm^2) are dropped: a spike cluster on one ring is not a defect.
  /// So are regions whose peak (averaged, below) does not reach extentThresholdMm on their own
  /// side (a few cells of one sign inside a neighbourhood of the other).
  double minAreaMm2 = 5.0;
  /// A region that never reaches thresholdMm is still a defect when its wall area reaches this
  /// (mm^2) and its averaged peak reaches extentThresholdMm: a broad, shallow material loss or
  /// deposit (e.g. 1 mm deep over 20 x 20 mm). Hundreds of connected cells past the extent
  /// threshold are far beyond what point noise makes (the ring filter has removed the smooth
  /// shapes a fit leaves). 0: off.
  double broadAreaMm2 = 400.0;
  /// The peak is the extreme of the field averaged over a window about peakWindowMm square on
  /// the wall (an odd number of rows and columns, at most 5 x 5 cells; 0: single cells). The
  /// extreme of single noisy cells over a large flat defect would be biased outwards by about
  /// 3 sigma of the cell noise; a feature narrower than the window reads shallower.
  double peakWindowMm = 3.0;
  /// At most this many defects are kept (the rest are counted): bounds memory on a wrecked pipe.
  int maxDefects = 100000;
};

/// Streaming connected-component segmentation of the deviation field over (clock x distance),
/// one grid row at a time, so that memory stays bounded on a run of any length: it keeps only
/// the last few rows and the regions that touch them. Regions are 8-connected, wrap around at
/// 0/360 deg, and split by sign (cavity / protrusion). A region is emitted once no cell of the
/// newest row belongs to it. Copyable (a snapshot is a copy that is then finished).
/// Bound to one thread.
class DefectSegmenter {
 public:
  /// `clockBins` columns of `360 / clockBins` deg, rows of `rowMm` along the pipe. Throws
  /// InputError naming the option when `options` is out of range.
  DefectSegmenter(int clockBins, double rowMm, const DefectOptions& options);

  /// Adds grid row `row` (its axial range is [row, row + 1) * rowMm): the local deviation of
  /// every column, NaN where there is no data, and the wall radius there (mm). Rows should come
  /// in consecutive order; a jump finishes every open region first. No allocation.
  void pushRow(std::int64_t row, std::span<const float> localMm, double wallRadiusMm);

  /// Ends the field: emits every open region. Later rows start a new field.
  void finish();

  /// Defects emitted so far, in order of emission (not sorted; ids 0).
  const std::vector<Defect>& defects() const { return defects_; }
  /// Defects dropped because maxDefects was reached.
  std::int64_t defectsDropped() const { return defectsDropped_; }
  /// Cells left unlabelled because the region pool ran out (cannot happen with the pool size
  /// used; counted so that it would show).
  std::int64_t cellsUnlabelled() const { return cellsUnlabelled_; }
  /// Heap bytes held (excluding the emitted defects).
  std::size_t memoryBytes() const;

  const DefectOptions& options() const { return options_; }  ///< As constructed.

 private:
  struct Region {
    std::int32_t parent = 0;
    std::int8_t sign = 0;
    bool seeded = false;
    std::int64_t firstRow = 0;
    std::int64_t lastRow = 0;
    std::int64_t cells = 0;
    std::int64_t stampRow = 0;
    double areaMm2 = 0.0;
    double radiusSumMm = 0.0;
    float peakMm = 0.0f;
    std::int64_t peakRow = 0;
    std::int32_t peakColumn = 0;
  };

  void labelRow(std::int64_t row, std::span<const float> local, std::span<const float> smoothed,
                double wallRadiusMm);
  void smoothRow(int bufferRow, std::span<float> out) const;
  std::int32_t allocate(std::int8_t sign, std::int64_t row);
  std::int32_t find(std::int32_t index);
  std::int32_t unite(std::int32_t a, std::int32_t b);
  void addCell(std::int32_t root, std::int64_t row, std::int32_t column, float value,
               float smoothed, double wallRadiusMm);
  void emit(std::int32_t root);
  void release(std::int32_t index);

  int clockBins_;
  double rowMm_;
  DefectOptions options_;
  int lag_;  // rows of look-ahead needed by the peak window (its half height)

  // The last (2 lag + 1) rows pushed, circular, for the peak window.
  std::vector<float> rows_;
  std::vector<double> rowRadius_;
  std::vector<std::int64_t> rowIndex_;
  std::int64_t rowsBuffered_ = 0;
  std::int64_t nextRow_ = 0;
  bool started_ = false;

  std::vector<std::int32_t> previousLabels_;
  std::vector<std::int32_t> currentLabels_;
  std::vector<float> smoothed_;
  std::vector<Region> regions_;
  std::vector<std::uint64_t> occupancy_;  // clock bins touched, wordsPerRegion_ per region
  std::size_t wordsPerRegion_ = 0;
  std::vector<std::int32_t> freeList_;
  std::vector<std::int32_t> live_;
  std::vector<std::int32_t> liveNext_;
  std::int64_t lastLabelledRow_ = 0;

  std::vector<Defect> defects_;
  std::int64_t defectsDropped_ = 0;
  std::int64_t cellsUnlabelled_ = 0;
};

}  // namespace pipescan::map
