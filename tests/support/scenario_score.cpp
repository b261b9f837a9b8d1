#include "scenario_score.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "pipescan/common/frame_set.h"
#include "pipescan/map/defect.h"
#include "pipescan/profile/distance_fusion.h"
#include "pipescan/profile/ring_scan.h"
#include "pipescan/profile/scan_core.h"
#include "pipescan/report/scan_output.h"
#include "pipescan/sim/simulator.h"
#include "support/temp_dir.h"

namespace pipescan::testing {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr int kTruthSamples = 720;

double wrap360(double deg) {
  deg = std::fmod(deg, 360.0);
  return deg < 0.0 ? deg + 360.0 : deg;
}

double wrap180(double deg) {
  deg = wrap360(deg);
  return deg > 180.0 ? deg - 360.0 : deg;
}

// Rig-frame clock (the ring's convention: about the ring centre, 0 at -y, clockwise to +x)
// minus pipe-frame clock, from the true ring of one frame: converts true defect clocks.
double rigMinusPipeClockDeg(const sim::Simulator& simulator, std::int64_t index) {
  const auto points = simulator.trueRingPoints(index, 72);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : points) centre += p.inRigMm;
  centre /= static_cast<double>(points.size());
  double s = 0.0, c = 0.0;
  for (const auto& p : points) {
    const Eigen::Vector3d d = p.inRigMm - centre;
    const double rigClock = std::atan2(d.x(), -d.y()) * kDegPerRad;
    const double difference = (rigClock - p.clockDeg) / kDegPerRad;
    s += std::sin(difference);
    c += std::cos(difference);
  }
  return std::atan2(s, c) * kDegPerRad;
}

// Clock ranges [from, to] clockwise (to may be below from: wraps) overlap within `marginDeg`.
bool clockOverlap(double fromA, double toA, double fromB, double toB, double marginDeg) {
  const auto extent = [](double from, double to) {
    const double e = wrap360(to - from);
    return e == 0.0 && to != from ? 360.0 : e;
  };
  const double ea = extent(fromA, toA), eb = extent(fromB, toB);
  if (ea >= 359.0 || eb >= 359.0) return true;
  const double centreA = fromA + ea / 2.0, centreB = fromB + eb / 2.0;
  return std::abs(wrap180(centreA - centreB)) <= (ea + eb) / 2.0 + marginDeg;
}

struct Sums {
  double diameterSquares = 0.0, diameter = 0.0, pointSquares = 0.0, sigma = 0.0;
  double ovality = 0.0;
  std::vector<double> coverage;
};

void scorePoints(const sim::Simulator& simulator, const sim::FrameTruth& truth,
                 const profile::RingScan& ring, const ScoreOptions& options, ScenarioScore& score,
                 Sums& sums) {
  long wallPoints = 0;
  for (const profile::RingPoint& point : ring.points) {
    if (!point.valid) continue;
    const Eigen::Vector3d inPipe = truth.pipeFromRig * point.positionMm.cast<double>();
    const double clock = wrap360(std::atan2(inPipe.x(), -inPipe.y()) * kDegPerRad);
    const double error =
        std::hypot(inPipe.x(), inPipe.y()) - simulator.pipe().wallRadiusMm(clock, inPipe.z());
    if (std::abs(error) > options.pointErrorGrossMm) {
      ++score.grossPoints;
      continue;
    }
    sums.pointSquares += error * error;
    sums.sigma += static_cast<double>(point.sigmaMm);
    ++score.points;
    ++wallPoints;
  }
  int seeable = 0;
  for (const auto& p : simulator.trueRingPoints(truth.index, kTruthSamples)) {
    if (p.visibleLeft && !p.underWater && !p.shadowed) ++seeable;
  }
  if (seeable == 0) return;
  const double expected = static_cast<double>(seeable) / kTruthSamples * ring.points.size();
  const double coverage = std::min(100.0, 100.0 * static_cast<double>(wallPoints) / expected);
  sums.coverage.push_back(coverage);
  score.coverageWorstPct = std::min(score.coverageWorstPct, coverage);
}

