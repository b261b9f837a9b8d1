#include "pipescan/calibration/corner_coverage.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pipescan::calibration {

namespace {

constexpr int kCellsAcross = 16;

const char* const kRegionNames[3][3] = {
    {"top-left corner", "top edge", "top-right corner"},
    {"left edge", "centre", "right edge"},
    {"bottom-left corner", "bottom edge", "bottom-right corner"}};

}  // namespace

CornerCoverage::CornerCoverage(int widthPx, int heightPx) : widthPx_(widthPx), heightPx_(heightPx) {
  if (widthPx <= 0 || heightPx <= 0) {
    throw std::invalid_argument("CornerCoverage: image size must be positive");
  }
  columns_ = kCellsAcross;
  rows_ = std::max(
      3, static_cast<int>(std::lround(kCellsAcross * static_cast<double>(heightPx) / widthPx)));
  cells_.assign(static_cast<std::size_t>(columns_ * rows_), 0);
}

void CornerCoverage::add(const std::vector<Eigen::Vector2d>& cornersPx) {
  if (cells_.empty()) return;
  for (const Eigen::Vector2d& corner : cornersPx) {
    // Pixel centres run from 0 to size - 1; the image area from -0.5 to size - 0.5.
    const double u = (corner.x() + 0.5) / widthPx_;
    const double v = (corner.y() + 0.5) / heightPx_;
    if (!(u >= 0.0 && u < 1.0 && v >= 0.0 && v < 1.0)) continue;
    const int column = static_cast<int>(u * columns_);
    const int row = static_cast<int>(v * rows_);
    cells_[static_cast<std::size_t>(row * columns_ + column)] = 1;
  }
}

double CornerCoverage::coveredPct() const {
  if (cells_.empty()) return 0.0;
  const auto covered = std::count(cells_.begin(), cells_.end(), 1);
  return 100.0 * static_cast<double>(covered) / static_cast<double>(cells_.size());
}

std::vector<std::string> CornerCoverage::sparseRegions(double minCoveredFraction) const {
  std::vector<std::string> sparse;
  if (cells_.empty()) return sparse;
  for (int regionRow = 0; regionRow < 3; ++regionRow) {
    for (int regionColumn = 0; regionColumn < 3; ++regionColumn) {
      // Cells are assigned to the region holding their centre.
      int total = 0;
      int covered = 0;
      for (int row = 0; row < rows_; ++row) {
        if ((2 * row + 1) * 3 / (2 * rows_) != regionRow) continue;
        for (int column = 0; column < columns_; ++column) {
          if ((2 * column + 1) * 3 / (2 * columns_) != regionColumn) continue;
          ++total;
          covered += cells_[static_cast<std::size_t>(row * columns_ + column)];
        }
      }
      if (total > 0 && covered < minCoveredFraction * total) {
        sparse.emplace_back(kRegionNames[regionRow][regionColumn]);
      }
    }
  }
  return sparse;
}

std::string CornerCoverage::hint() const {
  const std::vector<std::string> sparse = sparseRegions();
  if (sparse.empty()) return {};
  std::string text = "more views needed with the board in the ";
  for (std::size_t i = 0; i < sparse.size(); ++i) {
    if (i > 0) text += ", ";
    text += sparse[i];
  }
  return text;
}

std::string CornerCoverage::map() const {
  std::string text;
  for (int row = 0; row < rows_; ++row) {
    for (int column = 0; column < columns_; ++column) text += covered(column, row) ? '#' : '.';
    text += '\n';
  }
  return text;
}

}  // namespace pipescan::calibration
