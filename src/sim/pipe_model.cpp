#include "pipescan/sim/pipe_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "pipescan/common/input_error.h"

namespace pipescan::sim {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kRadPerDeg = kPi / 180.0;
constexpr double kCellMm = 16.0;
constexpr int kClockCells = 72;  // 5 degrees each

// Angle difference wrapped into [-pi, pi).
double wrapAngle(double radians) {
  radians = std::fmod(radians + kPi, kTwoPi);
  if (radians < 0.0) radians += kTwoPi;
  return radians - kPi;
}

// Raised-cosine plateau window: 1 for |x| <= half, 0 beyond half + edge, C1 in between;
// `slope` receives dw/dx.
double window(double x, double half, double edge, double& slope) {
  const double distance = std::abs(x);
  slope = 0.0;
  if (distance <= half) return 1.0;
  const double inEdge = distance - half;
  if (inEdge >= edge) return 0.0;
  const double phase = kPi * inEdge / edge;
  slope = -0.5 * std::sin(phase) * kPi / edge * (x < 0.0 ? -1.0 : 1.0);
  return 0.5 * (1.0 + std::cos(phase));
}

std::string defectName(std::size_t index) {
  return "defect " + std::to_string(index);
}

}  // namespace

const char* shapeName(DefectShape shape) {
  switch (shape) {
    case DefectShape::Patch:
      return "patch";
    case DefectShape::Round:
      return "round";
    case DefectShape::Band:
      return "band";
  }
  return "patch";
}

DefectShape shapeFromName(const std::string& name, const std::string& where) {
  if (name == "patch") return DefectShape::Patch;
  if (name == "round") return DefectShape::Round;
  if (name == "band") return DefectShape::Band;
  throw InputError(where + ": unknown defect shape '" + name + "' (valid: patch, round, band)");
}

PipeModel::PipeModel(double nominalDiameterMm, double ovalityPct, double ovalityAxisDeg,
                     std::vector<Defect> defects, double waterDepthMm)
    : nominalRadiusMm_(0.5 * nominalDiameterMm),
      ovalityPct_(ovalityPct),
      ovalityAxisDeg_(ovalityAxisDeg),
      waterDepthMm_(waterDepthMm),
      defects_(std::move(defects)) {
  if (!(nominalDiameterMm > 0.0) || !std::isfinite(nominalDiameterMm)) {
    throw InputError("pipe nominal_diameter_mm must be > 0, got " +
                     std::to_string(nominalDiameterMm));
  }
  if (!(ovalityPct >= 0.0 && ovalityPct < 20.0)) {
    throw InputError("pipe ovality_pct must be in [0, 20), got " + std::to_string(ovalityPct));
  }
  if (!std::isfinite(ovalityAxisDeg)) throw InputError("pipe ovality_axis_deg must be finite");
  if (!(waterDepthMm >= 0.0 && waterDepthMm < nominalRadiusMm_)) {
    throw InputError("harsh water_depth_mm must be in [0, " + std::to_string(nominalRadiusMm_) +
                     "), got " + std::to_string(waterDepthMm));
  }
  semiMajorMm_ = nominalRadiusMm_ * (1.0 + ovalityPct / 100.0);
  semiMinorMm_ = nominalRadiusMm_ * (1.0 - ovalityPct / 100.0);
  for (std::size_t i = 0; i < defects_.size(); ++i) {
    const Defect& d = defects_[i];
    if (!std::isfinite(d.axialMm) || !std::isfinite(d.clockDeg) || !std::isfinite(d.peakMm) ||
        !std::isfinite(d.lengthMm) || !std::isfinite(d.widthDeg) || !std::isfinite(d.edgeMm)) {
      throw InputError(defectName(i) + ": every value must be finite");
    }
    if (!(d.edgeMm > 0.0)) {
      throw InputError(defectName(i) + ": edge_mm must be > 0, got " + std::to_string(d.edgeMm));
    }
    if (d.lengthMm < 0.0) {
      throw InputError(defectName(i) + ": length_mm must be >= 0, got " +
                       std::to_string(d.lengthMm));
    }
    if (d.shape == DefectShape::Patch && !(d.widthDeg >= 0.0 && d.widthDeg < 360.0)) {
      throw InputError(defectName(i) + ": width_deg must be in [0, 360), got " +
                       std::to_string(d.widthDeg));
    }
    if (!(std::abs(d.peakMm) < 0.5 * nominalRadiusMm_)) {
      throw InputError(defectName(i) + ": |peak_mm| must be below a quarter of the diameter, got " +
                       std::to_string(d.peakMm));
    }
    maxProtrusionMm_ = std::max(maxProtrusionMm_, -d.peakMm);
    minEdgeMm_ = std::min(minEdgeMm_, d.edgeMm);
    maxCavityMm_ = std::max(maxCavityMm_, d.peakMm);
  }
  buildGrid();
}

