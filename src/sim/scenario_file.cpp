// Override files for scenarios: OpenCV FileStorage YAML, strict about keys and types so that a
// typo is an error naming it rather than a silently ignored parameter.
#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pipescan/common/input_error.h"
#include "pipescan/io/rig_file.h"
#include "pipescan/sim/scenario.h"
#include "scenario_validation.h"
#include "scenario_yaml.h"

namespace pipescan::sim {

namespace {

std::string typeName(const cv::FileNode& node) {
  if (node.isInt()) return "an integer";
  if (node.isReal()) return "a number";
  if (node.isString()) return "the string '" + static_cast<std::string>(node) + "'";
  if (node.isSeq()) return "a list";
  if (node.isMap()) return "a map";
  return "nothing";
}

class Section {
 public:
  using Handler = std::function<void(const cv::FileNode&, const std::string&)>;

  Section(std::string file, std::string path) : file_(std::move(file)), path_(std::move(path)) {}

  void on(const std::string& key, Handler handler) { handlers_[key] = std::move(handler); }

  void apply(const cv::FileNode& node) const {
    if (!node.isMap()) fail(path_.empty() ? "(top level)" : path_, "a map", node);
    for (const std::string& key : node.keys()) {
      const auto found = handlers_.find(key);
      const std::string where = path_.empty() ? key : path_ + "." + key;
      if (found == handlers_.end()) {
        std::string known;
        for (const auto& entry : handlers_) known += " " + entry.first;
        throw InputError(file_ + ": unknown key '" + where + "' (known here:" + known + ")");
      }
      found->second(node[key], where);
    }
  }

  [[noreturn]] void fail(const std::string& where, const std::string& expected,
                         const cv::FileNode& node) const {
    throw InputError(file_ + ": key '" + where + "' must be " + expected + ", got " +
                     typeName(node));
  }

  double number(const cv::FileNode& node, const std::string& where, double min = -1e300,
                double max = 1e300) const {
    if (!node.isInt() && !node.isReal()) fail(where, "a number", node);
    const double value = static_cast<double>(node);
    if (!std::isfinite(value) || value < min || value > max) {
      throw InputError(file_ + ": key '" + where + "' must be a number in [" + std::to_string(min) +
                       ", " + std::to_string(max) + "], got " + std::to_string(value));
    }
    return value;
  }

  long long integer(const cv::FileNode& node, const std::string& where, long long min,
                    long long max) const {
    if (!node.isInt()) fail(where, "an integer", node);
    const long long value = static_cast<int>(node);
    if (value < min || value > max) {
      throw InputError(file_ + ": key '" + where + "' must be an integer in [" +
                       std::to_string(min) + ", " + std::to_string(max) + "], got " +
                       std::to_string(value));
    }
    return value;
  }

  bool boolean(const cv::FileNode& node, const std::string& where) const {
    if (node.isInt()) {
      const int value = static_cast<int>(node);
      if (value == 0 || value == 1) return value == 1;
    }
    if (node.isString()) {
      const std::string text = static_cast<std::string>(node);
      if (text == "true") return true;
      if (text == "false") return false;
    }
    fail(where, "0, 1, true or false", node);
  }

  std::string text(const cv::FileNode& node, const std::string& where) const {
    if (!node.isString()) fail(where, "a string", node);
    return static_cast<std::string>(node);
  }

