#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "pipescan/calibration/corner_coverage.h"

using pipescan::calibration::CornerCoverage;

namespace {

// Corners on a regular grid over [x0, x1] x [y0, y1], 20 px apart.
std::vector<Eigen::Vector2d> patch(double x0, double y0, double x1, double y1) {
  std::vector<Eigen::Vector2d> corners;
  for (double y = y0; y <= y1; y += 20.0) {
    for (double x = x0; x <= x1; x += 20.0) corners.emplace_back(x, y);
  }
  return corners;
}

}  // namespace

TEST_CASE("coverage says where in the image more views are needed", "[calibration][coverage]") {
  CornerCoverage coverage(1280, 720);
  CHECK(coverage.coveredPct() == 0.0);
  // Boards held only in the middle third of the image.
  coverage.add(patch(430.0, 245.0, 850.0, 475.0));
  CHECK(coverage.coveredPct() == Approx(100.0 * 6 * 3 / (16 * 9)).margin(5.0));
  const std::vector<std::string> sparse = coverage.sparseRegions();
  CHECK(sparse.size() == 8);
  CHECK(std::find(sparse.begin(), sparse.end(), "centre") == sparse.end());
  CHECK(coverage.hint().find("top-left corner") != std::string::npos);
  CHECK(coverage.hint().find("bottom edge") != std::string::npos);
  // Then into the top-left corner: that hint goes away, the others stay.
  coverage.add(patch(0.0, 0.0, 430.0, 245.0));
  CHECK(coverage.hint().find("top-left corner") == std::string::npos);
  CHECK(coverage.hint().find("bottom-right corner") != std::string::npos);
  // The whole image: nothing left to ask for.
  coverage.add(patch(0.0, 0.0, 1279.0, 719.0));
  CHECK(coverage.coveredPct() == Approx(100.0));
  CHECK(coverage.hint().empty());
  // Points outside the image are ignored rather than wrapped into a cell.
  CornerCoverage outside(1280, 720);
  outside.add({{-5.0, 10.0}, {1300.0, 10.0}, {10.0, 800.0}});
  CHECK(outside.coveredPct() == 0.0);
  CHECK(outside.map().substr(0, 17) == "................\n");
}
