#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace pipescan::calibration {

/// A printed chessboard calibration target, counted by its inner corners (where four squares
/// meet), as OpenCV counts it: a board of 10 x 7 squares has 9 x 6 inner corners.
///
/// Board frame: origin at the first inner corner, x along a row of corners (`columns` of them),
/// y along a column (`rows` of them), z = 0 on the printed face, z pointing away from a camera
/// that sees the face. Corner (c, r) lies at (c, r, 0) * squareMm and has index r * columns + c.
/// The square whose top-left corner is corner (0, 0) is dark; the pattern has one more square
/// than corners on each axis and is surrounded by a white margin (see BoardAppearance).
///
/// columns + rows must be odd (e.g. 9 x 6): then the pattern is not symmetric under a half turn
/// and the corner order is recovered from the square colours, so every camera numbers the
/// corners alike even when the board is held upside down. Plain value type.
struct Chessboard {
  int columns = 0;        ///< Inner corners along the board's x axis (>= 3).
  int rows = 0;           ///< Inner corners along the board's y axis (>= 3).
  double squareMm = 0.0;  ///< Side of one square, mm (> 0).

  /// Number of inner corners, columns * rows.
  int cornerCount() const { return columns * rows; }

  /// Position of corner `index` (row-major, see above) in the board frame, mm.
  Eigen::Vector3d cornerMm(int index) const {
    return {(index % columns) * squareMm, (index / columns) * squareMm, 0.0};
  }

  /// All corners in index order, board frame, mm.
  std::vector<Eigen::Vector3d> cornersMm() const;

  /// Parses the command line's `--board COLSxROWS` and `--square MM`. Throws InputError naming
  /// the option, the value found and what is valid (both counts >= 3, columns + rows odd, square
  /// size a positive number of millimetres).
  static Chessboard parse(const std::string& size, double squareMm);

  /// Throws InputError unless the counts and the square size are valid (see parse()).
  void validate() const;

  /// "9x6 inner corners, 30 mm squares".
  std::string describe() const;
};

}  // namespace pipescan::calibration
