#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace pipescan::calibration {

/// Which parts of an image the used views' corners reach. The lens model is fitted only where
/// there are corners; distortion grows fastest towards the edges and corners of the image, so
/// a calibration from central views extrapolates there. The image is divided into square-ish
/// cells, 16 across; a cell is covered when a corner lies in it. Value type; thread-compatible.
class CornerCoverage {
 public:
  CornerCoverage() = default;
  /// An empty coverage of a `widthPx` x `heightPx` image (both > 0).
  CornerCoverage(int widthPx, int heightPx);

  /// Marks the cells the given raw corner positions fall in (points outside are ignored).
  void add(const std::vector<Eigen::Vector2d>& cornersPx);

  int columns() const { return columns_; }
  int rows() const { return rows_; }
  /// True when cell (column, row) holds at least one corner.
  bool covered(int column, int row) const {
    return cells_[static_cast<std::size_t>(row * columns_ + column)] != 0;
  }
  /// Share of the cells covered, %.
  double coveredPct() const;

  /// The parts of the image (a 3 x 3 split: "top-left corner", "top edge", ..., "centre")
  /// in which fewer than `minCoveredFraction` of the cells are covered, in reading order.
  std::vector<std::string> sparseRegions(double minCoveredFraction = 0.5) const;

  /// "more views needed with the board in the top-left corner, bottom edge" or "" when no
  /// region is sparse.
  std::string hint() const;

  /// The cell grid as text, one line per cell row: '#' covered, '.' not.
  std::string map() const;

 private:
  int widthPx_ = 0;
  int heightPx_ = 0;
  int columns_ = 0;
  int rows_ = 0;
  std::vector<unsigned char> cells_;
};

}  // namespace pipescan::calibration
