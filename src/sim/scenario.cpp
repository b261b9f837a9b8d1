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
  return {"clean_300", "defects_300", "tilted_oval_300", "corroded_600", "harsh_300"};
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
    params.pipe.defects = {patch(380.0, 60.0, 40.0, 20.0, 4.0, -3.0),
                           patch(460.0, 250.0, 50.0, 24.0, 6.0, -10.0),
                           round(530.0, 150.0, 20.0, 2.0, 3.0)};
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
  std::string valid;
  for (const auto& known : scenarioNames()) valid += " " + known;
  throw InputError("unknown scenario '" + name + "' (valid:" + valid + ")");
}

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
)";
  return text.str();
}

}  // namespace pipescan::sim
