#include "scenario_validation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>

#include "crawler_clock.h"
#include "pipescan/common/input_error.h"

namespace pipescan::sim::detail {

namespace {

std::string fmt(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

void require(bool ok, const std::string& message) {
  if (!ok) throw InputError(message);
}

// Ranges that must be ordered: from <= to (or from < to when `strict`).
void requireOrdered(double from, double to, const std::string& fromKey, const std::string& toKey,
                    bool strict) {
  require(strict ? from < to : from <= to, fromKey + " (" + fmt(from) + ") must be " +
                                               (strict ? "<" : "<=") + " " + toKey + " (" +
                                               fmt(to) + ")");
}

void requireFinite(double value, const std::string& key) {
  require(std::isfinite(value), key + " must be a finite number");
}

void validateMotionEffects(const MotionParams& m) {
  requireInRange(kSideSlipDeg, m.sideSlipDeg);
  requireInRange(kSideSlipPeriodMm, m.sideSlipPeriodMm);
  requireInRange(kVibrationMm, m.vibrationMm);
  requireInRange(kVibrationDeg, m.vibrationDeg);
  requireInRange(kVibrationHz, m.vibrationHz);
  std::vector<SlipStretch> stretches = m.slipStretches;
  std::sort(stretches.begin(), stretches.end(),
            [](const SlipStretch& a, const SlipStretch& b) { return a.fromMm < b.fromMm; });
  for (std::size_t i = 0; i < stretches.size(); ++i) {
    const SlipStretch& stretch = stretches[i];
    requireFinite(stretch.fromMm, "motion.slip_stretches[].from_mm");
    require(stretch.fromMm >= 0.0,
            "motion.slip_stretches[].from_mm must be >= 0, got " + fmt(stretch.fromMm));
    requireOrdered(stretch.fromMm, stretch.toMm, "motion.slip_stretches[].from_mm",
                   "motion.slip_stretches[].to_mm", true);
    requireInRange(kOverRead, stretch.overRead);
    if (i > 0) {
      require(stretches[i - 1].toMm <= stretch.fromMm,
              "motion.slip_stretches: the stretches from " + fmt(stretches[i - 1].fromMm) +
                  " and from " + fmt(stretch.fromMm) + " mm overlap");
    }
  }
  for (const MotionStop& stop : m.stops) {
    requireFinite(stop.atMm, "motion.stops[].at_mm");
    require(stop.atMm >= 0.0, "motion.stops[].at_mm must be >= 0, got " + fmt(stop.atMm));
    requireInRange(kStopDurationS, stop.durationS);
  }
  for (const MotionReversal& reversal : m.reversals) {
    requireFinite(reversal.atMm, "motion.reversals[].at_mm");
    requireInRange(kReversalBackMm, reversal.backMm);
    require(reversal.backMm <= reversal.atMm, "motion.reversals[].back_mm (" +
                                                  fmt(reversal.backMm) + ") must be <= at_mm (" +
                                                  fmt(reversal.atMm) +
                                                  "): the crawler backs up past "
                                                  "its start");
  }
}

void validateRing(const RingParams& ring) {
  for (const RingSector& sector : ring.sectors) {
    requireFinite(sector.clockFromDeg, "ring.sectors[].clock_from_deg");
    requireFinite(sector.clockToDeg, "ring.sectors[].clock_to_deg");
    requireInRange(kSectorGain, sector.gain);
  }
  requireInRange(kSectorCount, ring.sectorCount);
  requireInRange(kSectorGainMin, ring.sectorGainMin);
  requireInRange(kSectorGainMax, ring.sectorGainMax);
  requireOrdered(ring.sectorGainMin, ring.sectorGainMax, kSectorGainMin.key, kSectorGainMax.key,
                 false);
  requireInRange(kSectorWidthMinDeg, ring.sectorWidthMinDeg);
  requireInRange(kSectorWidthMaxDeg, ring.sectorWidthMaxDeg);
  requireOrdered(ring.sectorWidthMinDeg, ring.sectorWidthMaxDeg, kSectorWidthMinDeg.key,
                 kSectorWidthMaxDeg.key, false);
  requireInRange(kSectorEdgeDeg, ring.sectorEdgeDeg);
}

void validateSensor(const BloomParams& bloom, const SpeckleParams& speckle) {
  if (bloom.fullWellDn != 0.0) requireInRange(kFullWellDn, bloom.fullWellDn);
  requireInRange(kSpillFraction, bloom.spillFraction);
  requireInRange(kHaloFraction, bloom.haloFraction);
  require(bloom.spillFraction + bloom.haloFraction <= 1.0 + 1e-12,
          "bloom.spill_fraction + bloom.halo_fraction must be <= 1 (shares of the excess "
          "charge), got " +
              fmt(bloom.spillFraction + bloom.haloFraction));
  requireInRange(kMaxSpreadPx, bloom.maxSpreadPx);
  requireInRange(kHaloSigmaPx, bloom.haloSigmaPx);
  requireInRange(kSpeckleContrast, speckle.contrast);
  requireInRange(kWavelengthNm, speckle.wavelengthNm);
  requireInRange(kFNumber, speckle.fNumber);
  requireInRange(kPixelPitchUm, speckle.pixelPitchUm);
  requireInRange(kDecorrelationMm, speckle.decorrelationMm);
}

void validateReflection(const ReflectionParams& r) {
  requireInRange(kWallReflectance, r.wallReflectance);
  requireFinite(r.wetClockFromDeg, "reflection.wet_clock_from_deg");
  requireFinite(r.wetClockToDeg, "reflection.wet_clock_to_deg");
  requireInRange(kGlarePatchCount, r.glarePatchCount);
  requireInRange(kGlareFilm, r.glareFilmReflectance);
  requireInRange(kGlareRoughnessDeg, r.glareRoughnessDeg);
  if (r.glarePatchCount > 0) {
    requireOrdered(r.glareAxialFromMm, r.glareAxialToMm, "reflection.glare_axial_from_mm",
                   "reflection.glare_axial_to_mm", true);
    requireInRange(kGlareRadiusMm, r.glareRadiusMinMm);
    requireInRange({"reflection.glare_radius_max_mm", kGlareRadiusMm.min, kGlareRadiusMm.max},
                   r.glareRadiusMaxMm);
    requireOrdered(r.glareRadiusMinMm, r.glareRadiusMaxMm, "reflection.glare_radius_min_mm",
                   "reflection.glare_radius_max_mm", false);
  }
}

void validateInvert(const InvertParams& in) {
  requireInRange(kWaterLaserAlbedo, in.waterLaserAlbedo);
  requireInRange(kDebrisCount, in.debrisCount);
  if (in.debrisCount > 0) {
    requireOrdered(in.debrisAxialFromMm, in.debrisAxialToMm, "invert.debris_axial_from_mm",
                   "invert.debris_axial_to_mm", true);
    requireInRange(kDebrisRadiusMm, in.debrisRadiusMinMm);
    requireInRange({"invert.debris_radius_max_mm", kDebrisRadiusMm.min, kDebrisRadiusMm.max},
                   in.debrisRadiusMaxMm);
    requireOrdered(in.debrisRadiusMinMm, in.debrisRadiusMaxMm, "invert.debris_radius_min_mm",
                   "invert.debris_radius_max_mm", false);
    requireInRange(kDebrisSpreadDeg, in.debrisSpreadDeg);
    requireInRange(kDebrisSunk, in.debrisSunkFraction);
    requireInRange(kDebrisAlbedo, in.debrisAlbedo);
    for (int c = 0; c < 3; ++c) {
      require(in.debrisBgr[c] >= 0.0 && in.debrisBgr[c] <= 255.0,
              "invert.debris_bgr values must be in [0, 255]");
    }
  }
}

void validateTiming(const TimingParams& t) {
  requireInRange(kRightOffsetMs, t.rightOffsetMs);
  if (t.rgbFps != 0.0) {
    requireInRange(kRgbFps, t.rgbFps);
    require(t.rgbOffsetMs >= 0.0 && t.rgbOffsetMs < 1000.0 / t.rgbFps,
            "timing.rgb_offset_ms must be in [0, 1000 / rgb_fps) = [0, " + fmt(1000.0 / t.rgbFps) +
                "), got " + fmt(t.rgbOffsetMs));
  } else {
    require(t.rgbOffsetMs == 0.0,
            "timing.rgb_offset_ms needs timing.rgb_fps (the colour camera's own clock)");
  }
}

}  // namespace

void requireInRange(const KeyRange& range, double value) {
  require(std::isfinite(value) && value >= range.min && value <= range.max,
          std::string(range.key) + " must be in [" + fmt(range.min) + ", " + fmt(range.max) +
              "], got " + fmt(value));
}

void validateScenario(const ScenarioParams& p) {
  require(p.fps > 0.0 && std::isfinite(p.fps), "fps must be > 0, got " + fmt(p.fps));
  require(p.frameCount >= 1, "frames must be >= 1, got " + std::to_string(p.frameCount));
  require(p.motion.speedMmPerS > 0.0, "motion.speed_mm_s must be > 0");
  require(p.rig.encoderCountsPerRev > 0 && p.rig.wheelCircumferenceMm > 0.0,
          "rig: encoder_counts_per_rev and wheel_circumference_mm must be > 0");
  const ImagingParams& im = p.imaging;
  require(im.laserSigmaMm > 0.0, "imaging.laser_sigma_mm must be > 0");
  require(im.laserPeakMaxDn >= im.laserPeakMinDn && im.laserPeakMinDn >= 0.0,
          "imaging: need 0 <= laser_peak_min_dn <= laser_peak_max_dn, got " +
              fmt(im.laserPeakMinDn) + " and " + fmt(im.laserPeakMaxDn));
  require(im.supersample >= 1 && im.supersample <= 4,
          "imaging.supersample must be in [1, 4], got " + std::to_string(im.supersample));
  require(im.blurSigmaPx >= 0.0 && im.blurSigmaPx <= 5.0,
          "imaging.blur_sigma_px must be in [0, 5]");
  require(im.rgbBlurSigmaPx >= 0.0 && im.rgbBlurSigmaPx <= 5.0,
          "imaging.rgb_blur_sigma_px must be in [0, 5]");
  require(im.readNoiseDn >= 0.0 && im.gainDnPerElectron >= 0.0 && im.rgbReadNoiseDn >= 0.0 &&
              im.rgbGainDnPerElectron >= 0.0,
          "imaging: noise parameters must be >= 0");
  const double normal = p.laser.planeInRig.normal.norm();
  require(std::abs(normal - 1.0) < 1e-6, "laser.plane must have a unit normal");
  require(std::abs(p.laser.planeInRig.signedDistance(p.laser.emitterInRigMm)) < 1e-3,
          "laser.emitter_mm must lie on laser.plane (distance " +
              fmt(p.laser.planeInRig.signedDistance(p.laser.emitterInRigMm)) + " mm)");
  require(p.harsh.ghostRelativeIntensity >= 0.0, "harsh.ghost_relative_intensity must be >= 0");
  validateMotionEffects(p.motion);
  validateRing(p.ring);
  validateSensor(p.bloom, p.speckle);
  validateReflection(p.reflection);
  validateInvert(p.invert);
  validateTiming(p.timing);
}

void checkRigClearance(const ScenarioParams& params, const PipeModel& pipe,
                       const CrawlerClock& clock,
                       const std::vector<Eigen::Vector3d>& pointsInRigMm) {
  const double r0 =
      pipe.nominalRadiusMm() * (1.0 - pipe.ovalityPct() / 100.0) - pipe.maxProtrusionMm();
  const std::optional<double> waterY = pipe.waterSurfaceYMm();
  for (std::int64_t frame : {std::int64_t{0}, params.frameCount - 1}) {
    const geometry::RigidTransform pose = clock.left(frame).pipeFromRig;
    for (const Eigen::Vector3d& local : pointsInRigMm) {
      const Eigen::Vector3d at = pose * local;
      if (std::hypot(at.x(), at.y()) > 0.8 * r0) {
        throw InputError("motion: at frame " + std::to_string(frame) + " the rig reaches " +
                         fmt(std::hypot(at.x(), at.y())) +
                         " mm from the axis, outside 80 % of the pipe's inner radius " + fmt(r0));
      }
      if (waterY && at.y() > *waterY - 5.0) {
        throw InputError("harsh.water_depth_mm: the water surface reaches the rig at frame " +
                         std::to_string(frame));
      }
    }
  }
}

}  // namespace pipescan::sim::detail
