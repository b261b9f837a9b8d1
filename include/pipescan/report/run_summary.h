#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pipescan/common/finite_number.h"
#include "pipescan/profile/slip_detector.h"

namespace pipescan::report {

/// What the caller knows about the run that the rings do not say. Plain value type.
struct RunStats {
  std::string source;              ///< e.g. the RUN directory, or the robot's name when live.
  std::string startedAt;           ///< When the run started, ISO 8601 text; empty if unknown.
  std::int64_t frames = 0;         ///< Frame sets read (incl. any without a ring); 0: rings added.
  std::int64_t framesDropped = 0;  ///< Frame sets lost before processing (queue overflow, bad).
  double fps = 0.0;                ///< Processing rate, frames per second.
  double wallTimeS = 0.0;          ///< Processing wall time, s.
};

/// Every figure of summary.json and of the report's summary table. Plain value type;
/// std::nullopt where a figure is unknown (written as JSON null, shown as "-").
struct RunSummary {
  RunStats stats;
  bool complete = false;  ///< false: a snapshot of a run in progress.
  std::int64_t rings = 0;
  std::int64_t validRings = 0;
  std::optional<double> nominalDiameterMm;
  std::optional<double> meanDiameterMm;
  std::optional<double> minDiameterMm;
  std::optional<double> maxDiameterMm;
  std::optional<double> maxOvalityPct;
  std::optional<double> meanOvalityPct;
  std::optional<double> meanCoveragePct;
  std::optional<double> minAreaMm2;
  std::optional<double> meanAreaMm2;
  std::optional<double> maxCapacityLossPct;
  std::optional<double> meanCapacityLossPct;
  std::optional<double> startDistanceMm;  ///< Smallest ring distance.
  std::optional<double> endDistanceMm;    ///< Largest ring distance.
  std::int64_t defects = 0;
  std::int64_t cavities = 0;
  std::int64_t protrusions = 0;
  std::optional<double> deepestCavityMm;      ///< Largest positive peak.
  std::optional<double> largestProtrusionMm;  ///< Most negative peak.
  std::int64_t defectsDropped = 0;
  double clockBinDeg = 0.0;
  double rowMm = 0.0;
  double thresholdMm = 0.0;
  double extentThresholdMm = 0.0;
  double minAreaMm2Threshold = 0.0;
  int shapeHarmonics = 0;
  std::int64_t mapVertices = 0;
  std::int64_t mapFaces = 0;
  std::int64_t pointsBinned = 0;
  std::int64_t spikesRejected = 0;
  std::int64_t pointsLate = 0;
  std::int64_t pointsLowQuality = 0;
  double minPointQuality = 0.0;
  /// Where the wheels slipped (profile::DistanceFusion), in order; empty when none was found
  /// or the caller has no slip detection (the station).
  std::vector<profile::WheelSlip> slipStretches;

  /// endDistance - startDistance, or nullopt without valid rings.
  std::optional<double> lengthMm() const {
    if (!startDistanceMm || !endDistanceMm) return std::nullopt;
    return *endDistanceMm - *startDistanceMm;
  }
};

/// summary.json's text: one JSON object with FORMAT.md's keys (frames, valid_rings,
/// mean_diameter_mm, max_ovality_pct, defects, fps) and the additions documented in
/// docs/outputs.md. Always valid RFC 8259 JSON in UTF-8: strings are escaped (bytes that are not
/// UTF-8 become U+FFFD); numbers are written by appendFiniteNumber (fixed-point, scientific
/// from 1e15 on); an unknown figure (nullopt) is null, and so is a NaN or infinite one, which
/// `warnings` names once ("summary.json mean_diameter_mm"). Thread-compatible (`warnings`).
std::string summaryJson(const RunSummary& summary, NumberWarnings& warnings);
/// As above, warning on stderr.
std::string summaryJson(const RunSummary& summary);

}  // namespace pipescan::report
