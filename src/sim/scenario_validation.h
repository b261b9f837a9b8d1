#pragma once

// Checks that a scenario can be rendered, at the Simulator's boundary: each throws InputError
// naming the parameter and what would be valid. The keys' own ranges are checked where they are
// read (scenario_file.cpp); these are the checks that need several parameters or the geometry.

#include <vector>

#include <Eigen/Core>

#include "pipescan/sim/pipe_model.h"
#include "pipescan/sim/scenario_params.h"

namespace pipescan::sim::detail {

class CrawlerClock;

/// The valid range of a scenario key (inclusive), shared by the file reader (which names the
/// file) and validateScenario (parameters set in code).
struct KeyRange {
  const char* key;
  double min;
  double max;
};

// Ranges of the keys beyond version 1 of the scenario format, from the physics they describe.
inline constexpr KeyRange kSideSlipDeg{"motion.side_slip_deg", -5.0, 5.0};
inline constexpr KeyRange kSideSlipPeriodMm{"motion.side_slip_period_mm", 10.0, 1e6};
inline constexpr KeyRange kOverRead{"motion.slip_stretches[].over_read", 0.0, 1.0};
inline constexpr KeyRange kStopDurationS{"motion.stops[].duration_s", 0.0, 3600.0};
inline constexpr KeyRange kReversalBackMm{"motion.reversals[].back_mm", 0.0, 1e5};
inline constexpr KeyRange kVibrationMm{"motion.vibration_mm", 0.0, 2.0};
inline constexpr KeyRange kVibrationDeg{"motion.vibration_deg", 0.0, 1.0};
inline constexpr KeyRange kVibrationHz{"motion.vibration_hz", 1.0, 500.0};
inline constexpr KeyRange kSectorGain{"ring.sectors[].gain", 0.05, 20.0};
inline constexpr KeyRange kSectorCount{"ring.sector_count", 0.0, 36.0};
inline constexpr KeyRange kSectorGainMin{"ring.sector_gain_min", 0.05, 20.0};
inline constexpr KeyRange kSectorGainMax{"ring.sector_gain_max", 0.05, 20.0};
inline constexpr KeyRange kSectorWidthMinDeg{"ring.sector_width_min_deg", 1.0, 180.0};
inline constexpr KeyRange kSectorWidthMaxDeg{"ring.sector_width_max_deg", 1.0, 180.0};
inline constexpr KeyRange kSectorEdgeDeg{"ring.sector_edge_deg", 0.5, 45.0};
inline constexpr KeyRange kFullWellDn{"bloom.full_well_dn", 100.0, 5000.0};
inline constexpr KeyRange kSpillFraction{"bloom.spill_fraction", 0.0, 1.0};
inline constexpr KeyRange kMaxSpreadPx{"bloom.max_spread_px", 1.0, 500.0};
inline constexpr KeyRange kHaloFraction{"bloom.halo_fraction", 0.0, 1.0};
inline constexpr KeyRange kHaloSigmaPx{"bloom.halo_sigma_px", 0.5, 20.0};
inline constexpr KeyRange kSpeckleContrast{"speckle.contrast", 0.0, 1.0};
inline constexpr KeyRange kWavelengthNm{"speckle.wavelength_nm", 400.0, 2000.0};
inline constexpr KeyRange kFNumber{"speckle.f_number", 0.7, 32.0};
inline constexpr KeyRange kPixelPitchUm{"speckle.pixel_pitch_um", 0.5, 20.0};
inline constexpr KeyRange kDecorrelationMm{"speckle.decorrelation_mm", 0.01, 1000.0};
inline constexpr KeyRange kWallReflectance{"reflection.wall_reflectance", 0.02, 1.0};
inline constexpr KeyRange kGlarePatchCount{"reflection.glare_patch_count", 0.0, 1000.0};
inline constexpr KeyRange kGlareRadiusMm{"reflection.glare_radius_min_mm", 1.0, 1000.0};
inline constexpr KeyRange kGlareFilm{"reflection.glare_film_reflectance", 0.0, 0.2};
inline constexpr KeyRange kGlareRoughnessDeg{"reflection.glare_roughness_deg", 2.0, 45.0};
inline constexpr KeyRange kWaterLaserAlbedo{"invert.water_laser_albedo", 0.0, 2.0};
inline constexpr KeyRange kDebrisCount{"invert.debris_count", 0.0, 1000.0};
inline constexpr KeyRange kDebrisRadiusMm{"invert.debris_radius_min_mm", 0.5, 100.0};
inline constexpr KeyRange kDebrisSpreadDeg{"invert.debris_spread_deg", 0.0, 90.0};
inline constexpr KeyRange kDebrisSunk{"invert.debris_sunk_fraction", 0.0, 0.9};
inline constexpr KeyRange kDebrisAlbedo{"invert.debris_albedo", 0.0, 5.0};
inline constexpr KeyRange kRightOffsetMs{"timing.right_offset_ms", -10.0, 10.0};
inline constexpr KeyRange kRgbFps{"timing.rgb_fps", 0.5, 240.0};

/// Frame rate, frame count, speed, encoder, imaging ranges, the laser plane's unit normal and its
/// emitter on it, the ghost's intensity; every key beyond version 1 in its KeyRange, and what
/// several keys must satisfy together (ordered ranges, slip stretches that do not overlap,
/// reversals that do not back up past the start, charge that is not created by blooming).
void validateScenario(const ScenarioParams& params);

/// InputError "`range.key` must be in [min, max], got value" unless value lies in the range.
void requireInRange(const KeyRange& range, double value);

/// The rig must sit inside the pipe, above any water, for the whole run: at the first and the
/// last frame every one of `pointsInRigMm` (camera centres, the emitter) must stay within 80 %
/// of the pipe's innermost radius and 5 mm above the water surface.
void checkRigClearance(const ScenarioParams& params, const PipeModel& pipe,
                       const CrawlerClock& clock,
                       const std::vector<Eigen::Vector3d>& pointsInRigMm);

}  // namespace pipescan::sim::detail
