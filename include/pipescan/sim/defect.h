#pragma once

#include <string>

namespace pipescan::sim {

/// Footprint of a wall defect on the unrolled wall (clock across, axial along).
enum class DefectShape {
  Patch,  ///< Rectangular: plateau lengthMm (axial) x widthDeg (clock), smooth edges.
  Round,  ///< Circular on the unrolled wall: plateau diameter lengthMm, smooth edge (holes, pits).
  Band,   ///< The whole circumference: plateau lengthMm (axial), smooth edges (joints, grooves).
};

/// One feature of the wall's height field. The deviation is `peakMm` on the plateau and falls to
/// zero over `edgeMm` with a raised-cosine (C1) edge; distances on the wall are arc lengths at
/// the pipe's nominal radius. Deviation sign as FORMAT.md: + wall further out (cavity),
/// - further in (protrusion). Plain value type.
struct Defect {
  DefectShape shape = DefectShape::Patch;
  double axialMm = 0.0;   ///< Centre, pipe-frame z (mm).
  double clockDeg = 0.0;  ///< Centre clock position in the pipe frame (Patch, Round), degrees.
  double lengthMm = 0.0;  ///< Plateau axial length (Patch, Band) or diameter (Round), mm, >= 0.
  double widthDeg = 0.0;  ///< Plateau clock extent (Patch only), degrees, in [0, 360).
  double edgeMm = 2.0;    ///< Width of the smooth edge around the plateau, mm, > 0.
  double peakMm = 0.0;    ///< Signed deviation on the plateau, mm.

  /// "cavity" (peakMm > 0) or "protrusion", as defects.csv names kinds.
  const char* kindName() const { return peakMm > 0.0 ? "cavity" : "protrusion"; }
};

/// Name of a shape as scenario files spell it: "patch", "round", "band".
const char* shapeName(DefectShape shape);

/// The shape named `name`; throws InputError naming `where` and the valid names otherwise.
DefectShape shapeFromName(const std::string& name, const std::string& where);

/// Where a defect's deviation is non-zero: axial range in the pipe frame and clock range
/// (clockwise from clockFromDeg to clockToDeg, which may wrap through 0; full circle for bands).
struct DefectExtent {
  double startMm = 0.0;  ///< Pipe-frame z where the deviation starts, mm.
  double endMm = 0.0;
  double clockFromDeg = 0.0;  ///< In [0, 360).
  double clockToDeg = 0.0;    ///< In [0, 360]; equal to clockFromDeg + 360 for bands.
};

}  // namespace pipescan::sim