  std::vector<double> numbers(const cv::FileNode& node, const std::string& where,
                              std::size_t count) const {
    if (!node.isSeq() || node.size() != count) {
      fail(where, "a list of " + std::to_string(count) + " numbers", node);
    }
    std::vector<double> values;
    for (std::size_t i = 0; i < count; ++i) {
      values.push_back(number(node[static_cast<int>(i)], where + "[" + std::to_string(i) + "]"));
    }
    return values;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::string path_;
  std::map<std::string, Handler> handlers_;
};

// Binds a double field to a key of `section`.
void bindNumber(Section& section, const std::string& key, double& field, double min = -1e300,
                double max = 1e300) {
  section.on(key, [&section, &field, min, max](const cv::FileNode& node, const std::string& where) {
    field = section.number(node, where, min, max);
  });
}

// Binds a double field to a key, its range from the shared table (scenario_validation.h).
void bindRange(Section& section, const std::string& key, double& field,
               const detail::KeyRange& range) {
  bindNumber(section, key, field, range.min, range.max);
}

void bindInteger(Section& section, const std::string& key, int& field,
                 const detail::KeyRange& range) {
  section.on(key, [&section, &field, range](const cv::FileNode& node, const std::string& where) {
    field = static_cast<int>(section.integer(node, where, static_cast<long long>(range.min),
                                             static_cast<long long>(range.max)));
  });
}

// A list of maps, each read by `item` (which binds a fresh Section to a fresh element).
template <typename Element, typename Bind>
void bindList(Section& parent, const std::string& key, std::vector<Element>& field,
              const char* expected, Bind bindItem) {
  parent.on(key,
            [&parent, &field, expected, bindItem](const cv::FileNode& n, const std::string& w) {
              if (!n.isSeq() && !n.empty()) parent.fail(w, expected, n);
              std::vector<Element> items;
              for (int i = 0; i < static_cast<int>(n.size()); ++i) {
                Element element;
                Section section(parent.file(), w + "[" + std::to_string(i) + "]");
                bindItem(section, element);
                section.apply(n[i]);
                items.push_back(element);
              }
              field = items;
            });
}

void applyDefect(const Section& parent, const cv::FileNode& node, const std::string& where,
                 Defect& defect) {
  Section section(parent.file(), where);
  section.on("shape", [&](const cv::FileNode& n, const std::string& w) {
    defect.shape = shapeFromName(section.text(n, w), parent.file() + ": key '" + w + "'");
  });
  bindNumber(section, "axial_mm", defect.axialMm);
  bindNumber(section, "clock_deg", defect.clockDeg);
  bindNumber(section, "length_mm", defect.lengthMm, 0.0);
  bindNumber(section, "width_deg", defect.widthDeg, 0.0, 359.999);
  bindNumber(section, "edge_mm", defect.edgeMm, 1e-3);
  bindNumber(section, "peak_mm", defect.peakMm);
  section.apply(node);
}

// The keys of each section, bound to the fields they set. Every Section must outlive the apply()
// of the top level: the parent sections' handlers refer to their children.
void bindTopLevel(Section& top, ScenarioParams& params, const std::string& file,
                  const std::filesystem::path& folder) {
  top.on("name",
         [&](const cv::FileNode& n, const std::string& w) { params.name = top.text(n, w); });
  top.on("description",
         [&](const cv::FileNode& n, const std::string& w) { params.description = top.text(n, w); });
  top.on("seed", [&](const cv::FileNode& n, const std::string& w) {
    params.seed = static_cast<std::uint64_t>(top.integer(n, w, 0, 2147483647));
  });
  bindNumber(top, "fps", params.fps, 0.1, 10000.0);
  top.on("frames", [&](const cv::FileNode& n, const std::string& w) {
    params.frameCount = top.integer(n, w, 1, 1000000);
  });
  top.on("rig", [&](const cv::FileNode& n, const std::string& w) {
    const std::string name = top.text(n, w);
    try {
      params.rig = makeRig(name, nullptr);
    } catch (const InputError& error) {
      throw InputError(file + ": key '" + w + "': " + error.what());
    }
    params.rigName = name;
  });
  top.on("rig_file", [&](const cv::FileNode& n, const std::string& w) {
    std::filesystem::path rigPath = top.text(n, w);
    if (rigPath.is_relative()) rigPath = folder / rigPath;
    params.rig = io::loadRig(rigPath);
    params.rigName = "file";
  });
}

void bindLaser(Section& laser, LaserParams& laserParams, const std::string& file) {
  laser.on("plane", [&](const cv::FileNode& n, const std::string& w) {
    const std::vector<double> v = laser.numbers(n, w, 4);
    if (!(std::hypot(v[0], v[1], v[2]) > 1e-9)) {
      throw InputError(file + ": key '" + w + "' has a zero normal");
    }
    laserParams.planeInRig = geometry::Plane::fromCoefficients(v[0], v[1], v[2], v[3]);
  });
  laser.on("emitter_mm", [&](const cv::FileNode& n, const std::string& w) {
    const std::vector<double> v = laser.numbers(n, w, 3);
    laserParams.emitterInRigMm = Eigen::Vector3d(v[0], v[1], v[2]);
  });
  laser.on("write_plane_to_rig", [&](const cv::FileNode& n, const std::string& w) {
    laserParams.writePlaneToRig = laser.boolean(n, w);
  });
}

void bindCorrosion(Section& corrosion, PipeParams& pipe) {
  corrosion.on("pit_count", [&](const cv::FileNode& n, const std::string& w) {
    pipe.corrosion.pitCount = static_cast<int>(corrosion.integer(n, w, 0, 100000));
  });
  bindNumber(corrosion, "axial_from_mm", pipe.corrosion.axialFromMm);
  bindNumber(corrosion, "axial_to_mm", pipe.corrosion.axialToMm);
  bindNumber(corrosion, "depth_min_mm", pipe.corrosion.depthMinMm, 0.0);
  bindNumber(corrosion, "depth_max_mm", pipe.corrosion.depthMaxMm, 0.0);
  bindNumber(corrosion, "radius_min_mm", pipe.corrosion.radiusMinMm, 0.1);
  bindNumber(corrosion, "radius_max_mm", pipe.corrosion.radiusMaxMm, 0.1);
}

void bindLook(Section& look, PipeParams& pipe, const std::string& file) {
  look.on("base_bgr", [&](const cv::FileNode& n, const std::string& w) {
    const std::vector<double> v = look.numbers(n, w, 3);
    for (std::size_t i = 0; i < 3; ++i) {
      if (!(v[i] >= 0.0 && v[i] <= 255.0)) {
        throw InputError(file + ": key '" + w + "' values must be in [0, 255]");
      }
    }
    pipe.look.baseBgr = Eigen::Vector3d(v[0], v[1], v[2]);
  });
  bindNumber(look, "stain_amount", pipe.look.stainAmount, 0.0, 1.0);
  bindNumber(look, "rust_amount", pipe.look.rustAmount, 0.0, 1.0);
}

void bindPipe(Section& pipeSection, Section& corrosion, Section& look, PipeParams& pipe) {
  bindNumber(pipeSection, "nominal_diameter_mm", pipe.nominalDiameterMm, 1.0, 10000.0);
  bindNumber(pipeSection, "ovality_pct", pipe.ovalityPct, 0.0, 19.999);
  bindNumber(pipeSection, "ovality_axis_deg", pipe.ovalityAxisDeg);
  pipeSection.on("defects", [&](const cv::FileNode& n, const std::string& w) {
    if (!n.isSeq() && !n.empty()) pipeSection.fail(w, "a list of defect maps", n);
    std::vector<Defect> defects;
    for (int i = 0; i < static_cast<int>(n.size()); ++i) {
      Defect defect;
      applyDefect(pipeSection, n[i], w + "[" + std::to_string(i) + "]", defect);
      defects.push_back(defect);
    }
    pipe.defects = defects;
  });
  pipeSection.on("corrosion",
                 [&](const cv::FileNode& n, const std::string&) { corrosion.apply(n); });
  pipeSection.on("look", [&](const cv::FileNode& n, const std::string&) { look.apply(n); });
}

void bindMotion(Section& motion, MotionParams& m) {
  bindNumber(motion, "speed_mm_s", m.speedMmPerS, 1e-3, 10000.0);
  bindNumber(motion, "offset_right_mm", m.offsetRightMm);
  bindNumber(motion, "offset_down_mm", m.offsetDownMm);
  bindNumber(motion, "yaw_deg", m.yawDeg, -45.0, 45.0);
  bindNumber(motion, "pitch_deg", m.pitchDeg, -45.0, 45.0);
  bindNumber(motion, "roll_deg", m.rollDeg);
  bindNumber(motion, "yaw_drift_deg", m.yawDriftDeg, -45.0, 45.0);
  bindNumber(motion, "yaw_drift_period_mm", m.yawDriftPeriodMm, 1.0);
  bindNumber(motion, "pitch_drift_deg", m.pitchDriftDeg, -45.0, 45.0);
  bindNumber(motion, "pitch_drift_period_mm", m.pitchDriftPeriodMm, 1.0);
  bindNumber(motion, "roll_drift_deg", m.rollDriftDeg);
  bindNumber(motion, "roll_drift_period_mm", m.rollDriftPeriodMm, 1.0);
  bindNumber(motion, "slip_noise_mm_per_sqrt_m", m.slipNoiseMmPerSqrtM, 0.0);
  bindRange(motion, "side_slip_deg", m.sideSlipDeg, detail::kSideSlipDeg);
  bindRange(motion, "side_slip_period_mm", m.sideSlipPeriodMm, detail::kSideSlipPeriodMm);
  bindList(motion, "slip_stretches", m.slipStretches, "a list of {from_mm, to_mm, over_read}",
           [](Section& item, SlipStretch& stretch) {
             bindNumber(item, "from_mm", stretch.fromMm, 0.0, 1e7);
             bindNumber(item, "to_mm", stretch.toMm, 0.0, 1e7);
             bindRange(item, "over_read", stretch.overRead, detail::kOverRead);
           });
  bindList(motion, "stops", m.stops, "a list of {at_mm, duration_s}",
           [](Section& item, MotionStop& stop) {
             bindNumber(item, "at_mm", stop.atMm, 0.0, 1e7);
             bindRange(item, "duration_s", stop.durationS, detail::kStopDurationS);
           });
  bindList(motion, "reversals", m.reversals, "a list of {at_mm, back_mm}",
           [](Section& item, MotionReversal& reversal) {
             bindNumber(item, "at_mm", reversal.atMm, 0.0, 1e7);
             bindRange(item, "back_mm", reversal.backMm, detail::kReversalBackMm);
           });
  bindRange(motion, "vibration_mm", m.vibrationMm, detail::kVibrationMm);
  bindRange(motion, "vibration_deg", m.vibrationDeg, detail::kVibrationDeg);
  bindRange(motion, "vibration_hz", m.vibrationHz, detail::kVibrationHz);
}

void bindRing(Section& ring, RingParams& r) {
  bindList(ring, "sectors", r.sectors, "a list of {clock_from_deg, clock_to_deg, gain}",
           [](Section& item, RingSector& sector) {
             bindNumber(item, "clock_from_deg", sector.clockFromDeg, -3600.0, 3600.0);
             bindNumber(item, "clock_to_deg", sector.clockToDeg, -3600.0, 3600.0);
             bindRange(item, "gain", sector.gain, detail::kSectorGain);
           });
  bindInteger(ring, "sector_count", r.sectorCount, detail::kSectorCount);
  bindRange(ring, "sector_gain_min", r.sectorGainMin, detail::kSectorGainMin);
  bindRange(ring, "sector_gain_max", r.sectorGainMax, detail::kSectorGainMax);
  bindRange(ring, "sector_width_min_deg", r.sectorWidthMinDeg, detail::kSectorWidthMinDeg);
  bindRange(ring, "sector_width_max_deg", r.sectorWidthMaxDeg, detail::kSectorWidthMaxDeg);
  bindRange(ring, "sector_edge_deg", r.sectorEdgeDeg, detail::kSectorEdgeDeg);
}

void bindBloom(Section& bloom, BloomParams& b) {
  bloom.on("full_well_dn", [&bloom, &b](const cv::FileNode& n, const std::string& w) {
    const double value = bloom.number(n, w, 0.0, detail::kFullWellDn.max);
    if (value != 0.0 && value < detail::kFullWellDn.min) {
      throw InputError(bloom.file() + ": key '" + w + "' must be 0 (no blooming) or in [" +
                       std::to_string(detail::kFullWellDn.min) + ", " +
                       std::to_string(detail::kFullWellDn.max) + "], got " + std::to_string(value));
    }
    b.fullWellDn = value;
  });
  bindRange(bloom, "spill_fraction", b.spillFraction, detail::kSpillFraction);
  bindInteger(bloom, "max_spread_px", b.maxSpreadPx, detail::kMaxSpreadPx);
  bindRange(bloom, "halo_fraction", b.haloFraction, detail::kHaloFraction);
  bindRange(bloom, "halo_sigma_px", b.haloSigmaPx, detail::kHaloSigmaPx);
}

void bindSpeckle(Section& speckle, SpeckleParams& sp) {
  bindRange(speckle, "contrast", sp.contrast, detail::kSpeckleContrast);
  bindRange(speckle, "wavelength_nm", sp.wavelengthNm, detail::kWavelengthNm);
  bindRange(speckle, "f_number", sp.fNumber, detail::kFNumber);
  bindRange(speckle, "pixel_pitch_um", sp.pixelPitchUm, detail::kPixelPitchUm);
  bindRange(speckle, "decorrelation_mm", sp.decorrelationMm, detail::kDecorrelationMm);
}

void bindReflection(Section& reflection, ReflectionParams& r) {
  bindRange(reflection, "wall_reflectance", r.wallReflectance, detail::kWallReflectance);
  bindNumber(reflection, "wet_clock_from_deg", r.wetClockFromDeg, -3600.0, 3600.0);
  bindNumber(reflection, "wet_clock_to_deg", r.wetClockToDeg, -3600.0, 3600.0);
  reflection.on("water_mirror", [&reflection, &r](const cv::FileNode& n, const std::string& w) {
    r.waterMirror = reflection.boolean(n, w);
  });
  bindInteger(reflection, "glare_patch_count", r.glarePatchCount, detail::kGlarePatchCount);
  bindNumber(reflection, "glare_axial_from_mm", r.glareAxialFromMm, -1e7, 1e7);
  bindNumber(reflection, "glare_axial_to_mm", r.glareAxialToMm, -1e7, 1e7);
  bindRange(reflection, "glare_radius_min_mm", r.glareRadiusMinMm, detail::kGlareRadiusMm);
  bindRange(reflection, "glare_radius_max_mm", r.glareRadiusMaxMm, detail::kGlareRadiusMm);
  bindRange(reflection, "glare_film_reflectance", r.glareFilmReflectance, detail::kGlareFilm);
  bindRange(reflection, "glare_roughness_deg", r.glareRoughnessDeg, detail::kGlareRoughnessDeg);
}

void bindInvert(Section& invert, InvertParams& in, const std::string& file) {
  bindRange(invert, "water_laser_albedo", in.waterLaserAlbedo, detail::kWaterLaserAlbedo);
  bindInteger(invert, "debris_count", in.debrisCount, detail::kDebrisCount);
  bindNumber(invert, "debris_axial_from_mm", in.debrisAxialFromMm, -1e7, 1e7);
  bindNumber(invert, "debris_axial_to_mm", in.debrisAxialToMm, -1e7, 1e7);
  bindRange(invert, "debris_radius_min_mm", in.debrisRadiusMinMm, detail::kDebrisRadiusMm);
  bindRange(invert, "debris_radius_max_mm", in.debrisRadiusMaxMm, detail::kDebrisRadiusMm);
  bindRange(invert, "debris_spread_deg", in.debrisSpreadDeg, detail::kDebrisSpreadDeg);
  bindRange(invert, "debris_sunk_fraction", in.debrisSunkFraction, detail::kDebrisSunk);
  bindRange(invert, "debris_albedo", in.debrisAlbedo, detail::kDebrisAlbedo);
  invert.on("debris_bgr", [&invert, &in, file](const cv::FileNode& n, const std::string& w) {
    const std::vector<double> v = invert.numbers(n, w, 3);
    for (std::size_t i = 0; i < 3; ++i) {
      if (!(v[i] >= 0.0 && v[i] <= 255.0)) {
        throw InputError(file + ": key '" + w + "' values must be in [0, 255]");
      }
    }
    in.debrisBgr = Eigen::Vector3d(v[0], v[1], v[2]);
  });
}

void bindTiming(Section& timing, TimingParams& t) {
  bindRange(timing, "right_offset_ms", t.rightOffsetMs, detail::kRightOffsetMs);
  timing.on("rgb_fps", [&timing, &t](const cv::FileNode& n, const std::string& w) {
    const double value = timing.number(n, w, 0.0, detail::kRgbFps.max);
    if (value != 0.0 && value < detail::kRgbFps.min) {
      throw InputError(timing.file() + ": key '" + w +
                       "' must be 0 (with every frame set) or in [" +
                       std::to_string(detail::kRgbFps.min) + ", " +
                       std::to_string(detail::kRgbFps.max) + "], got " + std::to_string(value));
    }
    t.rgbFps = value;
  });
  bindNumber(timing, "rgb_offset_ms", t.rgbOffsetMs, 0.0, 2000.0);
}

void bindImaging(Section& imaging, ImagingParams& im) {
  bindNumber(imaging, "laser_sigma_mm", im.laserSigmaMm, 0.05, 50.0);
  bindNumber(imaging, "laser_peak_min_dn", im.laserPeakMinDn, 0.0, 10000.0);
  bindNumber(imaging, "laser_peak_max_dn", im.laserPeakMaxDn, 0.0, 10000.0);
  bindNumber(imaging, "ambient_dn", im.ambientDn, 0.0, 255.0);
  bindNumber(imaging, "black_level_dn", im.blackLevelDn, 0.0, 255.0);
  bindNumber(imaging, "texture_contrast", im.textureContrast, 0.0, 0.95);
  bindNumber(imaging, "laser_albedo_contrast", im.laserAlbedoContrast, 0.0, 0.95);
  bindNumber(imaging, "blur_sigma_px", im.blurSigmaPx, 0.0, 5.0);
  bindNumber(imaging, "read_noise_dn", im.readNoiseDn, 0.0, 100.0);
  bindNumber(imaging, "gain_dn_per_electron", im.gainDnPerElectron, 0.0, 100.0);
  imaging.on("supersample", [&](const cv::FileNode& n, const std::string& w) {
    im.supersample = static_cast<int>(imaging.integer(n, w, 1, 4));
  });
  imaging.on("render_rgb", [&](const cv::FileNode& n, const std::string& w) {
    im.renderRgb = imaging.boolean(n, w);
  });
  bindNumber(imaging, "lamp_dn", im.lampDn, 0.0, 10000.0);
  bindNumber(imaging, "rgb_blur_sigma_px", im.rgbBlurSigmaPx, 0.0, 5.0);
  bindNumber(imaging, "rgb_read_noise_dn", im.rgbReadNoiseDn, 0.0, 100.0);
  bindNumber(imaging, "rgb_gain_dn_per_electron", im.rgbGainDnPerElectron, 0.0, 100.0);
}

void bindHarsh(Section& harsh, HarshParams& h) {
  bindNumber(harsh, "water_depth_mm", h.waterDepthMm, 0.0);
  bindNumber(harsh, "ghost_relative_intensity", h.ghostRelativeIntensity, 0.0, 10.0);
  bindNumber(harsh, "ghost_offset_mm", h.ghostOffsetMm);
  bindNumber(harsh, "ghost_clock_from_deg", h.ghostClockFromDeg);
  bindNumber(harsh, "ghost_clock_to_deg", h.ghostClockToDeg);
  harsh.on("laser_off_frames", [&](const cv::FileNode& n, const std::string& w) {
    if (!n.isSeq() && !n.empty()) harsh.fail(w, "a list of frame indices", n);
    std::vector<std::int64_t> frames;
    for (int i = 0; i < static_cast<int>(n.size()); ++i) {
      frames.push_back(harsh.integer(n[i], w + "[" + std::to_string(i) + "]", 0, 2147483647));
    }
    h.laserOffFrames = frames;
  });
}

}  // namespace

void detail::readScenario(ScenarioParams& params, const cv::FileNode& root, const std::string& file,
                          const std::filesystem::path& folder) {
  Section top(file, "");
  Section laser(file, "laser");
  Section pipe(file, "pipe");
  Section corrosion(file, "pipe.corrosion");
  Section look(file, "pipe.look");
  Section motion(file, "motion");
  Section imaging(file, "imaging");
  Section harsh(file, "harsh");
  Section ring(file, "ring");
  Section bloom(file, "bloom");
  Section speckle(file, "speckle");
  Section reflection(file, "reflection");
  Section invert(file, "invert");
  Section timing(file, "timing");
  bindTopLevel(top, params, file, folder);
  bindLaser(laser, params.laser, file);
  bindCorrosion(corrosion, params.pipe);
  bindLook(look, params.pipe, file);
  bindPipe(pipe, corrosion, look, params.pipe);
  bindMotion(motion, params.motion);
  bindImaging(imaging, params.imaging);
  bindHarsh(harsh, params.harsh);
  bindRing(ring, params.ring);
  bindBloom(bloom, params.bloom);
  bindSpeckle(speckle, params.speckle);
  bindReflection(reflection, params.reflection);
  bindInvert(invert, params.invert, file);
  bindTiming(timing, params.timing);
  const std::pair<const char*, Section*> effects[] = {
      {"ring", &ring},     {"bloom", &bloom},  {"speckle", &speckle}, {"reflection", &reflection},
      {"invert", &invert}, {"timing", &timing}};
  for (const auto& [name, section] : effects) {
    top.on(name, [section](const cv::FileNode& n, const std::string&) { section->apply(n); });
  }
  top.on("laser", [&](const cv::FileNode& n, const std::string&) { laser.apply(n); });
  top.on("pipe", [&](const cv::FileNode& n, const std::string&) { pipe.apply(n); });
  top.on("motion", [&](const cv::FileNode& n, const std::string&) { motion.apply(n); });
  top.on("imaging", [&](const cv::FileNode& n, const std::string&) { imaging.apply(n); });
  top.on("harsh", [&](const cv::FileNode& n, const std::string&) { harsh.apply(n); });
  top.apply(root);
}

namespace {

void writeCrawlerEffects(cv::FileStorage& fs, const MotionParams& m) {
  fs << "side_slip_deg" << m.sideSlipDeg << "side_slip_period_mm" << m.sideSlipPeriodMm;
  fs << "slip_stretches"
     << "[";
  for (const SlipStretch& stretch : m.slipStretches) {
    fs << "{:"
       << "from_mm" << stretch.fromMm << "to_mm" << stretch.toMm << "over_read" << stretch.overRead
       << "}";
  }
  fs << "]"
     << "stops"
     << "[";
  for (const MotionStop& stop : m.stops) {
    fs << "{:"
       << "at_mm" << stop.atMm << "duration_s" << stop.durationS << "}";
  }
  fs << "]"
     << "reversals"
     << "[";
  for (const MotionReversal& reversal : m.reversals) {
    fs << "{:"
       << "at_mm" << reversal.atMm << "back_mm" << reversal.backMm << "}";
  }
  fs << "]";
  fs << "vibration_mm" << m.vibrationMm << "vibration_deg" << m.vibrationDeg << "vibration_hz"
     << m.vibrationHz;
}

void writeEffects(cv::FileStorage& fs, const ScenarioParams& p) {
  if (!(p.ring == RingParams{})) {
    const RingParams& r = p.ring;
    fs << "ring"
       << "{"
       << "sectors"
       << "[";
    for (const RingSector& sector : r.sectors) {
      fs << "{:"
         << "clock_from_deg" << sector.clockFromDeg << "clock_to_deg" << sector.clockToDeg << "gain"
         << sector.gain << "}";
    }
    fs << "]"
       << "sector_count" << r.sectorCount << "sector_gain_min" << r.sectorGainMin
       << "sector_gain_max" << r.sectorGainMax << "sector_width_min_deg" << r.sectorWidthMinDeg
       << "sector_width_max_deg" << r.sectorWidthMaxDeg << "sector_edge_deg" << r.sectorEdgeDeg
       << "}";
  }
  if (!(p.bloom == BloomParams{})) {
    const BloomParams& b = p.bloom;
    fs << "bloom"
       << "{"
       << "full_well_dn" << b.fullWellDn << "spill_fraction" << b.spillFraction << "max_spread_px"
       << b.maxSpreadPx << "halo_fraction" << b.haloFraction << "halo_sigma_px" << b.haloSigmaPx
       << "}";
  }
  if (!(p.speckle == SpeckleParams{})) {
    const SpeckleParams& sp = p.speckle;
    fs << "speckle"
       << "{"
       << "contrast" << sp.contrast << "wavelength_nm" << sp.wavelengthNm << "f_number"
       << sp.fNumber << "pixel_pitch_um" << sp.pixelPitchUm << "decorrelation_mm"
       << sp.decorrelationMm << "}";
  }
  if (!(p.reflection == ReflectionParams{})) {
    const ReflectionParams& r = p.reflection;
    fs << "reflection"
       << "{"
       << "wall_reflectance" << r.wallReflectance << "wet_clock_from_deg" << r.wetClockFromDeg
       << "wet_clock_to_deg" << r.wetClockToDeg << "water_mirror" << (r.waterMirror ? 1 : 0)
       << "glare_patch_count" << r.glarePatchCount << "glare_axial_from_mm" << r.glareAxialFromMm
       << "glare_axial_to_mm" << r.glareAxialToMm << "glare_radius_min_mm" << r.glareRadiusMinMm
       << "glare_radius_max_mm" << r.glareRadiusMaxMm << "glare_film_reflectance"
       << r.glareFilmReflectance << "glare_roughness_deg" << r.glareRoughnessDeg << "}";
  }
  if (!(p.invert == InvertParams{})) {
    const InvertParams& in = p.invert;
    fs << "invert"
       << "{"
       << "water_laser_albedo" << in.waterLaserAlbedo << "debris_count" << in.debrisCount
       << "debris_axial_from_mm" << in.debrisAxialFromMm << "debris_axial_to_mm"
       << in.debrisAxialToMm << "debris_radius_min_mm" << in.debrisRadiusMinMm
       << "debris_radius_max_mm" << in.debrisRadiusMaxMm << "debris_spread_deg"
       << in.debrisSpreadDeg << "debris_sunk_fraction" << in.debrisSunkFraction << "debris_albedo"
       << in.debrisAlbedo << "debris_bgr"
       << "[:" << in.debrisBgr.x() << in.debrisBgr.y() << in.debrisBgr.z() << "]"
       << "}";
  }
  if (!(p.timing == TimingParams{})) {
    const TimingParams& t = p.timing;
    fs << "timing"
       << "{"
       << "right_offset_ms" << t.rightOffsetMs << "rgb_fps" << t.rgbFps << "rgb_offset_ms"
       << t.rgbOffsetMs << "}";
  }
}

}  // namespace

void applyScenarioFile(ScenarioParams& params, const std::filesystem::path& path) {
  const std::string file = path.string();
  if (!std::filesystem::is_regular_file(path)) {
    throw InputError(file + ": scenario file not found");
  }
  cv::FileStorage storage;
  try {
    if (!storage.open(file, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML)) {
      throw InputError(file + ": cannot be read as OpenCV FileStorage YAML");
    }
  } catch (const cv::Exception& error) {
    throw InputError(file + ": not valid FileStorage YAML: " + error.msg);
  }
  ScenarioParams updated = params;
  try {
    detail::readScenario(updated, storage.root(), file, path.parent_path());
  } catch (const cv::Exception& error) {
    throw InputError(file + ": unreadable value: " + error.msg);
  }
  params = updated;
}

void saveScenarioFile(const ScenarioParams& params, const std::filesystem::path& path,
                      const std::string& rigFile) {
  cv::FileStorage storage;
  try {
    storage.open(path.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& error) {
    throw std::runtime_error(path.string() + ": cannot be written: " + error.msg);
  }
  if (!storage.isOpened()) throw std::runtime_error(path.string() + ": cannot be written");
  detail::writeScenario(storage, params, rigFile);
}

void detail::writeScenario(cv::FileStorage& fs, const ScenarioParams& p,
                           const std::string& rigFile) {
  fs << "name" << p.name << "description" << p.description;
  fs << "seed" << static_cast<int>(p.seed) << "fps" << p.fps << "frames"
     << static_cast<int>(p.frameCount);
  if (!rigFile.empty()) {
    fs << "rig_file" << rigFile;
  } else {
    fs << "rig" << p.rigName;
  }
  const geometry::Plane& plane = p.laser.planeInRig;
  fs << "laser"
     << "{";
  fs << "plane"
     << "[:" << plane.normal.x() << plane.normal.y() << plane.normal.z() << plane.offset << "]";
  fs << "emitter_mm"
     << "[:" << p.laser.emitterInRigMm.x() << p.laser.emitterInRigMm.y()
     << p.laser.emitterInRigMm.z() << "]";
  fs << "write_plane_to_rig" << (p.laser.writePlaneToRig ? 1 : 0) << "}";

  fs << "pipe"
     << "{";
  fs << "nominal_diameter_mm" << p.pipe.nominalDiameterMm << "ovality_pct" << p.pipe.ovalityPct
     << "ovality_axis_deg" << p.pipe.ovalityAxisDeg;
  fs << "defects"
     << "[";
  for (const Defect& d : p.pipe.defects) {
    fs << "{:"
       << "shape" << shapeName(d.shape) << "axial_mm" << d.axialMm << "clock_deg" << d.clockDeg
       << "length_mm" << d.lengthMm << "width_deg" << d.widthDeg << "edge_mm" << d.edgeMm
       << "peak_mm" << d.peakMm << "}";
  }
  fs << "]";
  const CorrosionParams& c = p.pipe.corrosion;
  fs << "corrosion"
     << "{"
     << "pit_count" << c.pitCount << "axial_from_mm" << c.axialFromMm << "axial_to_mm"
     << c.axialToMm << "depth_min_mm" << c.depthMinMm << "depth_max_mm" << c.depthMaxMm
     << "radius_min_mm" << c.radiusMinMm << "radius_max_mm" << c.radiusMaxMm << "}";
  fs << "look"
     << "{"
     << "base_bgr"
     << "[:" << p.pipe.look.baseBgr.x() << p.pipe.look.baseBgr.y() << p.pipe.look.baseBgr.z() << "]"
     << "stain_amount" << p.pipe.look.stainAmount << "rust_amount" << p.pipe.look.rustAmount << "}";
  fs << "}";

  const MotionParams& m = p.motion;
  fs << "motion"
     << "{"
     << "speed_mm_s" << m.speedMmPerS << "offset_right_mm" << m.offsetRightMm << "offset_down_mm"
     << m.offsetDownMm << "yaw_deg" << m.yawDeg << "pitch_deg" << m.pitchDeg << "roll_deg"
     << m.rollDeg << "yaw_drift_deg" << m.yawDriftDeg << "yaw_drift_period_mm" << m.yawDriftPeriodMm
     << "pitch_drift_deg" << m.pitchDriftDeg << "pitch_drift_period_mm" << m.pitchDriftPeriodMm
     << "roll_drift_deg" << m.rollDriftDeg << "roll_drift_period_mm" << m.rollDriftPeriodMm
     << "slip_noise_mm_per_sqrt_m" << m.slipNoiseMmPerSqrtM;
  // Keys beyond version 1 only where they are not the default, so that a version-1 scenario
  // writes the very same file as before they existed.
  if (hasCrawlerEffects(m)) writeCrawlerEffects(fs, m);
  fs << "}";

  const ImagingParams& im = p.imaging;
  fs << "imaging"
     << "{"
     << "laser_sigma_mm" << im.laserSigmaMm << "laser_peak_min_dn" << im.laserPeakMinDn
     << "laser_peak_max_dn" << im.laserPeakMaxDn << "ambient_dn" << im.ambientDn << "black_level_dn"
     << im.blackLevelDn << "texture_contrast" << im.textureContrast << "laser_albedo_contrast"
     << im.laserAlbedoContrast << "blur_sigma_px" << im.blurSigmaPx << "read_noise_dn"
     << im.readNoiseDn << "gain_dn_per_electron" << im.gainDnPerElectron << "supersample"
     << im.supersample << "render_rgb" << (im.renderRgb ? 1 : 0) << "lamp_dn" << im.lampDn
     << "rgb_blur_sigma_px" << im.rgbBlurSigmaPx << "rgb_read_noise_dn" << im.rgbReadNoiseDn
     << "rgb_gain_dn_per_electron" << im.rgbGainDnPerElectron << "}";

  const HarshParams& h = p.harsh;
  fs << "harsh"
     << "{"
     << "water_depth_mm" << h.waterDepthMm << "ghost_relative_intensity" << h.ghostRelativeIntensity
     << "ghost_offset_mm" << h.ghostOffsetMm << "ghost_clock_from_deg" << h.ghostClockFromDeg
     << "ghost_clock_to_deg" << h.ghostClockToDeg;
  fs << "laser_off_frames"
     << "[:";
  for (const std::int64_t frame : h.laserOffFrames) fs << static_cast<int>(frame);
  fs << "]"
     << "}";
  writeEffects(fs, p);
}

}  // namespace pipescan::sim