double PipeModel::referenceRadiusMm(double clockDeg) const {
  const double alpha = (clockDeg - ovalityAxisDeg_) * kRadPerDeg;
  const double a = semiMajorMm_;
  const double b = semiMinorMm_;
  const double c = std::cos(alpha);
  const double s = std::sin(alpha);
  return a * b / std::sqrt(b * b * c * c + a * a * s * s);
}

double PipeModel::defectValue(const Defect& d, double clockRad, double axialMm, double& slopeArc,
                              double& slopeAxial) const {
  const double axialOffset = axialMm - d.axialMm;
  const double arcOffset = nominalRadiusMm_ * wrapAngle(clockRad - d.clockDeg * kRadPerDeg);
  slopeArc = 0.0;
  slopeAxial = 0.0;
  switch (d.shape) {
    case DefectShape::Patch: {
      double slopeZ = 0.0;
      const double wz = window(axialOffset, 0.5 * d.lengthMm, d.edgeMm, slopeZ);
      if (wz == 0.0) return 0.0;
      double slopeS = 0.0;
      const double ws =
          window(arcOffset, 0.5 * d.widthDeg * kRadPerDeg * nominalRadiusMm_, d.edgeMm, slopeS);
      slopeArc = d.peakMm * wz * slopeS;
      slopeAxial = d.peakMm * slopeZ * ws;
      return d.peakMm * wz * ws;
    }
    case DefectShape::Round: {
      const double reach = 0.5 * d.lengthMm + d.edgeMm;
      if (std::abs(axialOffset) >= reach || std::abs(arcOffset) >= reach) return 0.0;
      const double rho = std::hypot(axialOffset, arcOffset);
      double slopeRho = 0.0;
      const double w = window(rho, 0.5 * d.lengthMm, d.edgeMm, slopeRho);
      if (rho > 1e-12) {
        slopeArc = d.peakMm * slopeRho * arcOffset / rho;
        slopeAxial = d.peakMm * slopeRho * axialOffset / rho;
      }
      return d.peakMm * w;
    }
    case DefectShape::Band: {
      double slopeZ = 0.0;
      const double wz = window(axialOffset, 0.5 * d.lengthMm, d.edgeMm, slopeZ);
      slopeAxial = d.peakMm * slopeZ;
      return d.peakMm * wz;
    }
  }
  return 0.0;
}

double PipeModel::deviationWithSlopes(double clockRad, double axialMm, double& slopeArc,
                                      double& slopeAxial, int& dominant) const {
  slopeArc = 0.0;
  slopeAxial = 0.0;
  dominant = -1;
  if (defects_.empty()) return 0.0;
  const double cellPosition = (axialMm - gridStartMm_) / kCellMm;
  if (!(cellPosition >= 0.0) || cellPosition >= gridAxialCells_) return 0.0;
  const int axialCell = static_cast<int>(cellPosition);
  double clockTurns = clockRad / kTwoPi;
  clockTurns -= std::floor(clockTurns);
  const int clockCell = std::min(kClockCells - 1, static_cast<int>(clockTurns * kClockCells));
  const std::size_t cell =
      static_cast<std::size_t>(axialCell) * kClockCells + static_cast<std::size_t>(clockCell);
  double sum = 0.0;
  double largest = 0.0;
  for (std::uint32_t k = cellOffsets_[cell]; k < cellOffsets_[cell + 1]; ++k) {
    const std::uint32_t index = cellDefects_[k];
    double arc = 0.0;
    double axial = 0.0;
    const double value = defectValue(defects_[index], clockRad, axialMm, arc, axial);
    sum += value;
    slopeArc += arc;
    slopeAxial += axial;
    if (std::abs(value) > largest) {
      largest = std::abs(value);
      dominant = static_cast<int>(index);
    }
  }
  return sum;
}

