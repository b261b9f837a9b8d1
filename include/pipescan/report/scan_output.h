#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "pipescan/map/deviation_map.h"
#include "pipescan/map/profile_series.h"
#include "pipescan/map/ring_mesher.h"
#include "pipescan/map/run_metrics.h"
#include "pipescan/profile/ring_scan.h"
#include "pipescan/report/map_images.h"
#include "pipescan/report/ply_mesh_file.h"
#include "pipescan/report/run_summary.h"

namespace pipescan::report {

/// The files of an OUT directory (FORMAT.md and docs/outputs.md).
inline constexpr const char* kProfilesFile = "profiles.csv";
inline constexpr const char* kDefectsFile = "defects.csv";
inline constexpr const char* kMapFile = "map.ply";
inline constexpr const char* kSummaryFile = "summary.json";
inline constexpr const char* kHeatmapFile = "heatmap.png";
inline constexpr const char* kTextureFile = "texture.png";
inline constexpr const char* kProfilePlotFile = "profile.png";
inline constexpr const char* kReportFile = "report.html";
inline constexpr const char* kSlipFile = "slip.csv";

/// How a processed scan is written. Plain value type; validated by ScanOutput's constructor.
struct ScanOutputOptions {
  map::DeviationMapOptions map;
  map::MeshOptions mesh;
  MapImageOptions images;
  std::optional<double> nominalDiameterMm;  ///< From rig.yaml when known (capacity loss).
  std::string title = "Pipe inspection report";
  /// Existing output files in the directory are replaced (otherwise they are refused).
  bool overwrite = false;
  double profileBinMm = 1.0;  ///< Initial stretch length of profile.png's series.
  int profileMaxBins = 4096;
};

/// The writer of an OUT directory, shared by `pipescan process` and the surface station: rings
/// go in one by one (addRing), and every file of the directory comes out from what has arrived
/// so far (writeSnapshot, called periodically by the station) or at the end (finish).
///
/// Memory stays bounded on a run of any length: profiles.csv rows and the mesh stream to scratch
/// files in the directory (".pipescan-*"), the deviation field keeps a bounded window, overview
/// and series (map::DeviationMap, map::ProfileSeries). Every file is written to a temporary name
/// and renamed into place, so an interrupted writer leaves each file either as it was or
/// complete; summary.json is written last and says whether the run is complete. A number that
/// cannot be written (NaN, infinite) is written as the file's "unknown" and named on stderr
/// once per file and column for the whole run (NumberWarnings).
/// Not real-time (it writes files); bound to one thread.
class ScanOutput {
 public:
  /// Creates `outDirectory` if needed. Throws InputError naming the option when `options` is
  /// out of range, InputError naming the file when an output file exists and overwrite is off,
  /// std::runtime_error naming the path when the directory or a scratch file cannot be created.
  ScanOutput(std::filesystem::path outDirectory, ScanOutputOptions options);
  /// Removes the scratch files (the files already written stay).
  ~ScanOutput();
  ScanOutput(const ScanOutput&) = delete;
  ScanOutput& operator=(const ScanOutput&) = delete;

  /// Adds the ring of one frame (valid or not; one profiles.csv row per call, in call order).
  /// The ring comes coloured from the scan core (profile::FusionStage) when a colour image was
  /// seen. Ignored after finish(). Throws std::runtime_error naming the file on a write error.
  void addRing(const profile::RingScan& ring);
  /// The wheel-slip stretches found so far (profile::DistanceFusion::slipStretches()), for
  /// slip.csv, summary.json and the report; the next write uses them.
  void setSlipStretches(const std::vector<profile::WheelSlip>& stretches) {
    slipStretches_ = stretches;
  }

  /// Writes every file from the rings so far (a finished copy of the deviation map; the run
  /// goes on). summary.json has "complete": false. Assembling map.ply copies the whole mesh,
  /// so its cost grows with the run (135 MB per metre at 3000 points per ring, 1 mm apart,
  /// pointStride 1); MapSnapshot::Skip leaves the last map.ply as it was. Throws
  /// std::runtime_error naming the file.
  enum class MapSnapshot { Write, Skip };
  void writeSnapshot(const RunStats& stats, MapSnapshot map = MapSnapshot::Write);

  /// Ends the run and writes every file; "complete": true. Later calls do nothing.
  /// Throws std::runtime_error naming the file.
  void finish(const RunStats& stats);

  bool finished() const { return finished_; }                            ///< finish() has run.
  std::int64_t ringsAdded() const { return metrics_.rings(); }           ///< addRing calls so far.
  const std::filesystem::path& directory() const { return directory_; }  ///< OUT.
  /// The defects of the finished run (empty before finish()).
  const std::vector<map::Defect>& defects() const;
  /// The summary last written (by writeSnapshot or finish).
  const RunSummary& lastSummary() const { return lastSummary_; }
  /// Heap bytes of the in-memory structures that grow with nothing but the options.
  std::size_t memoryBytes() const;

 private:
  void writeAll(const map::DeviationMap& finishedMap, const RunStats& stats, bool complete,
                bool writeMap);

  // Declared so that the options are validated before the directory is touched.
  ScanOutputOptions options_;
  map::DeviationMap deviationMap_;
  map::RingMesher mesher_;
  map::ProfileSeries series_;
  map::RunMetrics metrics_;
  std::filesystem::path directory_;
  std::filesystem::path profilesScratch_;
  std::ofstream profiles_;
  PlyMeshFile ply_;
  std::string row_;
  NumberWarnings warnings_;  // one per run: each unwritable field is named once, not per row
  RunSummary lastSummary_;
  std::vector<profile::WheelSlip> slipStretches_;
  bool finished_ = false;
};

}  // namespace pipescan::report
