#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pipescan/geometry/plane.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/sim/defect.h"

namespace pipescan::sim {

/// Randomly placed, non-overlapping corrosion pits (Round defects with no plateau) added to the
/// explicit defect list, drawn from the scenario seed.
struct CorrosionParams {
  int pitCount = 0;          ///< Number of pits (0: none).
  double axialFromMm = 0.0;  ///< Pipe-frame z range of the pit centres, mm.
  double axialToMm = 0.0;
  double depthMinMm = 1.0;  ///< Pit depth range (positive: material loss), mm.
  double depthMaxMm = 4.0;
  double radiusMinMm = 5.0;  ///< Pit radius range on the wall, mm.
  double radiusMaxMm = 20.0;
};

/// What the colour camera sees on the wall (the IR cameras see a grey version).
struct WallLookParams {
  Eigen::Vector3d baseBgr{178.0, 184.0, 188.0};  ///< Clean wall colour, 0-255 per channel (BGR).
  double stainAmount = 0.25;  ///< Share of the wall covered by brownish stains, [0, 1].
  double rustAmount = 0.0;    ///< Share of the wall covered by rust, [0, 1].
};

/// The pipe: size, shape, defects and look.
struct PipeParams {
  double nominalDiameterMm = 300.0;  ///< Nominal inside diameter, mm.
  double ovalityPct = 0.0;           ///< ASTM F1216 ovality of the undeformed wall, %.
  double ovalityAxisDeg = 90.0;      ///< Clock of the major axis (90: wider than high).
  std::vector<Defect> defects;       ///< Explicit defects (protrusions, holes, joints).
  CorrosionParams corrosion;         ///< Generated pits.
  WallLookParams look;
};

/// A stretch of the path where the wheels slip: the encoder reads (1 + overRead) times the true
/// distance travelled (either way), e.g. 0.15 for wet grease or silt. Plain value type.
struct SlipStretch {
  double fromMm = 0.0;    ///< True path length where the slipping starts, mm.
  double toMm = 0.0;      ///< ... and ends, mm (> fromMm).
  double overRead = 0.0;  ///< (encoder distance - true distance) / true distance, [0, 1].
  bool operator==(const SlipStretch&) const = default;
};

/// The crawler stops when its path first reaches `atMm` and stands for `durationS`.
struct MotionStop {
  double atMm = 0.0;
  double durationS = 0.0;
  bool operator==(const MotionStop&) const = default;
};

/// The crawler, on first reaching `atMm`, backs up `backMm` at its speed and drives forward
/// again (the path retraces itself).
struct MotionReversal {
  double atMm = 0.0;
  double backMm = 0.0;
  bool operator==(const MotionReversal&) const = default;
};

/// The robot's motion (FORMAT.md frames). The crawler drives without slipping along its own body
/// (rig z) axis, so its offset from the pipe axis changes at tan(yaw), tan(pitch) per mm; the
/// heading drifts slowly as yaw(s) = yawDeg + yawDriftDeg sin(2 pi s / yawDriftPeriodMm) (same
/// for pitch and roll), s the distance travelled. pipe_from_rig's rotation is
/// geometry::rotationFromYawPitchRoll(yaw, pitch, roll): + yaw heads right, + pitch heads up.
struct MotionParams {
  double speedMmPerS = 30.0;   ///< Along the body axis, mm/s, > 0.
  double offsetRightMm = 0.0;  ///< Rig origin at the start, pipe-frame x, mm.
  double offsetDownMm = 0.0;   ///< Rig origin at the start, pipe-frame y (down), mm.
  double yawDeg = 0.0;         ///< Heading at the start relative to the pipe axis, degrees.
  double pitchDeg = 0.0;
  double rollDeg = 0.0;
  double yawDriftDeg = 0.0;  ///< Amplitude of the slow steering oscillation, degrees.
  double yawDriftPeriodMm = 2000.0;
  double pitchDriftDeg = 0.0;
  double pitchDriftPeriodMm = 3000.0;
  double rollDriftDeg = 0.0;
  double rollDriftPeriodMm = 2500.0;
  /// Wheel slip: the encoder's distance error is a random walk of this standard deviation per
  /// square-root metre travelled (0: the encoder reads the true path exactly, quantised).
  double slipNoiseMmPerSqrtM = 0.0;

