#include "pipescan/sim/run_truth.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include <opencv2/core.hpp>

#include "crawler_clock.h"
#include "pipescan/common/input_error.h"
#include "pipescan/geometry/rigid_transform.h"
#include "pipescan/sim/scenario.h"
#include "run_truth_files.h"
#include "scenario_yaml.h"

namespace pipescan::sim {

namespace {

constexpr const char* kCsvHeader =
    "frame,t_ns,path_mm,encoder_counts,distance_mm,ring_axial_mm,yaw_deg,pitch_deg,roll_deg,"
    "x_mm,y_mm,z_mm,laser_on,mean_diameter_mm,mean_diameter_with_defects_mm";
// truth_version 2 appends the crawler's motion and each camera's own exposure.
constexpr const char* kCsvExtendedColumns =
    ",speed_mm_s,side_slip_deg,over_read,right_t_ns,right_x_mm,right_y_mm,right_z_mm,"
    "right_yaw_deg,right_pitch_deg,right_roll_deg,rgb_frame,rgb_t_ns,rgb_x_mm,rgb_y_mm,rgb_z_mm,"
    "rgb_yaw_deg,rgb_pitch_deg,rgb_roll_deg";
constexpr std::size_t kCsvColumns = 15;
constexpr std::size_t kCsvExtendedCount = 18;

double readNumber(const cv::FileNode& node, const std::string& file, const std::string& key) {
  if (!node.isInt() && !node.isReal()) {
    throw InputError(file + ": key '" + key + "' must be a number");
  }
  return static_cast<double>(node);
}

// truth_version 2: what the extended effects drew from the seed and did.
void writeTruthEffects(cv::FileStorage& fs, const Simulator& simulator) {
  const ScenarioParams& params = simulator.params();
  // The ring's brightness: every sector (drawn ones included) and the projector's peak profile
  // every degree of rig clock about the emitter.
  fs << "ring_sectors"
     << "[";
  for (const RingSector& sector : simulator.ringSectors()) {
    fs << "{:"
       << "clock_from_deg" << sector.clockFromDeg << "clock_to_deg" << sector.clockToDeg << "gain"
       << sector.gain << "}";
  }
  fs << "]";
  fs << "ring_peak_dn"
     << "[:";
  for (int degree = 0; degree < 360; ++degree) fs << simulator.laserProfileDn(degree);
  fs << "]";
  fs << "speckle_grain_px" << simulator.speckleGrainPx();
  fs << "debris"
     << "[";
  for (const DebrisStone& stone : simulator.debris()) {
    fs << "{:"
       << "clock_deg" << stone.clockDeg << "axial_mm" << stone.centreMm.z() << "radius_mm"
       << stone.radiusMm << "centre_mm"
       << "[:" << stone.centreMm.x() << stone.centreMm.y() << stone.centreMm.z() << "]"
       << "}";
  }
  fs << "]";
  fs << "glare_patches"
     << "[";
  for (const GlarePatch& patch : simulator.glarePatches()) {
    fs << "{:"
       << "clock_deg" << patch.clockDeg << "axial_mm" << patch.axialMm << "radius_mm"
       << patch.radiusMm << "}";
  }
  fs << "]";
  // The slip stretches in true path length (path_mm), with the standard slip ratio
  // 1 - true / encoder distance.
  fs << "slip_stretches"
     << "[";
  for (const SlipStretch& stretch : params.motion.slipStretches) {
    fs << "{:"
       << "from_path_mm" << stretch.fromMm << "to_path_mm" << stretch.toMm << "over_read"
       << stretch.overRead << "slip_ratio" << stretch.overRead / (1.0 + stretch.overRead) << "}";
  }
  fs << "]";
  fs << "motion_events"
     << "[";
  for (const MotionEventTruth& event : simulator.motionEvents()) {
    fs << "{:"
       << "kind" << (event.reversal ? "reversal" : "stop") << "from_t_ns"
       << static_cast<double>(event.fromNs) << "to_t_ns" << static_cast<double>(event.toNs)
       << "at_path_mm" << event.atPathMm << "back_mm" << event.backMm << "}";
  }
  fs << "]";
}

}  // namespace

namespace detail {

void writeTruthYaml(const std::filesystem::path& path, const Simulator& simulator,
                    double firstRingAxialMm) {
  const ScenarioParams& params = simulator.params();
  const PipeModel& pipe = simulator.pipe();
  const geometry::Plane& plane = simulator.truePlaneInRig();
  const bool extended = hasExtendedEffects(params);
  cv::FileStorage fs;
  try {
    fs.open(path.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& error) {
    throw std::runtime_error(path.string() + ": cannot be written: " + error.msg);
  }
  if (!fs.isOpened()) throw std::runtime_error(path.string() + ": cannot be written");
  fs << "truth_version" << (extended ? 2 : 1);
  fs << "scenario"
     << "{";
  writeScenario(fs, params, "rig.yaml");
  fs << "}";
  fs << "true_laser_plane"
     << "[:" << plane.normal.x() << plane.normal.y() << plane.normal.z() << plane.offset << "]";
  fs << "rig_has_laser_plane" << (params.laser.writePlaneToRig ? 1 : 0);
  fs << "first_ring_axial_mm" << firstRingAxialMm;
  fs << "nominal_diameter_mm" << pipe.nominalDiameterMm() << "semi_major_mm" << pipe.semiMajorMm()
     << "semi_minor_mm" << pipe.semiMinorMm() << "ovality_pct" << pipe.ovalityPct()
     << "ovality_axis_deg" << pipe.ovalityAxisDeg();
  fs << "water_depth_mm" << pipe.waterDepthMm();
  if (const auto water = pipe.waterSurfaceYMm()) fs << "water_surface_y_mm" << *water;
  fs << "defects"
     << "[";
  for (std::size_t i = 0; i < pipe.defects().size(); ++i) {
    const Defect& d = pipe.defects()[i];
    const DefectExtent e = pipe.extent(i);
    fs << "{:"
       << "id" << static_cast<int>(i) << "kind" << d.kindName() << "shape" << shapeName(d.shape)
       << "axial_mm" << d.axialMm << "clock_deg" << d.clockDeg << "length_mm" << d.lengthMm
       << "width_deg" << d.widthDeg << "edge_mm" << d.edgeMm << "peak_mm" << d.peakMm
       << "start_z_mm" << e.startMm << "end_z_mm" << e.endMm << "start_distance_mm"
       << e.startMm - firstRingAxialMm << "end_distance_mm" << e.endMm - firstRingAxialMm
       << "clock_from_deg" << e.clockFromDeg << "clock_to_deg" << e.clockToDeg << "}";
  }
  fs << "]";
  fs << "laser_off_frames"
     << "[:";
  for (const std::int64_t frame : params.harsh.laserOffFrames) fs << static_cast<int>(frame);
  fs << "]";
  if (extended) writeTruthEffects(fs, simulator);
}

TruthCsvWriter::TruthCsvWriter(const std::filesystem::path& path, bool extended)
    : path_(path), out_(path), extended_(extended) {
  if (!out_) throw std::runtime_error(path.string() + ": cannot be written");
  out_ << kCsvHeader;
  if (extended_) out_ << kCsvExtendedColumns;
  out_ << '\n';
  out_.flush();
}

void TruthCsvWriter::write(const FrameTruth& t) {
  char line[2048];
  std::snprintf(line, sizeof line,
                "%lld,%lld,%.17g,%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%.17g,"
                "%.17g\n",
                static_cast<long long>(t.index), static_cast<long long>(t.timestampNs), t.pathMm,
                static_cast<long long>(t.encoderCounts), t.distanceMm, t.ringAxialMm, t.yawDeg,
                t.pitchDeg, t.rollDeg, t.pipeFromRig.translation.x(), t.pipeFromRig.translation.y(),
                t.pipeFromRig.translation.z(), t.laserOn ? 1 : 0, t.meanDiameterMm,
                t.meanDiameterWithDefectsMm);
  if (extended_) {
    // The line end of the version-1 columns gives way to the extended ones.
    std::size_t length = std::strlen(line);
    line[--length] = '\0';
    const Attitude right = attitudeOf(t.pipeFromRigAtRight.rotation);
    const Eigen::Vector3d& rightAt = t.pipeFromRigAtRight.translation;
    length += static_cast<std::size_t>(std::snprintf(
        line + length, sizeof line - length,
        ",%.17g,%.17g,%.17g,%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,", t.speedMmPerS,
        t.sideSlipDeg, t.overRead, static_cast<long long>(t.rightTimestampNs), rightAt.x(),
        rightAt.y(), rightAt.z(), right.yawDeg, right.pitchDeg, right.rollDeg));
    if (t.rgbFresh) {
      const Attitude rgb = attitudeOf(t.pipeFromRigAtRgb.rotation);
      const Eigen::Vector3d& rgbAt = t.pipeFromRigAtRgb.translation;
      std::snprintf(line + length, sizeof line - length,
                    "%lld,%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                    static_cast<long long>(t.rgbFrame), static_cast<long long>(t.rgbTimestampNs),
                    rgbAt.x(), rgbAt.y(), rgbAt.z(), rgb.yawDeg, rgb.pitchDeg, rgb.rollDeg);
    } else {
      std::snprintf(line + length, sizeof line - length, ",,,,,,,\n");
    }
  }
  out_ << line;
  out_.flush();
  if (!out_) throw std::runtime_error(path_.string() + ": write failed");
}

}  // namespace detail

namespace {

// Opens RUN/truth.yaml for reading; InputError naming it when it is missing or unreadable.
cv::FileStorage openTruthYaml(const std::filesystem::path& yamlPath) {
  const std::string file = yamlPath.string();
  if (!std::filesystem::is_regular_file(yamlPath)) {
    throw InputError(file + ": not found (is this a simulated RUN?)");
  }
  cv::FileStorage fs;
  try {
    fs.open(file, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& error) {
    throw InputError(file + ": not valid FileStorage YAML: " + error.msg);
  }
  if (!fs.isOpened()) throw InputError(file + ": cannot be read");
  return fs;
}

// The scenario of truth.yaml with its true laser plane (rig.yaml may not carry it).
ScenarioParams readTruthScenario(const cv::FileNode& root, const std::string& file,
                                 const std::filesystem::path& runDirectory) {
  const int version = root["truth_version"].isInt() ? static_cast<int>(root["truth_version"]) : 0;
  if (version != 1 && version != 2) {
    throw InputError(file + ": key 'truth_version' must be 1 or 2");
  }
  ScenarioParams params;
  try {
    detail::readScenario(params, root["scenario"], file, runDirectory);
  } catch (const cv::Exception& error) {
    throw InputError(file + ": unreadable scenario: " + error.msg);
  }
  const cv::FileNode planeNode = root["true_laser_plane"];
  if (!planeNode.isSeq() || planeNode.size() != 4) {
    throw InputError(file + ": key 'true_laser_plane' must be a list of 4 numbers");
  }
  params.laser.planeInRig =
      geometry::Plane::fromCoefficients(readNumber(planeNode[0], file, "true_laser_plane"),
                                        readNumber(planeNode[1], file, "true_laser_plane"),
                                        readNumber(planeNode[2], file, "true_laser_plane"),
                                        readNumber(planeNode[3], file, "true_laser_plane"));
  params.rig.laserPlane.reset();
  if (params.laser.writePlaneToRig) params.rig.laserPlane = params.laser.planeInRig;
  return params;
}

// Every defect of truth.yaml, generated pits included.
std::vector<Defect> readTruthDefects(const cv::FileNode& root, const std::string& file) {
  std::vector<Defect> defects;
  const cv::FileNode defectNodes = root["defects"];
  if (!defectNodes.isSeq() && !defectNodes.empty()) {
    throw InputError(file + ": key 'defects' must be a list");
  }
  for (int i = 0; i < static_cast<int>(defectNodes.size()); ++i) {
    const cv::FileNode node = defectNodes[i];
    const std::string where = "defects[" + std::to_string(i) + "]";
    Defect d;
    if (!node["shape"].isString()) throw InputError(file + ": key '" + where + ".shape' missing");
    d.shape = shapeFromName(static_cast<std::string>(node["shape"]), file + ": " + where);
    d.axialMm = readNumber(node["axial_mm"], file, where + ".axial_mm");
    d.clockDeg = readNumber(node["clock_deg"], file, where + ".clock_deg");
    d.lengthMm = readNumber(node["length_mm"], file, where + ".length_mm");
    d.widthDeg = readNumber(node["width_deg"], file, where + ".width_deg");
    d.edgeMm = readNumber(node["edge_mm"], file, where + ".edge_mm");
    d.peakMm = readNumber(node["peak_mm"], file, where + ".peak_mm");
    defects.push_back(d);
  }
  return defects;
}

// One truth.csv row (row counts from 1 after the header); `extended`: the version-2 columns,
// whose colour cells are empty in sets without a colour image.
FrameTruth parseTruthRow(const std::string& line, const std::string& csvFile, long row,
                         bool extended) {
  std::vector<double> values;
  std::vector<bool> present;
  std::size_t start = 0;
  while (start <= line.size()) {
    const std::size_t comma = std::min(line.find(',', start), line.size());
    const std::string cell = line.substr(start, comma - start);
    start = comma + 1;
    present.push_back(!cell.empty());
    if (cell.empty()) {
      values.push_back(0.0);
      continue;
    }
    errno = 0;
    char* end = nullptr;
    const double value = std::strtod(cell.c_str(), &end);
    if (errno != 0 || end == cell.c_str() || *end != '\0') {
      throw InputError(csvFile + " row " + std::to_string(row) + ": '" + cell +
                       "' is not a number");
    }
    values.push_back(value);
  }
  const std::size_t columns = kCsvColumns + (extended ? kCsvExtendedCount : 0);
  if (values.size() != columns) {
    throw InputError(csvFile + " row " + std::to_string(row) + ": expected " +
                     std::to_string(columns) + " columns, got " + std::to_string(values.size()));
  }
  // Every cell is required but the colour exposure's (the last 8, empty together).
  const std::size_t required = extended ? columns - 8 : columns;
  for (std::size_t i = 0; i < required; ++i) {
    if (!present[i]) {
      throw InputError(csvFile + " row " + std::to_string(row) + ": column " +
                       std::to_string(i + 1) + " is empty");
    }
  }
  FrameTruth t;
  t.index = static_cast<std::int64_t>(values[0]);
  t.timestampNs = static_cast<std::int64_t>(values[1]);
  t.pathMm = values[2];
  t.encoderCounts = static_cast<std::int64_t>(values[3]);
  t.distanceMm = values[4];
  t.ringAxialMm = values[5];
  t.yawDeg = values[6];
  t.pitchDeg = values[7];
  t.rollDeg = values[8];
  t.pipeFromRig.rotation = geometry::rotationFromYawPitchRoll(t.yawDeg, t.pitchDeg, t.rollDeg);
  t.pipeFromRig.translation = Eigen::Vector3d(values[9], values[10], values[11]);
  t.laserOn = values[12] != 0.0;
  t.meanDiameterMm = values[13];
  t.meanDiameterWithDefectsMm = values[14];
  t.pipeFromRigAtRight = t.pipeFromRig;
  t.rightTimestampNs = t.timestampNs;
  t.rgbFrame = t.index;
  t.rgbTimestampNs = t.timestampNs;
  t.pipeFromRigAtRgb = t.pipeFromRig;
  if (!extended) return t;
  const auto pose = [&values](std::size_t at) {
    geometry::RigidTransform p;
    p.translation = Eigen::Vector3d(values[at], values[at + 1], values[at + 2]);
    p.rotation = geometry::rotationFromYawPitchRoll(values[at + 3], values[at + 4], values[at + 5]);
    return p;
  };
  t.speedMmPerS = values[15];
  t.sideSlipDeg = values[16];
  t.overRead = values[17];
  t.rightTimestampNs = static_cast<std::int64_t>(values[18]);
  t.pipeFromRigAtRight = pose(19);
  t.rgbFresh = present[25];
  if (t.rgbFresh) {
    t.rgbFrame = static_cast<std::int64_t>(values[25]);
    t.rgbTimestampNs = static_cast<std::int64_t>(values[26]);
    t.pipeFromRigAtRgb = pose(27);
  }
  return t;
}

// Every row of RUN/truth.csv (`extended`: truth_version 2).
std::vector<FrameTruth> readTruthCsv(const std::filesystem::path& csvPath, bool extended) {
  std::ifstream csv(csvPath);
  if (!csv) throw InputError(csvPath.string() + ": not found");
  std::string line;
  const std::string header =
      std::string(kCsvHeader) + (extended ? std::string(kCsvExtendedColumns) : std::string());
  if (!std::getline(csv, line) || line != header) {
    throw InputError(csvPath.string() + ": header must be '" + header + "'");
  }
  std::vector<FrameTruth> frames;
  for (long row = 1; std::getline(csv, line); ++row) {
    if (line.empty()) continue;
    frames.push_back(parseTruthRow(line, csvPath.string(), row, extended));
  }
  return frames;
}

// truth.yaml's `motion_events` (version 2).
std::vector<MotionEventTruth> readMotionEvents(const cv::FileNode& root, const std::string& file) {
  std::vector<MotionEventTruth> events;
  const cv::FileNode nodes = root["motion_events"];
  for (int i = 0; i < static_cast<int>(nodes.size()); ++i) {
    const cv::FileNode node = nodes[i];
    const std::string where = "motion_events[" + std::to_string(i) + "]";
    MotionEventTruth event;
    event.reversal = static_cast<std::string>(node["kind"]) == "reversal";
    event.fromNs = static_cast<std::int64_t>(readNumber(node["from_t_ns"], file, where));
    event.toNs = static_cast<std::int64_t>(readNumber(node["to_t_ns"], file, where));
    event.atPathMm = readNumber(node["at_path_mm"], file, where + ".at_path_mm");
    event.backMm = readNumber(node["back_mm"], file, where + ".back_mm");
    events.push_back(event);
  }
  return events;
}

}  // namespace

RunTruth loadTruth(const std::filesystem::path& runDirectory) {
  const std::filesystem::path yamlPath = runDirectory / "truth.yaml";
  const std::string file = yamlPath.string();
  const cv::FileStorage fs = openTruthYaml(yamlPath);
  const cv::FileNode root = fs.root();
  const ScenarioParams params = readTruthScenario(root, file, runDirectory);
  PipeModel pipe(params.pipe.nominalDiameterMm, params.pipe.ovalityPct, params.pipe.ovalityAxisDeg,
                 readTruthDefects(root, file), params.harsh.waterDepthMm);
  const double firstRing = readNumber(root["first_ring_axial_mm"], file, "first_ring_axial_mm");
  const int version = static_cast<int>(root["truth_version"]);
  std::vector<FrameTruth> frames = readTruthCsv(runDirectory / "truth.csv", version == 2);
  RunTruth truth{params, std::move(pipe), std::move(frames), firstRing, version, {}};
  if (version == 2) truth.motionEvents = readMotionEvents(root, file);
  return truth;
}

}  // namespace pipescan::sim
