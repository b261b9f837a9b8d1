#pragma once

#include <vector>

#include <cstdint>
#include <string_view>

namespace pipescan::map {

/// Which way the wall departs from its reference (FORMAT.md sign convention).
enum class DefectKind : std::uint8_t {
  Cavity,      ///< Wall further out (positive deviation): hole, pit, material loss.
  Protrusion,  ///< Wall further in (negative deviation): deposit, intrusion, offset joint.
};

/// "cavity" or "protrusion", as defects.csv writes it.
std::string_view defectKindName(DefectKind kind);

/// A connected region of the deviation field beyond the threshold (see DefectSegmenter).
/// Plain value type.
struct Defect {
  int id = 0;  ///< 1-based, in order of distance; 0 until the run's defects are sorted.
  DefectKind kind = DefectKind::Cavity;
  double startMm = 0.0;  ///< Axial start along the pipe (edge of the first row), mm.
  double endMm = 0.0;    ///< Axial end (edge of the last row), mm; endMm > startMm.
  /// Clock extent, clockwise from clockFromDeg to clockToDeg, bin edges in [0, 360]. The
  /// extent crosses 12 o'clock when clockToDeg < clockFromDeg; a defect all round the pipe has
  /// clockFromDeg = 0, clockToDeg = 360.
  double clockFromDeg = 0.0;
  double clockToDeg = 0.0;
  /// Signed local deviation of largest magnitude (mm; + cavity, - protrusion), of the field
  /// averaged over the segmenter's peak window.
  double peakMm = 0.0;
  double peakDistanceMm = 0.0;  ///< Where the peak is: along the pipe (cell centre), mm.
  double peakClockDeg = 0.0;    ///< and clock position (cell centre), deg.
  double areaMm2 = 0.0;         ///< Wall area: sum over cells of arc length x axial length.
  double widthMm = 0.0;         ///< Arc length of the clock extent at the wall, mm.
  std::int64_t cells = 0;       ///< Grid cells in the region.

  double lengthMm() const { return endMm - startMm; }  ///< Axial length, mm.
  /// Angular extent, deg, (0, 360].
  double clockExtentDeg() const {
    const double extent = clockToDeg - clockFromDeg;
    return extent > 0.0 ? extent : extent + 360.0;
  }
};

/// Merges defects of one kind whose extents overlap or nearly touch (within `gapMm` along the
/// pipe and `gapDeg` around it) into one: a stripe occluded behind a defect's own edge leaves a
/// row of missing cells that can split one defect into a large region and a small fragment
/// inside or beside it. The merged defect spans both extents, keeps the larger peak and sums
/// the areas and cells. Order is not kept (sort afterwards). Pure function.
void mergeTouchingDefects(std::vector<Defect>& defects, double gapMm, double gapDeg);

}  // namespace pipescan::map
