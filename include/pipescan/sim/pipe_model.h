#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "pipescan/sim/defect.h"

namespace pipescan::sim {

/// The simulated pipe in the pipe frame (z along the straight axis in the direction of travel,
/// x right, y down, origin on the axis at the distance origin). The undeformed wall is an
/// ellipse of semi-axes R (1 + e) and R (1 - e), e = ovality / 100, the major axis at clock
/// ovalityAxisDeg, so that ASTM F1216 ovality 100 (max - mean) / mean equals ovalityPct. The
/// height field of defects adds to it radially. Optional standing water fills the invert up to
/// a horizontal surface. Immutable after construction; all methods are thread-safe.
class PipeModel {
 public:
  /// Throws InputError when the diameter is not positive, the ovality is not in [0, 20) %, a
  /// defect has a non-positive edge / negative plateau / non-finite value, or the water depth is
  /// not in [0, diameter / 2).
  PipeModel(double nominalDiameterMm, double ovalityPct, double ovalityAxisDeg,
            std::vector<Defect> defects, double waterDepthMm = 0.0);

  double nominalDiameterMm() const { return 2.0 * nominalRadiusMm_; }
  double nominalRadiusMm() const { return nominalRadiusMm_; }
  double ovalityPct() const { return ovalityPct_; }
  double ovalityAxisDeg() const { return ovalityAxisDeg_; }
  double semiMajorMm() const { return semiMajorMm_; }  ///< Along clock ovalityAxisDeg.
  double semiMinorMm() const { return semiMinorMm_; }
  const std::vector<Defect>& defects() const { return defects_; }

  /// Radius (mm) of the undeformed oval wall at `clockDeg` (no defects).
  double referenceRadiusMm(double clockDeg) const;
  /// Signed height-field deviation (mm) at a wall position: the sum of every defect there.
  double deviationMm(double clockDeg, double axialMm) const;
  /// Exact wall radius: referenceRadiusMm + deviationMm.
  double wallRadiusMm(double clockDeg, double axialMm) const {
    return referenceRadiusMm(clockDeg) + deviationMm(clockDeg, axialMm);
  }
  /// Where defect `index` is non-zero.
  DefectExtent extent(std::size_t index) const;

  /// Mean diameter (mm) of the perpendicular cross-section at `axialMm`: the mean over clock of
  /// r(clock) + r(clock + 180), with (true) or without (false) the height field.
  double meanDiameterMm(double axialMm, bool withDefects) const;

  /// Depth of standing water above the invert, mm (0: dry).
  double waterDepthMm() const { return waterDepthMm_; }
  /// Pipe-frame y (down) of the water surface, if there is water.
  std::optional<double> waterSurfaceYMm() const;

  /// Largest inward (protrusion) and outward (cavity) deviation of any defect, mm, >= 0: bounds
  /// used to bracket ray/wall intersections.
  double maxProtrusionMm() const { return maxProtrusionMm_; }
  double maxCavityMm() const { return maxCavityMm_; }
  /// Narrowest smooth edge of any defect, mm (the scale a ray march must resolve).
  double minEdgeMm() const { return minEdgeMm_; }
  /// Pipe-frame z range outside which the height field is zero (empty range without defects).
  double defectsFromMm() const { return gridStartMm_; }
  double defectsToMm() const { return gridStartMm_ + 16.0 * gridAxialCells_; }

  /// Hot path of the renderer: the deviation at (clock in radians, axial mm) and its slopes along
  /// the wall (d/d(arc mm at nominal radius), d/d(axial mm)); `dominant` receives the index of
  /// the defect contributing most (or -1). No allocation.
  double deviationWithSlopes(double clockRad, double axialMm, double& slopeArc, double& slopeAxial,
                             int& dominant) const;
  /// True when some defect may be non-zero in the wall region axial [z0, z1] x clock [c0, c1]
  /// (radians, c0 <= c1, any real values; wraps). Conservative; no allocation. `minEdgeMm`, if
  /// given, receives the narrowest edge among those defects.
  bool mayHaveDefects(double axialFromMm, double axialToMm, double clockFromRad, double clockToRad,
                      double* minEdgeMm = nullptr) const;

 private:
  double defectValue(const Defect& defect, double clockRad, double axialMm, double& slopeArc,
                     double& slopeAxial) const;
  void buildGrid();

  double nominalRadiusMm_;
  double ovalityPct_;
  double ovalityAxisDeg_;
  double semiMajorMm_;
  double semiMinorMm_;
  double waterDepthMm_;
  std::vector<Defect> defects_;
  double maxProtrusionMm_ = 0.0;
  double maxCavityMm_ = 0.0;
  double minEdgeMm_ = 1e300;
  struct SupportBox {
    double startMm, endMm, clockCentreRad, clockHalfRad, edgeMm;
  };
  std::vector<SupportBox> boxes_;
  // Acceleration grid: axial cells of kCellMm from gridStartMm_, clock cells of 360/kClockCells
  // degrees; CSR lists of defect indices per cell.
  double gridStartMm_ = 0.0;
  int gridAxialCells_ = 0;
  std::vector<std::uint32_t> cellOffsets_;
  std::vector<std::uint32_t> cellDefects_;
};

}  // namespace pipescan::sim
