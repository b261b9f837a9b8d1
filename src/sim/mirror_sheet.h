#pragma once

// The mirror ring: the share of the laser sheet that a wet wall (or standing water) reflects
// specularly, and the fainter second curve of light it draws where it lands on the wall.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "laser_sheet.h"
#include "pipescan/geometry/rigid_transform.h"
#include "pipescan/sim/scenario_params.h"
#include "wall_ray_caster.h"

namespace pipescan::sim::detail {

/// Fresnel reflectance of unpolarised light at a smooth water surface (n = 1.333) for the
/// cosine of the angle of incidence `cosIncidence` (0.020 at normal incidence, 1 at grazing).
double waterFresnel(double cosIncidence);

/// One exposure's mirror ring. build() traces kSamples rays of the sheet from the emitter (in
/// steps of its clock) to the wall; where that is wet (reflection.wet_clock_*, a 10 degree
/// raised-cosine taper at the ends) or water (reflection.water_mirror), the ray reflects about
/// the surface normal (defect faces included) with the water's Fresnel reflectance, and lands
/// again. The landing points form the mirror curve; along it the light is a Gaussian of the
/// sheet's sigma about the reflected sheet (its normal the mirrored plane normal), of peak
/// profile(clock) x Fresnel / wall_reflectance (the wall's diffuse reflectance scales the direct
/// ring) x R dphi / ds (the reflected fan's spreading along the curve, at most kMaxFocus, where
/// the concave wall focuses it) x the landing surface's reflectance. Keeps references to the
/// caster and the laser, which must outlive it. Bound to one thread (build() fills buffers).
class MirrorSheet {
 public:
  static constexpr int kSamples = 1440;
  static constexpr double kMaxFocus = 8.0;

  MirrorSheet(const WallRayCaster& caster, const LaserSheet& laser,
              const ReflectionParams& reflection);

  /// Whether any surface mirrors the sheet.
  bool active() const { return active_; }
  /// Traces the mirror curve with the rig at `pipeFromRig`.
  void build(const geometry::RigidTransform& pipeFromRig);

  /// A point of the curve (pipe frame). Plain value type.
  struct Sample {
    bool valid = false;
    Eigen::Vector3d reflectedAtMm = Eigen::Vector3d::Zero();  ///< P1, where the sheet mirrors.
    Eigen::Vector3d landsAtMm = Eigen::Vector3d::Zero();      ///< P2, where it lands.
    Eigen::Vector3d sheetNormal = Eigen::Vector3d::Zero();    ///< Of the reflected sheet at P2.
    double fresnel = 0.0;  ///< Share of the sheet mirrored at P1 (taper included).
    double peakDn = 0.0;   ///< Peak radiance at P2 before its surface's reflectance, DN.
    double landClockTurns = 0.0;
  };
  const std::vector<Sample>& samples() const { return samples_; }

  /// First screen of a pixel: false when its hit, at signed distance `planeDistanceMm` from the
  /// laser's centre plane, is farther from it than any landing point (plus the sheet's reach).
  bool nearPlane(float planeDistanceMm) const {
    return planeDistanceMm >= nearFromMm_ && planeDistanceMm <= nearToMm_;
  }
  /// Second screen: false when the mirror curve passes nowhere near the wall point at clock
  /// `clockTurns`, axial `zMm`.
  bool mayLight(float clockTurns, float zMm) const;
  /// The mirror light (DN, before blur) at surface point `pointPipe` (reflectance `reflectance`,
  /// footprint across the sheet `footprintMm` rms, as LaserSheet::radiance).
  double radiance(const Eigen::Vector3d& pointPipe, double reflectance, double footprintMm) const;
  /// Distance (mm, measured along the reflected sheet's normal) from `pointPipe` to the mirror
  /// curve, or a large value where none passes.
  double distanceMm(const Eigen::Vector3d& pointPipe) const;

 private:
  static constexpr int kBins = 720;
  // Calls visit(segment index, u, delta) for each segment whose foot of perpendicular from
  // `pointPipe` lies within it.
  template <typename Visit>
  void forEachSegment(const Eigen::Vector3d& pointPipe, Visit visit) const;
  double wetTaper(double clockDeg) const;

  const WallRayCaster& caster_;
  const LaserSheet& laser_;
  double wallReflectance_;
  double wetFromDeg_;
  double wetSpanDeg_;
  bool wet_;
  bool waterMirror_;
  bool active_;
  float reachMm_;
  float nearFromMm_ = 1.0f;  // the landing points' plane distances, widened by the reach
  float nearToMm_ = -1.0f;   // (empty until build())
  std::vector<Sample> samples_;
  std::vector<float> binLowMm_;
  std::vector<float> binHighMm_;
  std::vector<std::uint32_t> binStart_;  // CSR lists of segment indices per clock bin
  std::vector<std::uint32_t> binSegments_;
  std::vector<std::uint32_t> binCounts_;
};

}  // namespace pipescan::sim::detail
