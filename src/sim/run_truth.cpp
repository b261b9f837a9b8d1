#include "pipescan/sim/run_truth.h"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <opencv2/core.hpp>

#include "pipescan/common/input_error.h"
#include "pipescan/geometry/rigid_transform.h"
#include "run_truth_files.h"
#include "scenario_yaml.h"

namespace pipescan::sim {

namespace {

constexpr const char* kCsvHeader =
    "frame,t_ns,path_mm,encoder_counts,distance_mm,ring_axial_mm,yaw_deg,pitch_deg,roll_deg,"
    "x_mm,y_mm,z_mm,laser_on,mean_diameter_mm,mean_diameter_with_defects_mm";

double readNumber(const cv::FileNode& node, const std::string& file, const std::string& key) {
  if (!node.isInt() && !node.isReal()) {
    throw InputError(file + ": key '" + key + "' must be a number");
  }
  return static_cast<double>(node);
}

}  // namespace

namespace detail {

void writeTruthYaml(const std::filesystem::path& path, const ScenarioParams& params,
                    const PipeModel& pipe, const geometry::Plane& plane, double firstRingAxialMm) {
  cv::FileStorage fs;
  try {
    fs.open(path.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& error) {
    throw std::runtime_error(path.string() + ": cannot be written: " + error.msg);
  }
  if (!fs.isOpened()) throw std::runtime_error(path.string() + ": cannot be written");
  fs << "truth_version" << 1;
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
}

TruthCsvWriter::TruthCsvWriter(const std::filesystem::path& path) : path_(path), out_(path) {
  if (!out_) throw std::runtime_error(path.string() + ": cannot be written");
  out_ << kCsvHeader << '\n';
  out_.flush();
}

void TruthCsvWriter::write(const FrameTruth& t) {
  char line[1024];
  std::snprintf(line, sizeof line,
                "%lld,%lld,%.17g,%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%.17g,"
                "%.17g\n",
                static_cast<long long>(t.index), static_cast<long long>(t.timestampNs), t.pathMm,
                static_cast<long long>(t.encoderCounts), t.distanceMm, t.ringAxialMm, t.yawDeg,
                t.pitchDeg, t.rollDeg, t.pipeFromRig.translation.x(), t.pipeFromRig.translation.y(),
                t.pipeFromRig.translation.z(), t.laserOn ? 1 : 0, t.meanDiameterMm,
                t.meanDiameterWithDefectsMm);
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
  if (!root["truth_version"].isInt() || static_cast<int>(root["truth_version"]) != 1) {
    throw InputError(file + ": key 'truth_version' must be 1");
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

// One truth.csv row (row counts from 1 after the header).
FrameTruth parseTruthRow(const std::string& line, const std::string& csvFile, long row) {
  std::vector<double> values;
  std::stringstream cells(line);
  std::string cell;
  while (std::getline(cells, cell, ',')) {
    errno = 0;
    char* end = nullptr;
    const double value = std::strtod(cell.c_str(), &end);
    if (errno != 0 || end == cell.c_str() || *end != '\0') {
      throw InputError(csvFile + " row " + std::to_string(row) + ": '" + cell +
                       "' is not a number");
    }
    values.push_back(value);
  }
  if (values.size() != 15) {
    throw InputError(csvFile + " row " + std::to_string(row) + ": expected 15 columns, got " +
                     std::to_string(values.size()));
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
  return t;
}

// Every row of RUN/truth.csv.
std::vector<FrameTruth> readTruthCsv(const std::filesystem::path& csvPath) {
  std::ifstream csv(csvPath);
  if (!csv) throw InputError(csvPath.string() + ": not found");
  std::string line;
  if (!std::getline(csv, line) || line != kCsvHeader) {
    throw InputError(csvPath.string() + ": header must be '" + std::string(kCsvHeader) + "'");
  }
  std::vector<FrameTruth> frames;
  for (long row = 1; std::getline(csv, line); ++row) {
    if (line.empty()) continue;
    frames.push_back(parseTruthRow(line, csvPath.string(), row));
  }
  return frames;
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
  std::vector<FrameTruth> frames = readTruthCsv(runDirectory / "truth.csv");
  return RunTruth{params, std::move(pipe), std::move(frames), firstRing};
}

}  // namespace pipescan::sim
