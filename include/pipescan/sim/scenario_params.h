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
  std::uint64_t seed = 1;         ///< Seed of every random choice (noise, texture, pits).
  double fps = 30.0;              ///< Frame rate; t_ns = frame * 1e9 / fps.
  std::int64_t frameCount = 300;  ///< Frames writeRun renders.
};

}  // namespace pipescan::sim
