#pragma once

// The laser ring projector as the IR cameras see it: the radiance its sheet (and a specular
// ghost of it) reflects at a surface point.

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "pipescan/geometry/plane.h"
#include "pipescan/geometry/rigid_transform.h"
#include "pipescan/sim/scenario_params.h"
#include "wall_hit.h"
#include "wall_texture.h"

namespace pipescan::sim::detail {

/// The sheet is a Gaussian of sigma imaging.laserSigmaMm about its centre plane; its peak
/// radiance varies smoothly around the ring between laserPeakMinDn and laserPeakMaxDn (a few hot
/// spots drawn from the seed), falls off as R / (distance from the emitter), and is scaled by the
/// cosine between the sheet and the surface normal and by the wall's low-frequency IR
/// reflectance (`texture`; water has a fixed albedo). The harsh ghost is the sheet moved
/// harsh.ghostOffsetMm along its normal over a clock arc about the emitter, at
/// harsh.ghostRelativeIntensity. Keeps a reference to `texture`, which must outlive it.
/// Immutable after construction; thread-safe.
class LaserSheet {
 public:
  /// `sectors` (ring_sectors.h) multiply the smooth peak profile, with edges of `sectorEdgeDeg`;
  /// the water surface reflects `waterLaserAlbedo` of the sheet back diffusely.
  LaserSheet(const LaserParams& laser, const ImagingParams& imaging, const HarshParams& harsh,
             std::uint64_t seed, double nominalRadiusMm, const WallTexture& texture,
             const std::vector<RingSector>& sectors = {}, double sectorEdgeDeg = 5.0,
             double waterLaserAlbedo = 0.6, double debrisAlbedo = 0.7);

  /// The sheet's true centre plane, rig frame.
  const geometry::Plane& plane() const { return plane_; }

  /// False when a hit at signed distance `planeDistanceMm` from the centre plane is too far from
  /// the sheet and its ghost to receive any laser light (a cheap screen before radiance()).
  bool mayLight(float planeDistanceMm) const {
    return std::abs(planeDistanceMm) < reachMm_ ||
           (ghost_ && std::abs(planeDistanceMm - ghostOffsetMmF_) < reachMm_);
  }

  /// Laser radiance (DN, before blur) reflected at `hit` (pipe frame, the rig at
  /// rigFromPipe^-1), from the true sheet and the ghost. `footprintMm` is the pixel's footprint
  /// across the sheet (rms, mm; 0 for a point sample): the box integral over the pixel of a
  /// plane distance varying linearly is the Gaussian widened by the footprint's variance, with
  /// the same integral (exact centroid).
  double radiance(const Hit& hit, const geometry::RigidTransform& rigFromPipe,
                  double footprintMm) const;

  /// The sheet's peak radiance (DN, before blur) at `hit` on its centre plane: the profile
  /// around the ring times R / distance, the cosine and the reflectance there.
  double peakRadiance(const Hit& hit, const geometry::RigidTransform& rigFromPipe) const;

  /// The projector's peak radiance profile at rig clock `clockDeg` about the emitter (smooth
  /// harmonics times the sectors), DN.
  double profileDn(double clockDeg) const;

  /// Clock (turns in [0, 1)) about the emitter of a rig-frame point, and its in-plane distance
  /// from the emitter (mm).
  double emitterClockTurns(const Eigen::Vector3d& pointInRig, double* inPlaneMm = nullptr) const;

  /// The in-plane clock basis about the emitter (rig frame): a ray at clock c points along
  /// sin(c) x + cos(c) up.
  const Eigen::Vector3d& emitterClockBasisX() const { return emitterAxisX_; }
  const Eigen::Vector3d& emitterClockBasisUp() const { return emitterAxisUp_; }
  /// The emitter in the rig frame.
  const Eigen::Vector3d& emitterInRigMm() const { return emitterInRigMm_; }
  double sigmaMm() const { return sigmaMm_; }
  double nominalRadiusMm() const { return nominalRadiusMm_; }
  /// The water surface's laser reflectance.
  double waterLaserAlbedo() const { return waterLaserAlbedo_; }
  /// Debris' laser reflectance (relative to the wall's).
  double debrisAlbedo() const { return debrisAlbedo_; }
  /// The laser reflectance of a surface at `hit` (wall texture, water, debris).
  double reflectanceAt(const Hit& hit) const;

 private:
  // Peak radiance at clock `clockTurns` about the emitter, interpolated in the table.
  double peakAt(double clockTurns) const;
  // The ghost's weight at `clockDeg` about the emitter: 1 inside its arc, raised-cosine tapers
  // of 10 degrees at both ends; nullopt outside the arc.
  std::optional<double> ghostTaper(double clockDeg) const;

  geometry::Plane plane_;
  Eigen::Vector3d emitterInRigMm_;
  double sigmaMm_;
  double ghostRelativeIntensity_;
  double ghostClockFromDeg_;
  double ghostClockToDeg_;
  double ghostOffsetMm_;
  bool ghost_;
  float reachMm_;  // beyond 4.5 sigma (+ a pixel footprint) the sheet adds nothing
  float ghostOffsetMmF_;
  double nominalRadiusMm_;
  const WallTexture& texture_;
  double waterLaserAlbedo_;
  double debrisAlbedo_;
  std::vector<float> peakTable_;  // peak radiance by rig clock about the emitter
  Eigen::Vector3d emitterAxisX_;  // in-plane clock basis
  Eigen::Vector3d emitterAxisUp_;
};

}  // namespace pipescan::sim::detail
