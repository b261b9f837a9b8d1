#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pipescan/profile/scan_core_options.h"
#include "pipescan/profile/slip_detector.h"
#include "pipescan/sim/scenario_params.h"

namespace pipescan::testing {

/// What to score of a simulated run.
struct ScoreOptions {
  int frames = 0;              ///< Frames to process (0: the scenario's frame count).
  int step = 1;                ///< Process every step-th frame (1: every frame, as on the robot).
  int rays = 3000;             ///< Points per ring.
  double settleMm = 0.0;       ///< Rings before this much true travel are not scored (start-up).
  bool defects = false;        ///< Build the map (report::ScanOutput) and score the defects too.
  bool distanceFusion = true;  ///< Run profile::DistanceFusion after the scan core, as
                               ///< `pipescan process` and the daemon do (false: encoder only).
  double pointErrorGrossMm = 3.0;  ///< A point further than this from the wall counts as gross
                                   ///< (a reflection, the water, a stone taken for the wall).
};

/// A true defect and what the map reported for it.
struct DefectScore {
  int trueIndex = 0;         ///< Index in the pipe model's defect list.
  double truePeakMm = 0.0;   ///< Signed, + cavity.
  double trueStartMm = 0.0;  ///< In the run's distance (the ring of frame 0 is 0).
  double trueEndMm = 0.0;
  double trueClockDeg = 0.0;
  bool detected = false;
  double reportedPeakMm = 0.0;  ///< Of the reported defect matched to it (when detected).
  double reportedStartMm = 0.0;
  double reportedPeakDistanceMm = 0.0;
};

/// Accuracy of the scan core (and optionally the map) on one simulated run against its ground
/// truth. Each figure is over the scored rings (after settleMm) with the laser on.
struct ScenarioScore {
  int frames = 0;  ///< Processed.
  int laserOffFrames = 0;
  int invalidLaserOffMissed = 0;  ///< Laser-off frames reported valid (must be 0).
  int validRings = 0;
  int invalidWithLaser = 0;  ///< Scored frames with the laser on but no ring.
  int scoredRings = 0;

  double diameterRmseMm = 0.0;  ///< Ring diameter vs the true perpendicular section's mean.
  double diameterBiasMm = 0.0;
  double diameterWorstMm = 0.0;
  double ovalityErrorWorstPct = 0.0;  ///< |ring ovality - the pipe's| (absolute, percent points).
  double ovalityErrorMeanPct = 0.0;   ///< Signed mean.

  long points = 0;
  double pointRmseMm = 0.0;  ///< Radial error of the valid points, gross ones excluded.
  long grossPoints = 0;      ///< Valid points off the wall by more than pointErrorGrossMm.
  double meanPredictedSigmaMm = 0.0;
  /// Valid wall points per ray that should see the wall: dry, lit (not shadowed by debris) and
  /// seen by the left camera (true points at the same clock spacing).
  double coverageMedianPct = 0.0;
  double coverageWorstPct = 100.0;

  double travelledMm = 0.0;           ///< True distance of the last processed ring.
  double finalDistanceErrorMm = 0.0;  ///< Its reported distance minus the truth.
  double worstDistanceErrorMm = 0.0;

  std::vector<profile::WheelSlip> slipStretches;  ///< Reported (distanceFusion on).

  std::vector<DefectScore> defects;  ///< True defects within the scored stretch (defects on).
  int falseDefects = 0;              ///< Reported defects matching no true one.
  int reportedDefects = 0;

  /// One line with every figure, for INFO() and the closing notes.
  std::string summary() const;
};

/// Renders `params`' frames with the simulator, measures them with one profile::ScanCore (as
/// `pipescan process` does: same options, same colour and plane handling) and scores every ring
/// against the truth. `coreOptions.rayCount` is overridden by `options.rays`.
ScenarioScore scoreScenario(const sim::ScenarioParams& params, const ScoreOptions& options,
                            profile::ScanCoreOptions coreOptions = {});

/// The median and range of a figure over several runs (seeds), for reports: "m (lo–hi)".
std::string medianRange(std::vector<double> values, int decimals = 3);

}  // namespace pipescan::testing