double PipeModel::deviationMm(double clockDeg, double axialMm) const {
  double arc = 0.0;
  double axial = 0.0;
  int dominant = -1;
  return deviationWithSlopes(clockDeg * kRadPerDeg, axialMm, arc, axial, dominant);
}

bool PipeModel::mayHaveDefects(double axialFromMm, double axialToMm, double clockFromRad,
                               double clockToRad, double* minEdgeMm) const {
  if (cellDefects_.empty()) return false;
  const int first = static_cast<int>(std::floor((axialFromMm - gridStartMm_) / kCellMm));
  const int last = static_cast<int>(std::floor((axialToMm - gridStartMm_) / kCellMm));
  if (last < 0 || first >= gridAxialCells_) return false;
  const double cellRad = kTwoPi / kClockCells;
  const long clockFirst = static_cast<long>(std::floor(clockFromRad / cellRad));
  long clockLast = static_cast<long>(std::floor(clockToRad / cellRad));
  if (clockLast - clockFirst >= kClockCells) clockLast = clockFirst + kClockCells - 1;
  const double queryCentre = 0.5 * (clockFromRad + clockToRad);
  const double queryHalf = 0.5 * (clockToRad - clockFromRad);
  bool found = false;
  if (minEdgeMm) *minEdgeMm = 1e300;
  for (int a = std::max(first, 0); a <= std::min(last, gridAxialCells_ - 1); ++a) {
    for (long c = clockFirst; c <= clockLast; ++c) {
      const long wrapped = ((c % kClockCells) + kClockCells) % kClockCells;
      const std::size_t cell =
          static_cast<std::size_t>(a) * kClockCells + static_cast<std::size_t>(wrapped);
      for (std::uint32_t k = cellOffsets_[cell]; k < cellOffsets_[cell + 1]; ++k) {
        const SupportBox& box = boxes_[cellDefects_[k]];
        if (box.endMm < axialFromMm || box.startMm > axialToMm) continue;
        if (std::abs(wrapAngle(queryCentre - box.clockCentreRad)) <= queryHalf + box.clockHalfRad) {
          if (!minEdgeMm) return true;
          found = true;
          *minEdgeMm = std::min(*minEdgeMm, box.edgeMm);
        }
      }
    }
  }
  return found;
}

DefectExtent PipeModel::extent(std::size_t index) const {
  const Defect& d = defects_.at(index);
  DefectExtent result;
  const double axialHalf =
      (d.shape == DefectShape::Round ? 0.5 * d.lengthMm : 0.5 * d.lengthMm) + d.edgeMm;
  result.startMm = d.axialMm - axialHalf;
  result.endMm = d.axialMm + axialHalf;
  if (d.shape == DefectShape::Band) {
    result.clockFromDeg = 0.0;
    result.clockToDeg = 360.0;
    return result;
  }
  double halfDeg = 0.0;
  if (d.shape == DefectShape::Patch) {
    halfDeg = 0.5 * d.widthDeg + d.edgeMm / nominalRadiusMm_ / kRadPerDeg;
  } else {
    halfDeg = (0.5 * d.lengthMm + d.edgeMm) / nominalRadiusMm_ / kRadPerDeg;
  }
  halfDeg = std::min(halfDeg, 180.0);
  auto wrap360 = [](double degrees) {
    degrees = std::fmod(degrees, 360.0);
    return degrees < 0.0 ? degrees + 360.0 : degrees;
  };
  result.clockFromDeg = wrap360(d.clockDeg - halfDeg);
  result.clockToDeg = wrap360(d.clockDeg + halfDeg);
  return result;
}