void scoreDefects(const sim::Simulator& simulator, const std::vector<map::Defect>& reported,
                  double firstRingAxialMm, double clockOffsetDeg, double scoredFromMm,
                  double scoredToMm, ScenarioScore& score) {
  const sim::PipeModel& pipe = simulator.pipe();
  const double radius = simulator.params().pipe.nominalDiameterMm / 2.0;
  const double water = simulator.params().harsh.waterDepthMm;
  const double waterHalfDeg =
      water > 0.0 ? std::acos(std::clamp((radius - water) / radius, -1.0, 1.0)) * kDegPerRad : 0;
  std::vector<bool> matched(reported.size(), false);
  for (std::size_t i = 0; i < pipe.defects().size(); ++i) {
    const sim::Defect& truth = pipe.defects()[i];
    const sim::DefectExtent extent = pipe.extent(i);
    DefectScore d;
    d.trueIndex = static_cast<int>(i);
    d.truePeakMm = truth.peakMm;
    d.trueStartMm = extent.startMm - firstRingAxialMm;
    d.trueEndMm = extent.endMm - firstRingAxialMm;
    const bool band = truth.shape == sim::DefectShape::Band;
    d.trueClockDeg = band ? 0.0 : wrap360(truth.clockDeg + clockOffsetDeg);
    const double rigFrom = wrap360(extent.clockFromDeg + clockOffsetDeg);
    const double rigTo = band ? rigFrom + 360.0 : wrap360(extent.clockToDeg + clockOffsetDeg);
    // Matches a reported defect of its kind that overlaps it (3 mm, 10 degrees of slack).
    for (std::size_t r = 0; r < reported.size(); ++r) {
      const map::Defect& rep = reported[r];
      if ((rep.peakMm > 0.0) != (truth.peakMm > 0.0)) continue;
      if (rep.endMm < d.trueStartMm - 3.0 || rep.startMm > d.trueEndMm + 3.0) continue;
      const double repTo =
          rep.clockExtentDeg() >= 359.9 ? rep.clockFromDeg + 360.0 : rep.clockToDeg;
      if (!band && !clockOverlap(rigFrom, rigTo, rep.clockFromDeg, repTo, 10.0)) continue;
      matched[r] = true;
      if (!d.detected || std::abs(rep.peakMm) > std::abs(d.reportedPeakMm)) {
        d.detected = true;
        d.reportedPeakMm = rep.peakMm;
        d.reportedStartMm = rep.startMm;
        d.reportedPeakDistanceMm = rep.peakDistanceMm;
      }
    }
    const bool inStretch = d.trueStartMm >= scoredFromMm && d.trueEndMm <= scoredToMm;
    const bool underWater =
        !band && waterHalfDeg > 0.0 && std::abs(wrap180(truth.clockDeg - 180.0)) < waterHalfDeg;
    if (inStretch && !underWater) score.defects.push_back(d);
  }
  score.reportedDefects = static_cast<int>(reported.size());
  for (std::size_t r = 0; r < reported.size(); ++r) {
    const bool inStretch = reported[r].endMm >= scoredFromMm && reported[r].startMm <= scoredToMm;
    if (!matched[r] && inStretch) ++score.falseDefects;
  }
}

}  // namespace

