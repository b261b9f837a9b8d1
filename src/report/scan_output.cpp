#include "pipescan/report/scan_output.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <system_error>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "pipescan/common/input_error.h"
#include "pipescan/report/atomic_file.h"
#include "pipescan/report/html_report.h"
#include "pipescan/report/profile_plot.h"
#include "pipescan/report/slip_table.h"
#include "pipescan/report/table_files.h"

namespace pipescan::report {

namespace {

constexpr const char* kProfilesScratch = ".pipescan-profiles.csv.part";
constexpr const char* kVerticesScratch = ".pipescan-map-vertices.bin";
constexpr const char* kFacesScratch = ".pipescan-map-faces.bin";

constexpr std::array<const char*, 8> kOutputFiles = {kProfilesFile,    kDefectsFile, kMapFile,
                                                     kSummaryFile,     kHeatmapFile, kTextureFile,
                                                     kProfilePlotFile, kReportFile};

std::filesystem::path preparedDirectory(std::filesystem::path directory, bool overwrite) {
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error || !std::filesystem::is_directory(directory)) {
    throw std::runtime_error("cannot create the output directory " + directory.string() +
                             (error ? ": " + error.message() : ""));
  }
  for (const char* name : kOutputFiles) {
    const std::filesystem::path file = directory / name;
    if (!std::filesystem::exists(file)) continue;
    if (!overwrite) {
      throw InputError(file.string() +
                       " exists: write into an empty directory or allow overwriting");
    }
    std::filesystem::remove(file, error);
    if (error) throw std::runtime_error("cannot remove " + file.string() + ": " + error.message());
  }
  return directory;
}

std::string encodePng(const cv::Mat& image, const std::filesystem::path& path) {
  std::vector<unsigned char> bytes;
  try {
    if (!cv::imencode(".png", image, bytes)) throw std::runtime_error("imencode failed");
  } catch (const std::exception& error) {
    throw std::runtime_error("cannot encode " + path.string() + ": " + error.what());
  }
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace

ScanOutput::ScanOutput(std::filesystem::path outDirectory, ScanOutputOptions options)
    : options_(std::move(options)),
      deviationMap_(options_.map),
      mesher_(options_.mesh),
      series_(options_.profileBinMm, options_.profileMaxBins),
      directory_(preparedDirectory(std::move(outDirectory), options_.overwrite)),
      profilesScratch_(directory_ / kProfilesScratch),
      ply_(directory_ / kVerticesScratch, directory_ / kFacesScratch) {
  profiles_.open(profilesScratch_, std::ios::binary | std::ios::trunc);
  if (!profiles_)
    throw std::runtime_error("cannot create the scratch file " + profilesScratch_.string());
  profiles_ << kProfilesCsvHeader << '\n';
  row_.reserve(256);
}

ScanOutput::~ScanOutput() {
  profiles_.close();
  std::error_code ignored;
  std::filesystem::remove(profilesScratch_, ignored);
}

void ScanOutput::addRing(const profile::RingScan& ring) {
  if (finished_) return;
  row_.clear();
  appendProfileCsvRow(row_, ring, warnings_);
  profiles_.write(row_.data(), static_cast<std::streamsize>(row_.size()));
  if (!profiles_)
    throw std::runtime_error("cannot write " + profilesScratch_.string() + " (disk full?)");
  metrics_.addRing(ring, map::computeRingMetrics(ring, options_.nominalDiameterMm));
  series_.addRing(ring);
  deviationMap_.addRing(ring);
  if (mesher_.addRing(ring)) ply_.append(mesher_.ringVertices(), mesher_.ringFaces());
}

void ScanOutput::writeSnapshot(const RunStats& stats, MapSnapshot map) {
  if (finished_) return;
  writeAll(deviationMap_.finishedCopy(), stats, false, map == MapSnapshot::Write);
}

void ScanOutput::finish(const RunStats& stats) {
  if (finished_) return;
  deviationMap_.finish();
  writeAll(deviationMap_, stats, true, true);
  finished_ = true;
}

const std::vector<map::Defect>& ScanOutput::defects() const {
  static const std::vector<map::Defect> kNone;
  return finished_ ? deviationMap_.defects() : kNone;
}

std::size_t ScanOutput::memoryBytes() const {
  return deviationMap_.memoryBytes() + series_.memoryBytes() + row_.capacity() +
         (mesher_.ringVertices().capacity() * sizeof(map::MeshVertex)) +
         (mesher_.ringFaces().capacity() * sizeof(map::MeshFace));
}

void ScanOutput::writeAll(const map::DeviationMap& map, const RunStats& stats, bool complete,
                          bool writeMap) {
  profiles_.flush();
  if (!profiles_) throw std::runtime_error("cannot flush " + profilesScratch_.string());
  copyFileAtomically(profilesScratch_, directory_ / kProfilesFile);
  const std::vector<map::Defect>& defects = map.defects();
  writeFileAtomically(directory_ / kDefectsFile, defectsCsv(defects, warnings_));
  writeFileAtomically(directory_ / kSlipFile, slipCsv(slipStretches_, warnings_));
  if (writeMap) ply_.write(directory_ / kMapFile);

  RunSummary summary;
  summary.stats = stats;
  if (summary.stats.frames <= 0) summary.stats.frames = metrics_.rings();
  summary.complete = complete;
  summary.rings = metrics_.rings();
  summary.validRings = metrics_.validRings();
  summary.nominalDiameterMm = options_.nominalDiameterMm;
  summary.meanDiameterMm = metrics_.meanDiameterMm();
  summary.minDiameterMm = metrics_.minDiameterMm();
  summary.maxDiameterMm = metrics_.maxDiameterMm();
  summary.maxOvalityPct = metrics_.maxOvalityPct();
  summary.meanOvalityPct = metrics_.meanOvalityPct();
  summary.meanCoveragePct = metrics_.meanCoveragePct();
  summary.minAreaMm2 = metrics_.minAreaMm2();
  summary.meanAreaMm2 = metrics_.meanAreaMm2();
  summary.maxCapacityLossPct = metrics_.maxCapacityLossPct();
  summary.meanCapacityLossPct = metrics_.meanCapacityLossPct();
  summary.startDistanceMm = metrics_.minDistanceMm();
  summary.endDistanceMm = metrics_.maxDistanceMm();
  summary.defects = static_cast<std::int64_t>(defects.size());
  summary.slipStretches = slipStretches_;
  for (const map::Defect& defect : defects) {
    if (defect.kind == map::DefectKind::Cavity) {
      ++summary.cavities;
      summary.deepestCavityMm = std::max(summary.deepestCavityMm.value_or(0.0), defect.peakMm);
    } else {
      ++summary.protrusions;
      summary.largestProtrusionMm =
          std::min(summary.largestProtrusionMm.value_or(0.0), defect.peakMm);
    }
  }
  summary.defectsDropped = map.defectsDropped();
  const map::DeviationMapOptions& mapOptions = map.options();
  summary.clockBinDeg = mapOptions.clockBinDeg;
  summary.rowMm = mapOptions.rowMm;
  summary.thresholdMm = mapOptions.defects.thresholdMm;
  summary.extentThresholdMm = mapOptions.defects.extentThresholdMm;
  summary.minAreaMm2Threshold = mapOptions.defects.minAreaMm2;
  summary.shapeHarmonics = mapOptions.filter.shapeHarmonics;
  summary.mapVertices = ply_.vertexCount();
  summary.mapFaces = ply_.faceCount();
  summary.pointsBinned = map.pointsBinned();
  summary.spikesRejected = map.spikesRejected();
  summary.pointsLate = map.pointsLate();
  summary.pointsLowQuality = map.pointsLowQuality();
  summary.minPointQuality = mapOptions.minPointQuality;

  ReportImages images;
  const std::filesystem::path heatmapPath = directory_ / kHeatmapFile;
  images.heatmapPng = encodePng(
      renderHeatmap(map.overview(), defects, mapOptions.defects.thresholdMm, options_.images),
      heatmapPath);
  writeFileAtomically(heatmapPath, images.heatmapPng);
  const std::filesystem::path texturePath = directory_ / kTextureFile;
  images.texturePng = encodePng(renderTexture(map.overview(), options_.images), texturePath);
  writeFileAtomically(texturePath, images.texturePng);
  const std::filesystem::path profilePath = directory_ / kProfilePlotFile;
  images.profilePng =
      encodePng(renderProfilePlot(series_.bins(), options_.nominalDiameterMm), profilePath);
  writeFileAtomically(profilePath, images.profilePng);
  writeFileAtomically(directory_ / kReportFile,
                      reportHtml(options_.title, summary, defects, images, warnings_));
  // Last, so that a complete summary means every other file is complete too.
  writeFileAtomically(directory_ / kSummaryFile, summaryJson(summary, warnings_));
  lastSummary_ = summary;
}

}  // namespace pipescan::report
