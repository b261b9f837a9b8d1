#include "pipescan/sim/scenario.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "pipescan/common/input_error.h"
#include "pipescan/geometry/rigid_transform.h"

namespace pipescan::sim {

namespace {

geometry::CameraModel camera(int width, int height, double fx, double fy, double cx, double cy,
                             geometry::Distortion distortion) {
  geometry::CameraModel model;
  model.widthPx = width;
  model.heightPx = height;
  model.fx = fx;
  model.fy = fy;
  model.cx = cx;
  model.cy = cy;
  model.distortion = distortion;
  return model;
}

// Pose of a camera whose centre sits at `centreInLeft` (mm) with a small mounting rotation:
// X_cam = R X_left + T with T = -R C.
geometry::RigidTransform cameraFromLeft(const Eigen::Vector3d& centreInLeft, double yawDeg,
                                        double pitchDeg, double rollDeg) {
  geometry::RigidTransform pose;
  pose.rotation = geometry::rotationFromYawPitchRoll(yawDeg, pitchDeg, rollDeg);
  pose.translation = -(pose.rotation * centreInLeft);
  return pose;
}

// The laser sheet: emitter on the rig's centre line between the cameras, its plane nearly
// perpendicular to the optical axis with a small mounting tilt.
LaserParams laserSheet(double aheadMm, double tiltYawDeg, double tiltPitchDeg) {
  LaserParams laser;
  laser.emitterInRigMm = Eigen::Vector3d(30.0, 0.0, aheadMm);
  const Eigen::Vector3d normal =
      geometry::rotationFromYawPitchRoll(tiltYawDeg, tiltPitchDeg, 0.0) * Eigen::Vector3d::UnitZ();
  laser.planeInRig.normal = normal;
  laser.planeInRig.offset = -normal.dot(laser.emitterInRigMm);
  return laser;
}

Defect patch(double axialMm, double clockDeg, double lengthMm, double widthDeg, double edgeMm,
             double peakMm) {
  return {DefectShape::Patch, axialMm, clockDeg, lengthMm, widthDeg, edgeMm, peakMm};
}

Defect round(double axialMm, double clockDeg, double plateauMm, double edgeMm, double peakMm) {
  return {DefectShape::Round, axialMm, clockDeg, plateauMm, 0.0, edgeMm, peakMm};
}

Defect band(double axialMm, double lengthMm, double edgeMm, double peakMm) {
  return {DefectShape::Band, axialMm, 0.0, lengthMm, 0.0, edgeMm, peakMm};
}

ScenarioParams base(const std::string& name, const std::string& rigName) {
  ScenarioParams params;
  params.name = name;
  params.rigName = rigName;
  params.rig = makeRig(rigName, &params.laser);
  return params;
}

// The paper's artificial defects (defects_300), the pipe most of the real-world scenarios use.
std::vector<Defect> paperDefects() {
  return {patch(380.0, 60.0, 40.0, 20.0, 4.0, -3.0), patch(460.0, 250.0, 50.0, 24.0, 6.0, -10.0),
          round(530.0, 150.0, 20.0, 2.0, 3.0)};
}

// Every effect on the ring at once, magnitudes from the physics (docs/simulator.md):
ScenarioParams realPipe(const std::string& name) {
  ScenarioParams p = base(name, "standard_300");
  p.description =
      "a wet, dirty 300 mm PVC sewer with the paper's defects: a ring 20x uneven (dim and "
      "blooming hot sectors), speckle, a mirror ring off the wet invert, glare, 20 mm of water "
      "with debris; the laser plane not in rig.yaml; colour at half rate";
  p.pipe.defects = paperDefects();
  p.pipe.look.stainAmount = 0.45;
  p.motion.offsetRightMm = 12.0;
  p.motion.offsetDownMm = -6.0;
  p.motion.rollDeg = 2.0;
  // A dot laser off its cone mirror's axis: low harmonics of 15:1, a sector dimmed by dirt on
  // the window and a wet, glossy one (20:1 over the ring for seed 1); the hot parts far above
  // the 8-bit range.
  p.imaging.laserPeakMinDn = 24.0;
  p.imaging.laserPeakMaxDn = 360.0;
  p.imaging.laserAlbedoContrast = 0.15;
  p.ring.sectors = {{205.0, 240.0, 0.55}, {35.0, 65.0, 1.6}};
  p.ring.sectorEdgeDeg = 6.0;
  // Full well a little above the ADC's range (gain set so 255 DN is ~85 % of it).
  p.bloom = {300.0, 0.5, 40, 0.05, 4.0};
  // A multimode 850 nm diode, f/2.4 and 3 um pixels: partly developed speckle.
  p.speckle = {0.35, 850.0, 2.4, 3.0, 0.5};
  // The lower half wet from the flow, the wall dirty (diffuse 0.3): a mirror ring of ~7 % and
  // of the water's chord; wet patches glare under the cameras' lights.
  p.reflection.wallReflectance = 0.3;
  p.reflection.wetClockFromDeg = 100.0;
  p.reflection.wetClockToDeg = 260.0;
  p.reflection.waterMirror = true;
  p.reflection.glarePatchCount = 12;
  p.reflection.glareAxialFromMm = 0.0;
  p.reflection.glareAxialToMm = 700.0;
  p.reflection.glareRadiusMinMm = 30.0;
  p.reflection.glareRadiusMaxMm = 90.0;
  p.reflection.glareFilmReflectance = 0.02;
  p.reflection.glareRoughnessDeg = 25.0;
  p.harsh.waterDepthMm = 20.0;
  p.invert.debrisCount = 8;
  p.invert.debrisAxialFromMm = 330.0;
  p.invert.debrisAxialToMm = 640.0;
  p.invert.debrisRadiusMinMm = 4.0;
  p.invert.debrisRadiusMaxMm = 10.0;
  p.invert.debrisSpreadDeg = 30.0;
  p.timing.rgbFps = 15.0;
  p.timing.rgbOffsetMs = 11.0;
  return p;
}

// A long run for odometry: the wheels slip 15 % over a metre, the crawler side-slips, stops
// twice and backs up once; pipe joints every metre to check the distance against.
ScenarioParams slipRun(const std::string& name) {
  ScenarioParams p = base(name, "standard_300");
  p.description =
      "5 m of 300 mm pipe at 50 mm/s: 15 % wheel slip from 2 to 3 m, side-slip up to 2 deg, "
      "stops at 1.2 m (3 s) and 3.6 m (2 s), a 300 mm reversal at 2.6 m, joints every metre";
  for (const double z : {1300.0, 2300.0, 3300.0, 4300.0, 5300.0}) {
    p.pipe.defects.push_back(band(z, 6.0, 2.0, 1.5));  // the joint's gap
  }
  p.pipe.defects.push_back(patch(2800.0, 90.0, 40.0, 20.0, 4.0, -3.0));
  p.motion.speedMmPerS = 50.0;
  p.motion.slipStretches = {{2000.0, 3000.0, 0.15}};
  p.motion.slipNoiseMmPerSqrtM = 1.0;
  p.motion.sideSlipDeg = 2.0;
  p.motion.sideSlipPeriodMm = 2500.0;
  p.motion.stops = {{1200.0, 3.0}, {3600.0, 2.0}};
  p.motion.reversals = {{2600.0, 300.0}};
  p.motion.vibrationMm = 0.05;
  p.motion.vibrationDeg = 0.03;
  p.motion.vibrationHz = 20.0;
  // 5000 mm at 50 mm/s, 5 s standing, 600 mm backing up and coming back: 117 s.
  p.frameCount = 3510;
  return p;
}

ScenarioParams obliqueOval(const std::string& name) {
  ScenarioParams p = base(name, "standard_300");
  p.description =
      "crawler yawed 3 deg and pitched -2 deg in a 3 % oval 300 mm pipe, side-slipping up to "
      "2 deg";
  p.pipe.ovalityPct = 3.0;
  p.pipe.ovalityAxisDeg = 90.0;
  p.motion.offsetRightMm = -5.0;
  p.motion.offsetDownMm = 4.0;
  p.motion.yawDeg = 3.0;
  p.motion.pitchDeg = -2.0;
  p.motion.rollDeg = 6.0;
  p.motion.sideSlipDeg = 2.0;
  p.motion.sideSlipPeriodMm = 1200.0;
  return p;
}

ScenarioParams pittedPipe(const std::string& name) {
  ScenarioParams p = base(name, "wide_600");
  p.description =
      "600 mm cast-iron pipe: 160 corrosion pits 1-6 mm deep and 2-5 mm wide, a broad 1 mm "
      "deep material loss; wide lens";
  p.pipe.nominalDiameterMm = 600.0;
  p.pipe.ovalityPct = 0.5;
  p.pipe.ovalityAxisDeg = 80.0;
  p.pipe.defects = {patch(650.0, 150.0, 200.0, 70.0, 40.0, 1.0)};
  p.pipe.corrosion = {160, 480.0, 900.0, 1.0, 6.0, 1.0, 2.5};
  p.pipe.look.baseBgr = Eigen::Vector3d(70.0, 82.0, 96.0);
  p.pipe.look.stainAmount = 0.35;
  p.pipe.look.rustAmount = 0.55;
  p.motion.offsetRightMm = -10.0;
  p.motion.offsetDownMm = 30.0;
  p.motion.rollDeg = -3.0;
  p.imaging.ambientDn = 18.0;
  return p;
}

ScenarioParams wetDebris(const std::string& name) {
  ScenarioParams p = base(name, "standard_300");
  p.description =
      "300 mm sewer with 45 mm of turbid water mirroring the sheet, stones and lumps on the "
      "invert, a wet lower wall";
  p.pipe.look.stainAmount = 0.5;
  p.motion.offsetDownMm = -15.0;
  p.harsh.waterDepthMm = 45.0;
  p.invert.waterLaserAlbedo = 1.2;
  p.invert.debrisCount = 20;
  p.invert.debrisAxialFromMm = 300.0;
  p.invert.debrisAxialToMm = 700.0;
  p.invert.debrisRadiusMinMm = 3.0;
  p.invert.debrisRadiusMaxMm = 14.0;
  p.invert.debrisSpreadDeg = 40.0;
  p.reflection.wallReflectance = 0.2;
  p.reflection.wetClockFromDeg = 120.0;
  p.reflection.wetClockToDeg = 240.0;
  p.reflection.waterMirror = true;
  return p;
}

ScenarioParams shakyCrawler(const std::string& name) {
  ScenarioParams p = base(name, "standard_300");
  p.description =
      "the paper's defects seen by a shaking crawler (0.3 mm, 0.15 deg rms at 30 Hz) whose "
      "right camera exposes 5 ms after the left and whose colour camera runs at 15 fps on its "
      "own clock";
  p.pipe.defects = paperDefects();
  p.motion.offsetRightMm = 12.0;
  p.motion.offsetDownMm = -6.0;
  p.motion.rollDeg = 2.0;
  p.motion.vibrationMm = 0.3;
  p.motion.vibrationDeg = 0.15;
  p.motion.vibrationHz = 30.0;
  p.timing.rightOffsetMs = 5.0;
  p.timing.rgbFps = 15.0;
  p.timing.rgbOffsetMs = 23.0;
  return p;
}

}  // namespace

std::vector<std::string> rigNames() {
  return {"standard_300", "wide_600"};
}

geometry::Rig makeRig(const std::string& name, LaserParams* laser) {
  geometry::Rig rig;
  rig.encoderCountsPerRev = 4096;
  rig.wheelCircumferenceMm = std::numbers::pi * 70.0;
  if (name == "standard_300") {
    // 1280x720 IR pair, f = 560 px; the lens stays monotonic to r_d = 1.45, beyond the image
    // corner (1.31).
    rig.left =
        camera(1280, 720, 560.0, 560.0, 641.3, 359.2, {-0.12, 0.02, 0.0006, -0.0004, -0.002});
    rig.right =
        camera(1280, 720, 560.0, 560.0, 637.8, 361.5, {-0.118, 0.019, -0.0003, 0.0005, -0.0021});
    rig.rightFromLeft = cameraFromLeft({60.0, -0.3, 0.4}, -0.3, 0.2, 0.15);
    rig.rgb = camera(960, 540, 430.0, 430.0, 482.4, 268.1, {-0.08, 0.012, 0.0002, 0.0001, 0.0});
    rig.rgbFromLeft = cameraFromLeft({30.0, 24.0, 4.0}, 0.6, -0.4, 0.3);
    if (laser) *laser = laserSheet(300.0, 0.4, -0.3);
    return rig;
  }
  if (name == "wide_600") {
    // Wider lens for 600 mm pipes: f = 400 px, more barrel distortion, monotonic to r_d = 3.2
    // (image corner 1.84). The sheet is further ahead so that the ring images at ~250 px.
    rig.left = camera(1280, 720, 400.0, 400.0, 640.8, 360.6, {-0.2, 0.04, 0.0005, -0.0003, -0.002});
    rig.right =
        camera(1280, 720, 400.0, 400.0, 638.1, 358.7, {-0.198, 0.039, -0.0004, 0.0004, -0.0021});
    rig.rightFromLeft = cameraFromLeft({60.0, 0.2, -0.3}, 0.35, -0.15, -0.2);
    rig.rgb = camera(960, 540, 330.0, 330.0, 479.2, 271.3, {-0.12, 0.02, 0.0003, -0.0002, 0.0});
    rig.rgbFromLeft = cameraFromLeft({30.0, 24.0, 4.0}, -0.5, 0.3, 0.2);
    if (laser) *laser = laserSheet(450.0, -0.35, 0.45);
    return rig;
  }
  std::string valid;
  for (const auto& known : rigNames()) valid += " " + known;
  throw InputError("unknown rig '" + name + "' (valid:" + valid + ")");
}

std::vector<std::string> scenarioNames() {
  return {"clean_300", "defects_300",    "tilted_oval_300", "corroded_600",
          "harsh_300", "real_300",       "slip_5m",         "oblique_oval_300",
          "pits_600",  "wet_debris_300", "shaky_300"};
}

ScenarioParams makeScenario(const std::string& name) {
  if (name == "clean_300") {
    ScenarioParams params = base(name, "standard_300");
    params.description = "clean 300 mm PVC pipe, robot on the axis";
    params.pipe.look.stainAmount = 0.15;
    return params;
  }
  if (name == "defects_300") {
    ScenarioParams params = base(name, "standard_300");
    params.description =
        "300 mm pipe with the paper's artificial defects (3 mm and 10 mm protrusions, a 3 mm "
        "deep hole) and a lateral offset";
    params.pipe.defects = paperDefects();
    params.motion.offsetRightMm = 12.0;
    params.motion.offsetDownMm = -6.0;
    params.motion.rollDeg = 2.0;
    return params;
  }
  if (name == "tilted_oval_300") {
    ScenarioParams params = base(name, "standard_300");
    params.description =
        "robot yawed and pitched a few degrees, slowly steering, in a 2 % oval "
        "300 mm pipe";
    params.pipe.ovalityPct = 2.0;
    params.pipe.ovalityAxisDeg = 90.0;
    params.motion.offsetRightMm = -5.0;
    params.motion.offsetDownMm = 4.0;
    params.motion.yawDeg = 3.0;
    params.motion.pitchDeg = -2.0;
    params.motion.rollDeg = 6.0;
    params.motion.yawDriftDeg = 1.0;
    params.motion.yawDriftPeriodMm = 600.0;
    params.motion.pitchDriftDeg = 0.5;
    params.motion.pitchDriftPeriodMm = 900.0;
    params.motion.rollDriftDeg = 2.0;
    params.motion.rollDriftPeriodMm = 800.0;
    return params;
  }
  if (name == "corroded_600") {
    ScenarioParams params = base(name, "wide_600");
    params.description =
        "corroded 600 mm cast-iron pipe: pits, two areas of material loss, a "
        "joint; wide lens";
    params.pipe.nominalDiameterMm = 600.0;
    params.pipe.ovalityPct = 0.8;
    params.pipe.ovalityAxisDeg = 80.0;
    params.pipe.defects = {patch(560.0, 200.0, 60.0, 30.0, 15.0, 3.0),
                           patch(700.0, 40.0, 90.0, 20.0, 20.0, 2.0), band(640.0, 8.0, 3.0, 2.5)};
    params.pipe.corrosion = {90, 480.0, 800.0, 1.0, 5.0, 6.0, 25.0};
    params.pipe.look.baseBgr = Eigen::Vector3d(70.0, 82.0, 96.0);
    params.pipe.look.stainAmount = 0.35;
    params.pipe.look.rustAmount = 0.55;
    params.motion.offsetRightMm = -10.0;
    params.motion.offsetDownMm = 30.0;
    params.motion.rollDeg = -3.0;
    params.motion.yawDriftDeg = 0.4;
    params.motion.yawDriftPeriodMm = 1500.0;
    params.imaging.ambientDn = 18.0;
    return params;
  }
  if (name == "harsh_300") {
    ScenarioParams params = base(name, "standard_300");
    params.description =
        "heavy noise, a specular ghost ring, standing water hiding the invert, "
        "frames without laser";
    params.pipe.defects = {patch(450.0, 70.0, 40.0, 20.0, 4.0, -5.0)};
    params.pipe.look.stainAmount = 0.45;
    params.motion.offsetRightMm = 6.0;
    params.motion.offsetDownMm = -10.0;
    params.motion.yawDriftDeg = 0.5;
    params.motion.yawDriftPeriodMm = 900.0;
    params.motion.slipNoiseMmPerSqrtM = 2.0;
    params.imaging.readNoiseDn = 6.0;
    params.imaging.gainDnPerElectron = 0.4;
    params.imaging.ambientDn = 40.0;
    params.imaging.textureContrast = 0.5;
    params.imaging.laserPeakMinDn = 90.0;
    params.imaging.laserPeakMaxDn = 240.0;
    params.harsh.waterDepthMm = 30.0;
    params.harsh.ghostRelativeIntensity = 0.35;
    params.harsh.laserOffFrames = {37, 38, 39, 120, 211};
    return params;
  }
  if (name == "real_300") return realPipe(name);
  if (name == "slip_5m") return slipRun(name);
  if (name == "oblique_oval_300") return obliqueOval(name);
  if (name == "pits_600") return pittedPipe(name);
  if (name == "wet_debris_300") return wetDebris(name);
  if (name == "shaky_300") return shakyCrawler(name);
  std::string valid;
  for (const auto& known : scenarioNames()) valid += " " + known;
  throw InputError("unknown scenario '" + name + "' (valid:" + valid + ")");
}

namespace {

// One line naming a scenario's effects beyond version 1, for --help.
std::string effectsSummary(const ScenarioParams& p) {
  std::string text = "effects:";
  char part[160];
  const auto add = [&text](const char* piece) { text += std::string(" ") + piece + ";"; };
  if (!p.ring.sectors.empty() || p.ring.sectorCount > 0) {
    std::snprintf(part, sizeof part, "ring sectors %zu + %d drawn", p.ring.sectors.size(),
                  p.ring.sectorCount);
    add(part);
  }
  if (p.bloom.fullWellDn > 0.0) {
    std::snprintf(part, sizeof part, "blooming (full well %.0f DN)", p.bloom.fullWellDn);
    add(part);
  }
  if (p.speckle.contrast > 0.0) {
    std::snprintf(part, sizeof part, "speckle %.2f", p.speckle.contrast);
    add(part);
  }
  if (p.reflection.wetClockFromDeg != p.reflection.wetClockToDeg || p.reflection.waterMirror) {
    std::snprintf(part, sizeof part, "mirror ring (wet %.0f-%.0f deg%s)",
                  p.reflection.wetClockFromDeg, p.reflection.wetClockToDeg,
                  p.reflection.waterMirror ? ", water" : "");
    add(part);
  }
  if (p.reflection.glarePatchCount > 0) {
    std::snprintf(part, sizeof part, "%d glare patches", p.reflection.glarePatchCount);
    add(part);
  }
  if (p.invert.debrisCount > 0) {
    std::snprintf(part, sizeof part, "%d stones", p.invert.debrisCount);
    add(part);
  }
  if (!p.motion.slipStretches.empty()) {
    std::snprintf(part, sizeof part, "%zu slip stretches", p.motion.slipStretches.size());
    add(part);
  }
  if (p.motion.sideSlipDeg != 0.0) {
    std::snprintf(part, sizeof part, "side-slip %.1f deg", p.motion.sideSlipDeg);
    add(part);
  }
  if (!p.motion.stops.empty() || !p.motion.reversals.empty()) {
    std::snprintf(part, sizeof part, "%zu stops, %zu reversals", p.motion.stops.size(),
                  p.motion.reversals.size());
    add(part);
  }
  if (p.motion.vibrationMm > 0.0 || p.motion.vibrationDeg > 0.0) {
    std::snprintf(part, sizeof part, "vibration %.2f mm %.2f deg at %.0f Hz", p.motion.vibrationMm,
                  p.motion.vibrationDeg, p.motion.vibrationHz);
    add(part);
  }
  if (p.timing.rightOffsetMs != 0.0) {
    std::snprintf(part, sizeof part, "right exposure +%.1f ms", p.timing.rightOffsetMs);
    add(part);
  }
  if (p.timing.rgbFps > 0.0) {
    std::snprintf(part, sizeof part, "colour at %.1f fps", p.timing.rgbFps);
    add(part);
  }
  if (!text.empty() && text.back() == ';') text.pop_back();
  return text;
}

}  // namespace

bool hasCrawlerEffects(const MotionParams& m) {
  const MotionParams defaults;
  return m.sideSlipDeg != defaults.sideSlipDeg || m.sideSlipPeriodMm != defaults.sideSlipPeriodMm ||
         !m.slipStretches.empty() || !m.stops.empty() || !m.reversals.empty() ||
         m.vibrationMm != defaults.vibrationMm || m.vibrationDeg != defaults.vibrationDeg ||
         m.vibrationHz != defaults.vibrationHz;
}

bool hasExtendedEffects(const ScenarioParams& p) {
  return hasCrawlerEffects(p.motion) || !(p.ring == RingParams{}) || !(p.bloom == BloomParams{}) ||
         !(p.speckle == SpeckleParams{}) || !(p.reflection == ReflectionParams{}) ||
         !(p.invert == InvertParams{}) || !(p.timing == TimingParams{});
}

std::string scenarioHelp() {
  std::ostringstream text;
  text << "Scenarios (pipescan sim --scenario NAME):\n";
  char line[512];
  for (const auto& name : scenarioNames()) {
    const ScenarioParams p = makeScenario(name);
    text << "  " << name << ": " << p.description << "\n";
    std::snprintf(line, sizeof line,
                  "      rig %s, diameter %.0f mm, ovality %.1f %%, %zu defects + %d pits, "
                  "offset (%.0f, %.0f) mm, yaw/pitch/roll %.1f/%.1f/%.1f deg (drift %.1f/%.1f/"
                  "%.1f)\n      read noise %.1f DN, gain %.2f DN/e-, water %.0f mm, ghost %.2f, "
                  "%zu laser-off frames, laser plane in rig.yaml: %s, %lld frames\n",
                  p.rigName.c_str(), p.pipe.nominalDiameterMm, p.pipe.ovalityPct,
                  p.pipe.defects.size(), p.pipe.corrosion.pitCount, p.motion.offsetRightMm,
                  p.motion.offsetDownMm, p.motion.yawDeg, p.motion.pitchDeg, p.motion.rollDeg,
                  p.motion.yawDriftDeg, p.motion.pitchDriftDeg, p.motion.rollDriftDeg,
                  p.imaging.readNoiseDn, p.imaging.gainDnPerElectron, p.harsh.waterDepthMm,
                  p.harsh.ghostRelativeIntensity, p.harsh.laserOffFrames.size(),
                  p.laser.writePlaneToRig ? "yes" : "no", static_cast<long long>(p.frameCount));
    text << line;
    if (hasExtendedEffects(p)) text << "      " << effectsSummary(p) << "\n";
  }
  text << R"(
Override file (--params FILE, OpenCV FileStorage YAML; every key optional; see docs/simulator.md):
  name, description, seed, fps, frames
  rig: standard_300 | wide_600          rig_file: PATH (a rig.yaml; relative to FILE)
  laser:   plane [a, b, c, d] (rig frame, n.X + d = 0), emitter_mm [x, y, z],
           write_plane_to_rig 0|1
  pipe:    nominal_diameter_mm, ovality_pct, ovality_axis_deg,
           defects: [ {shape: patch|round|band, axial_mm, clock_deg, length_mm, width_deg,
                       edge_mm, peak_mm (+ cavity, - protrusion)}, ... ]  (replaces the list)
           corrosion: {pit_count, axial_from_mm, axial_to_mm, depth_min_mm, depth_max_mm,
                       radius_min_mm, radius_max_mm}
           look: {base_bgr [b, g, r], stain_amount, rust_amount}
  motion:  speed_mm_s, offset_right_mm, offset_down_mm, yaw_deg, pitch_deg, roll_deg,
           yaw_drift_deg, yaw_drift_period_mm, pitch_drift_deg, pitch_drift_period_mm,
           roll_drift_deg, roll_drift_period_mm, slip_noise_mm_per_sqrt_m
  imaging: laser_sigma_mm, laser_peak_min_dn, laser_peak_max_dn, ambient_dn, black_level_dn,
           texture_contrast, laser_albedo_contrast, blur_sigma_px, read_noise_dn,
           gain_dn_per_electron, supersample, render_rgb 0|1, lamp_dn, rgb_blur_sigma_px,
           rgb_read_noise_dn, rgb_gain_dn_per_electron
  harsh:   water_depth_mm, ghost_relative_intensity, ghost_offset_mm, ghost_clock_from_deg,
           ghost_clock_to_deg, laser_off_frames [i, j, ...]
Real-world effects (every one off by default; physics and ranges in docs/simulator.md):
  motion:  side_slip_deg (-5..5), side_slip_period_mm,
           slip_stretches: [ {from_mm, to_mm, over_read (0..1: encoder / true - 1)}, ... ],
           stops: [ {at_mm, duration_s}, ... ], reversals: [ {at_mm, back_mm}, ... ],
           vibration_mm (0..2 rms), vibration_deg (0..1 rms), vibration_hz (1..500)
  ring:    sectors: [ {clock_from_deg, clock_to_deg, gain (0.05..20)}, ... ], sector_count,
           sector_gain_min, sector_gain_max, sector_width_min_deg, sector_width_max_deg,
           sector_edge_deg                              (rig clock about the emitter)
  bloom:   full_well_dn (0: off, 100..5000), spill_fraction, max_spread_px, halo_fraction,
           halo_sigma_px
  speckle: contrast (0..1), wavelength_nm, f_number, pixel_pitch_um, decorrelation_mm
  reflection: wall_reflectance (diffuse, 0.02..1), wet_clock_from_deg, wet_clock_to_deg,
           water_mirror 0|1, glare_patch_count, glare_axial_from_mm, glare_axial_to_mm,
           glare_radius_min_mm, glare_radius_max_mm, glare_film_reflectance (F0, 0..0.2),
           glare_roughness_deg (2..45)
  invert:  water_laser_albedo, debris_count, debris_axial_from_mm, debris_axial_to_mm,
           debris_radius_min_mm, debris_radius_max_mm, debris_spread_deg,
           debris_sunk_fraction, debris_albedo, debris_bgr [b, g, r]
  timing:  right_offset_ms (-10..10), rgb_fps (0: with every set; 0.5..240), rgb_offset_ms
)";
  return text.str();
}

}  // namespace pipescan::sim