double PipeModel::meanDiameterMm(double axialMm, bool withDefects) const {
  constexpr int kSamples = 720;
  double sum = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const double clockDeg = 360.0 * i / kSamples;
    sum += withDefects ? wallRadiusMm(clockDeg, axialMm) : referenceRadiusMm(clockDeg);
  }
  return 2.0 * sum / kSamples;
}

std::optional<double> PipeModel::waterSurfaceYMm() const {
  if (!(waterDepthMm_ > 0.0)) return std::nullopt;
  // Lowest point of the rotated ellipse: its extent along y.
  const double phi = ovalityAxisDeg_ * kRadPerDeg;
  // The major axis points along (sin phi, -cos phi); its y component is -cos phi.
  const double c = std::cos(phi);
  const double s = std::sin(phi);
  const double invertY =
      std::sqrt(semiMajorMm_ * semiMajorMm_ * c * c + semiMinorMm_ * semiMinorMm_ * s * s);
  return invertY - waterDepthMm_;
}

void PipeModel::buildGrid() {
  if (defects_.empty()) {
    cellOffsets_.assign(1, 0);
    return;
  }
  double zMin = 1e300;
  double zMax = -1e300;
  for (std::size_t i = 0; i < defects_.size(); ++i) {
    const DefectExtent e = extent(i);
    SupportBox box;
    box.startMm = e.startMm;
    box.endMm = e.endMm;
    double span = e.clockToDeg - e.clockFromDeg;
    if (span < 0.0) span += 360.0;
    if (defects_[i].shape == DefectShape::Band) span = 360.0;
    box.clockCentreRad = (e.clockFromDeg + 0.5 * span) * kRadPerDeg;
    box.clockHalfRad = 0.5 * span * kRadPerDeg;
    box.edgeMm = defects_[i].edgeMm;
    boxes_.push_back(box);
    zMin = std::min(zMin, e.startMm);
    zMax = std::max(zMax, e.endMm);
  }
  gridStartMm_ = std::floor(zMin / kCellMm) * kCellMm - kCellMm;
  gridAxialCells_ = static_cast<int>(std::ceil((zMax - gridStartMm_) / kCellMm)) + 1;
  const std::size_t cells = static_cast<std::size_t>(gridAxialCells_) * kClockCells;
  std::vector<std::vector<std::uint32_t>> lists(cells);
  const double cellDeg = 360.0 / kClockCells;
  for (std::size_t i = 0; i < defects_.size(); ++i) {
    const DefectExtent e = extent(i);
    const int a0 = static_cast<int>(std::floor((e.startMm - gridStartMm_) / kCellMm));
    const int a1 = static_cast<int>(std::floor((e.endMm - gridStartMm_) / kCellMm));
    double span = e.clockToDeg - e.clockFromDeg;
    if (span < 0.0) span += 360.0;
    if (defects_[i].shape == DefectShape::Band) span = 360.0;
    const int c0 = static_cast<int>(std::floor(e.clockFromDeg / cellDeg));
    const int c1 = std::min(c0 + kClockCells - 1,
                            static_cast<int>(std::floor((e.clockFromDeg + span) / cellDeg)));
    for (int a = std::max(a0, 0); a <= std::min(a1, gridAxialCells_ - 1); ++a) {
      for (int c = c0; c <= c1; ++c) {
        const int wrapped = ((c % kClockCells) + kClockCells) % kClockCells;
        lists[static_cast<std::size_t>(a) * kClockCells + static_cast<std::size_t>(wrapped)]
            .push_back(static_cast<std::uint32_t>(i));
      }
    }
  }
  cellOffsets_.assign(cells + 1, 0);
  for (std::size_t c = 0; c < cells; ++c) {
    cellOffsets_[c + 1] = cellOffsets_[c] + static_cast<std::uint32_t>(lists[c].size());
  }
  cellDefects_.reserve(cellOffsets_.back());
  for (const auto& list : lists) cellDefects_.insert(cellDefects_.end(), list.begin(), list.end());
}

}  // namespace pipescan::sim