ScenarioScore scoreScenario(const sim::ScenarioParams& params, const ScoreOptions& options,
                            profile::ScanCoreOptions coreOptions) {
  sim::Simulator simulator(params);
  coreOptions.rayCount = options.rays;
  profile::ScanCore core(simulator.rig(), coreOptions);
  const std::int64_t available = simulator.frameCount();
  const std::int64_t frames =
      options.frames > 0
          ? std::min<std::int64_t>(options.frames, (available + options.step - 1) / options.step)
          : (available + options.step - 1) / options.step;
  profile::DistanceFusion distance(simulator.rig(), profile::DistanceFusionOptions{});
  TempDir outDir("pipescan-score");
  std::unique_ptr<report::ScanOutput> output;
  if (options.defects) {
    report::ScanOutputOptions outputOptions;
    outputOptions.nominalDiameterMm = simulator.rig().nominalDiameterMm;
    outputOptions.overwrite = true;
    output = std::make_unique<report::ScanOutput>(outDir.path(), outputOptions);
  }
  FrameSet frame;
  profile::RingScan ring;
  ScenarioScore score;
  Sums sums;
  const sim::FrameTruth first = simulator.truth(0);
  const double pipeOvality = params.pipe.ovalityPct;
  double scoredFromMm = 1e300, scoredToMm = -1e300;
  for (std::int64_t k = 0; k < frames; ++k) {
    const std::int64_t index = k * options.step;
    simulator.render(index, frame);
    core.process(frame, ring);
    if (options.distanceFusion) distance.update(frame, ring);
    if (output) output->addRing(ring);
    const sim::FrameTruth truth = simulator.truth(index);
    ++score.frames;
    if (!truth.laserOn) {
      ++score.laserOffFrames;
      if (ring.valid) ++score.invalidLaserOffMissed;
      continue;
    }
    score.travelledMm = truth.distanceMm;
    if (ring.valid) {
      ++score.validRings;
      const double distanceError = ring.distanceMm - truth.distanceMm;
      score.finalDistanceErrorMm = distanceError;
      score.worstDistanceErrorMm = std::max(score.worstDistanceErrorMm, std::abs(distanceError));
    }
    if (truth.pathMm < options.settleMm) continue;
    if (!ring.valid) {
      ++score.invalidWithLaser;
      continue;
    }
    ++score.scoredRings;
    scoredFromMm = std::min(scoredFromMm, truth.distanceMm);
    scoredToMm = std::max(scoredToMm, truth.distanceMm);
    const double diameterError = ring.diameterMm - truth.meanDiameterMm;
    sums.diameterSquares += diameterError * diameterError;
    sums.diameter += diameterError;
    score.diameterWorstMm = std::max(score.diameterWorstMm, std::abs(diameterError));
    const double ovalityError = ring.ovalityPct - pipeOvality;
    sums.ovality += ovalityError;
    score.ovalityErrorWorstPct = std::max(score.ovalityErrorWorstPct, std::abs(ovalityError));
    scorePoints(simulator, truth, ring, options, score, sums);
  }
  const double rings = std::max(1, score.scoredRings);
  score.diameterRmseMm = std::sqrt(sums.diameterSquares / rings);
  score.diameterBiasMm = sums.diameter / rings;
  score.ovalityErrorMeanPct = sums.ovality / rings;
  const double points = static_cast<double>(std::max(score.points, 1L));
  score.pointRmseMm = std::sqrt(sums.pointSquares / points);
  score.meanPredictedSigmaMm = sums.sigma / points;
  if (!sums.coverage.empty()) {
    auto middle = sums.coverage.begin() + static_cast<long>(sums.coverage.size() / 2);
    std::nth_element(sums.coverage.begin(), middle, sums.coverage.end());
    score.coverageMedianPct = *middle;
  } else {
    score.coverageWorstPct = 0.0;
  }
  if (options.distanceFusion) {
    distance.finish();
    score.slipStretches = distance.slipStretches();
  }
  if (output) {
    output->setSlipStretches(score.slipStretches);
    output->finish(report::RunStats{});
    scoreDefects(simulator, output->defects(), first.ringAxialMm,
                 rigMinusPipeClockDeg(simulator, 0), scoredFromMm, scoredToMm, score);
  }
  return score;
}

std::string ScenarioScore::summary() const {
  char line[768];
  int detected = 0;
  double worstPeak = 0.0;
  for (const DefectScore& d : defects) {
    if (!d.detected) continue;
    ++detected;
    worstPeak = std::max(worstPeak, std::abs(d.reportedPeakMm - d.truePeakMm));
  }
  std::snprintf(line, sizeof line,
                "%d/%d rings valid (%d scored, %d laser-on invalid, %d laser-off), diameter RMSE "
                "%.3f mm (bias %+.3f, worst %.3f), ovality error worst %.3f %% (mean %+.3f), "
                "point RMSE %.3f mm (sigma %.3f), gross points %ld, coverage median %.1f %% "
                "(worst %.1f), distance error at %.0f mm: %+.1f mm (worst %.1f), defects %d/%zu "
                "detected (worst peak error %.2f mm), %d false of %d reported",
                validRings, frames, scoredRings, invalidWithLaser, laserOffFrames, diameterRmseMm,
                diameterBiasMm, diameterWorstMm, ovalityErrorWorstPct, ovalityErrorMeanPct,
                pointRmseMm, meanPredictedSigmaMm, grossPoints, coverageMedianPct, coverageWorstPct,
                travelledMm, finalDistanceErrorMm, worstDistanceErrorMm, detected, defects.size(),
                worstPeak, falseDefects, reportedDefects);
  std::string text = line;
  for (const profile::WheelSlip& slip : slipStretches) {
    char stretch[160];
    std::snprintf(stretch, sizeof stretch, "; slip %.0f-%.0f mm %.1f %%%s", slip.fromDistanceMm,
                  slip.toDistanceMm, slip.slipPct(), slip.open ? " (open)" : "");
    text += stretch;
  }
  return text;
}

std::string medianRange(std::vector<double> values, int decimals) {
  if (values.empty()) return "-";
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  const double median = n % 2 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2.0;
  char text[128];
  std::snprintf(text, sizeof text, "%.*f (%.*f-%.*f)", decimals, median, decimals, values.front(),
                decimals, values.back());
  return text;
}

}  // namespace pipescan::testing