  // Crawler effects (docs/simulator.md, "Crawler motion"); every default is off.
  /// Side-slip: the path heads this far to the right of the body axis (about the body's y axis),
  /// beta(s) = sideSlipDeg sin(2 pi s / sideSlipPeriodMm), degrees.
  double sideSlipDeg = 0.0;
  double sideSlipPeriodMm = 1500.0;
  std::vector<SlipStretch> slipStretches;  ///< Where the wheels slip (encoder over-reads).
  std::vector<MotionStop> stops;           ///< Where the crawler stands still for a while.
  std::vector<MotionReversal> reversals;   ///< Where it backs up and comes forward again.
  /// Vibration: rms of the high-frequency pose jitter per translation axis (mm) and per rotation
  /// axis (degrees), a band of sinusoids around vibrationHz; it scales with |speed| / speed
  /// (none while the crawler stands still).
  double vibrationMm = 0.0;
  double vibrationDeg = 0.0;
  double vibrationHz = 25.0;

  bool operator==(const MotionParams&) const = default;
};

/// IR and colour image formation.
struct ImagingParams {
  double laserSigmaMm = 1.5;          ///< Gaussian 1-sigma thickness of the laser sheet, mm.
  double laserPeakMinDn = 150.0;      ///< Stripe peak radiance around the ring (before blur), DN.
  double laserPeakMaxDn = 270.0;      ///< (smooth variation with hot spots between min and max).
  double ambientDn = 22.0;            ///< IR ambient wall radiance near the ring at albedo 1, DN.
  double blackLevelDn = 4.0;          ///< Sensor offset, DN.
  double textureContrast = 0.35;      ///< Relative IR albedo variation of the ambient wall texture.
  double laserAlbedoContrast = 0.06;  ///< Relative (low-frequency) IR reflectance variation
                                      ///< seen by the laser.
  double blurSigmaPx = 0.7;           ///< Gaussian optical PSF of the IR cameras, px (0: none).
  double readNoiseDn = 2.0;           ///< IR read noise, DN rms.
  double gainDnPerElectron = 0.05;  ///< Photon transfer: shot-noise variance = gain x signal, DN^2.
  /// Pixel integration of the laser sheet: 1 integrates each pixel analytically (the sheet's
  /// Gaussian widened by the pixel footprint across it, exact in centre and width); 2..4 cast
  /// S x S sub-rays per pixel near the stripe (slow reference).
  int supersample = 1;
  bool renderRgb = true;        ///< Render the colour image (else FrameSet::rgb stays empty).
  double lampDn = 190.0;        ///< Head-lamp brightness on a white wall near the ring, linear DN
                                ///< (the camera responds 255 (1 - exp(-x / 180))).
  double rgbBlurSigmaPx = 0.0;  ///< Colour camera PSF, px (0: none).
  double rgbReadNoiseDn = 1.5;  ///< Colour read noise, DN rms.
  double rgbGainDnPerElectron = 0.03;
};

/// The laser ring projector: its true sheet, fixed in the rig.
struct LaserParams {
  geometry::Plane planeInRig;                        ///< True centre plane of the sheet, rig frame.
  Eigen::Vector3d emitterInRigMm{30.0, 0.0, 300.0};  ///< Ring centre of the projector (on the
                                                     ///< plane), rig frame, mm.
  bool writePlaneToRig = false;  ///< rig.yaml carries laser_plane ("the plane is calibrated");
                                 ///< default no: the product promises no field calibration.
};

/// Failure modes of the harsh scenario.
struct HarshParams {
  double waterDepthMm = 0.0;            ///< Standing water above the invert, mm (0: dry).
  double ghostRelativeIntensity = 0.0;  ///< Specular ghost ring brightness vs the laser (0: none).
  double ghostOffsetMm = 35.0;          ///< Ghost sheet: the laser plane moved this far along its
                                        ///< normal (+: further ahead, images inside the ring).
  double ghostClockFromDeg = 110.0;     ///< Ghost arc about the emitter, rig-frame clock, degrees,
  double ghostClockToDeg = 250.0;       ///< clockwise from..to.
  std::vector<std::int64_t> laserOffFrames;  ///< Frames in which the laser is off.
};

/// A sector of the ring, clockwise between two clocks about the emitter (rig frame, FORMAT.md
/// clock convention), where the projector sends more or less light. Plain value type.
struct RingSector {
  double clockFromDeg = 0.0;
  double clockToDeg = 0.0;
  double gain = 1.0;  ///< Factor on the peak radiance inside the sector, [0.05, 20].
  bool operator==(const RingSector&) const = default;
};

/// Uneven ring brightness on top of imaging.laser_peak_min/max_dn (a smooth profile of low
/// harmonics): dim and bright sectors, fixed in the rig (a dot laser off the cone mirror's axis,
/// dirt or a strut on the projector's window). Explicit sectors plus `sectorCount` drawn from
/// the seed; gains multiply where sectors overlap; raised-cosine edges of sectorEdgeDeg.
struct RingParams {
  std::vector<RingSector> sectors;
  int sectorCount = 0;
  double sectorGainMin = 0.2;
  double sectorGainMax = 4.0;
  double sectorWidthMinDeg = 10.0;
  double sectorWidthMaxDeg = 50.0;
  double sectorEdgeDeg = 5.0;
  bool operator==(const RingParams&) const = default;
};

/// Saturation of the IR sensors: charge above the full well spills along the column into its
/// neighbours (blooming) and a share diffuses around as a halo; the rest goes to the
/// anti-blooming drain. Values in DN of signal above black; fullWellDn 0: no blooming.
struct BloomParams {
  double fullWellDn = 0.0;     ///< Pixel charge capacity, DN (0: off), [100, 5000].
  double spillFraction = 0.5;  ///< Share of the excess charge that spills along the column.
  int maxSpreadPx = 40;        ///< Farthest the spill travels up or down the column, px.
  double haloFraction = 0.05;  ///< Share of the excess that diffuses as a Gaussian halo.
  double haloSigmaPx = 4.0;    ///< Its sigma, px (spread to 3 sigma).
  bool operator==(const BloomParams&) const = default;
};

/// Laser speckle on the IR images: multiplicative, mean 1, standard deviation `contrast`; grain
/// (Airy diameter on the sensor) 2.44 lambda N / pixel pitch; the pattern renews as the ring
/// moves over the wall by decorrelationMm (independent after twice that; frozen while the ring
/// stands still).
struct SpeckleParams {
  double contrast = 0.0;  ///< [0, 1] (0: off; 1: fully developed).
  double wavelengthNm = 850.0;
  double fNumber = 2.4;
  double pixelPitchUm = 3.0;
  double decorrelationMm = 0.5;
  bool operator==(const SpeckleParams&) const = default;
};

/// Specular reflections on a wet pipe. The mirror ring: where the wall is wet (pipe clocks
/// wetClockFrom..To) or on standing water (waterMirror), the Fresnel share of the sheet (water,
/// n = 1.333) reflects specularly and lights a second, fainter curve elsewhere on the wall, its
/// brightness relative to the ring the Fresnel reflectance over the wall's diffuse reflectance.
/// Glare patches: wet patches drawn from the seed with a broad specular lobe (Beckmann,
/// roughness glareRoughnessDeg, Schlick Fresnel from glareFilmReflectance) lit by each camera's
/// illuminator (and the colour camera's head-lamp).
struct ReflectionParams {
  double wallReflectance = 0.5;  ///< Absolute diffuse reflectance of the wall (850 nm).
  double wetClockFromDeg = 0.0;  ///< Wet wall that mirrors the sheet, clockwise from..to;
  double wetClockToDeg = 0.0;    ///< equal: no wet wall.
  bool waterMirror = false;      ///< The water surface mirrors the sheet too.
  int glarePatchCount = 0;
  double glareAxialFromMm = 0.0;  ///< Pipe-frame z range of the patch centres, mm.
  double glareAxialToMm = 0.0;
  double glareRadiusMinMm = 20.0;
  double glareRadiusMaxMm = 60.0;
  double glareFilmReflectance = 0.02;  ///< Fresnel reflectance at normal incidence (water 0.02).
  double glareRoughnessDeg = 20.0;     ///< rms facet slope of the wet film, degrees.
  bool operator==(const ReflectionParams&) const = default;
};

/// What lies on the invert: the water's look to the laser and debris (stones, lumps of
/// deposit) drawn from the seed, spheres resting on the wall around clock 180, partly sunk.
struct InvertParams {
  double waterLaserAlbedo = 0.6;  ///< Laser reflectance of the water surface (turbid: higher).
  int debrisCount = 0;
  double debrisAxialFromMm = 0.0;  ///< Pipe-frame z range of the stones' centres, mm.
  double debrisAxialToMm = 0.0;
  double debrisRadiusMinMm = 3.0;
  double debrisRadiusMaxMm = 12.0;
  double debrisSpreadDeg = 25.0;    ///< Clock spread about the invert (180 +- spread), degrees.
  double debrisSunkFraction = 0.3;  ///< How far into the wall a stone sits, share of its radius.
  double debrisAlbedo = 0.7;        ///< IR and laser reflectance relative to the wall's.
  Eigen::Vector3d debrisBgr{70.0, 85.0, 100.0};  ///< Colour, 0-255 per channel (BGR).
  bool operator==(const InvertParams&) const = default;
};

/// Camera timing. The frame set's time is the left exposure's; the right camera exposes
/// rightOffsetMs later (each camera sees the pose of its own instant); the colour camera runs at
/// its own rate from rgbOffsetMs after frame 0, a set carrying the newest colour image not
/// carried before (none when there is no new one). rgbFps 0: a colour image with every set at
/// the set's instant.
struct TimingParams {
  double rightOffsetMs = 0.0;  ///< [-10, 10].
  double rgbFps = 0.0;         ///< 0 or [0.5, 240].
  double rgbOffsetMs = 0.0;    ///< [0, 1000 / rgbFps).
  bool operator==(const TimingParams&) const = default;
};

/// Everything that defines a simulated run. Plain value type; validated by the Simulator.
struct ScenarioParams {
  std::string name;                      ///< Scenario name (scenarioNames()) or a user's own.
  std::string description;               ///< One line for --help and truth.yaml.
  std::string rigName = "standard_300";  ///< Built-in rig the cameras came from, or "file".
  geometry::Rig rig;  ///< Cameras and encoder; its laserPlane is set from `laser`.
  LaserParams laser;
  PipeParams pipe;
  MotionParams motion;
  ImagingParams imaging;
  HarshParams harsh;
  RingParams ring;
  BloomParams bloom;
  SpeckleParams speckle;
  ReflectionParams reflection;
  InvertParams invert;
  TimingParams timing;
  std::uint64_t seed = 1;         ///< Seed of every random choice (noise, texture, pits).
  double fps = 30.0;              ///< Frame rate; t_ns = frame * 1e9 / fps.
  std::int64_t frameCount = 300;  ///< Frames writeRun renders.
};

}  // namespace pipescan::sim
