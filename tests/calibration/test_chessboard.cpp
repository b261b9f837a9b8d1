#include <string>

#include <catch2/catch.hpp>

#include "pipescan/calibration/chessboard.h"
#include "pipescan/common/input_error.h"

using pipescan::InputError;
using pipescan::calibration::Chessboard;

TEST_CASE("the board size COLSxROWS and the square size give the board's corners in mm",
          "[calibration][board]") {
  const Chessboard board = Chessboard::parse("9x6", 30.0);
  CHECK(board.columns == 9);
  CHECK(board.rows == 6);
  CHECK(board.cornerCount() == 54);
  // Row-major from the first corner, x along a row.
  CHECK(board.cornerMm(0) == Eigen::Vector3d(0.0, 0.0, 0.0));
  CHECK(board.cornerMm(8) == Eigen::Vector3d(240.0, 0.0, 0.0));
  CHECK(board.cornerMm(9) == Eigen::Vector3d(0.0, 30.0, 0.0));
  CHECK(board.cornersMm().back() == Eigen::Vector3d(240.0, 150.0, 0.0));
  CHECK(Chessboard::parse("7X4", 25.0).columns == 7);
  CHECK(board.describe() == "9x6 inner corners, 30 mm squares");
}

TEST_CASE("a bad board size or square size is refused naming the value and what is valid",
          "[calibration][board]") {
  const auto messageOf = [](const std::string& size, double squareMm) {
    try {
      Chessboard::parse(size, squareMm);
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  for (const char* malformed : {"9", "9x", "x6", "9*6", "nine x six", "9x6x2", "-9x6"}) {
    const std::string message = messageOf(malformed, 30.0);
    INFO(malformed << ": " << message);
    CHECK(message.find("--board") != std::string::npos);
    CHECK(message.find(malformed) != std::string::npos);
  }
  CHECK(messageOf("2x5", 30.0).find("at least 3") != std::string::npos);
  // Symmetric under a half turn: the corner order could not be told from the colours.
  CHECK(messageOf("8x6", 30.0).find("odd") != std::string::npos);
  CHECK(messageOf("7x7", 30.0).find("odd") != std::string::npos);
  CHECK(messageOf("9x6", 0.0).find("--square") != std::string::npos);
  CHECK(messageOf("9x6", -25.0).find("--square") != std::string::npos);
}
