#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace pipescan::map {

/// One cell of the overview: the deviation of largest magnitude and the mean colour of the
/// grid cells it covers. Plain value type, 6 bytes.
struct OverviewCell {
  static constexpr std::int16_t kNoData = INT16_MIN;
  std::int16_t deviationCentiMm = kNoData;  ///< 0.01 mm units, saturated at +-327 mm.
  std::uint8_t blue = 0;
  std::uint8_t green = 0;
  std::uint8_t red = 0;
  std::uint8_t hasColour = 0;  ///< 1: blue/green/red hold a colour.
};

/// A bounded picture of the whole run for heatmap.png and texture.png: the deviation grid's rows
/// in order, merged in pairs (halving the axial resolution) whenever maxRows is reached, so that
/// memory stays at maxRows x clockBins cells however long the run. The deviation of a merged
/// cell is the one of largest magnitude (a small defect stays visible); its colour is the mean.
/// Copyable. Bound to one thread.
class MapOverview {
 public:
  /// `clockBins` columns; grid rows of `rowMm`; at most `maxRows` rows (even, >= 2).
  MapOverview(int clockBins, double rowMm, int maxRows);

  /// Adds grid row `row` (consecutive after the first; rows before the first with data are
  /// skipped). `deviationMm`: NaN where no data. `bgr`: 3 bytes per column; `hasColour` per
  /// column. No allocation.
  void pushRow(std::int64_t row, std::span<const float> deviationMm,
               std::span<const std::uint8_t> bgr, std::span<const std::uint8_t> hasColour);
  /// Commits the partly filled last row and drops trailing rows without data.
  void finish();

  int rows() const { return rows_; }            ///< Rows holding data so far (after finish(): all).
  int clockBins() const { return clockBins_; }  ///< Columns over 360 deg.
  /// Axial length of one overview row, mm (grid row length x 2^merges).
  double rowLengthMm() const { return rowMm_ * static_cast<double>(rowsPerCell_); }
  /// Axial position of the top edge of overview row 0, mm.
  double startMm() const { return static_cast<double>(firstRow_) * rowMm_; }
  /// The cell at (row, column); row < rows(), column < clockBins().
  const OverviewCell& cell(int row, int column) const {
    return cells_[static_cast<std::size_t>(row) * static_cast<std::size_t>(clockBins_) +
                  static_cast<std::size_t>(column)];
  }
  /// Deviation of a cell in mm, or nullopt when it has no data.
  std::optional<float> deviationMm(int row, int column) const;
  /// Heap bytes held.
  std::size_t memoryBytes() const;

 private:
  void commitPending();
  void mergePairs();

  int clockBins_;
  double rowMm_;
  int maxRows_;
  std::int64_t rowsPerCell_ = 1;
  std::int64_t firstRow_ = 0;
  bool started_ = false;
  std::int64_t lastDataRow_ = -1;  // overview row index of the last row holding data
  int rows_ = 0;                   // committed overview rows
  std::vector<OverviewCell> cells_;
  // The overview row being filled: extreme deviation, colour sums and counts per column.
  std::int64_t pendingRow_ = 0;
  bool pendingHasData_ = false;
  std::vector<float> pendingDeviation_;
  std::vector<std::uint32_t> pendingColour_;
  std::vector<std::uint32_t> pendingColourCount_;
};

}  // namespace pipescan::map
