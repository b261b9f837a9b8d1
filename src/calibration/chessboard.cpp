#include "pipescan/calibration/chessboard.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "pipescan/common/input_error.h"

namespace pipescan::calibration {

std::vector<Eigen::Vector3d> Chessboard::cornersMm() const {
  std::vector<Eigen::Vector3d> corners;
  corners.reserve(static_cast<std::size_t>(cornerCount()));
  for (int index = 0; index < cornerCount(); ++index) corners.push_back(cornerMm(index));
  return corners;
}

Chessboard Chessboard::parse(const std::string& size, double squareMm) {
  const auto separator = size.find_first_of("xX");
  Chessboard board;
  board.squareMm = squareMm;
  bool parsed = false;
  if (separator != std::string::npos && separator > 0 && separator + 1 < size.size()) {
    const std::string columnsText = size.substr(0, separator);
    const std::string rowsText = size.substr(separator + 1);
    char* columnsEnd = nullptr;
    char* rowsEnd = nullptr;
    errno = 0;
    const long columns = std::strtol(columnsText.c_str(), &columnsEnd, 10);
    const long rows = std::strtol(rowsText.c_str(), &rowsEnd, 10);
    parsed = errno == 0 && *columnsEnd == '\0' && *rowsEnd == '\0' && columns > 0 &&
             columns < 1000 && rows > 0 && rows < 1000;
    if (parsed) {
      board.columns = static_cast<int>(columns);
      board.rows = static_cast<int>(rows);
    }
  }
  if (!parsed) {
    throw InputError(
        "--board must be COLSxROWS, the board's inner corners (e.g. 9x6 for a board "
        "of 10 x 7 squares), got '" +
        size + "'");
  }
  board.validate();
  return board;
}

void Chessboard::validate() const {
  const std::string found = std::to_string(columns) + "x" + std::to_string(rows);
  if (columns < 3 || rows < 3) {
    throw InputError("--board " + found +
                     ": a board needs at least 3 inner corners on each axis (COLSxROWS counts "
                     "inner corners, i.e. squares minus one)");
  }
  if ((columns + rows) % 2 == 0) {
    throw InputError(
        "--board " + found +
        ": columns + rows must be odd (e.g. 9x6) so that the corner order can be told from the "
        "square colours; a board symmetric under a half turn gives each camera its own corner "
        "numbering. Check that COLSxROWS counts inner corners (squares minus one)");
  }
  if (!(squareMm > 0.0) || !std::isfinite(squareMm)) {
    throw InputError("--square must be the side of one square in mm (a positive number), got " +
                     std::to_string(squareMm));
  }
}

std::string Chessboard::describe() const {
  char text[96];
  std::snprintf(text, sizeof text, "%dx%d inner corners, %.3g mm squares", columns, rows, squareMm);
  return text;
}

}  // namespace pipescan::calibration
