#include "pipescan/calibration/rig_check.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "pipescan/geometry/stereo_rectification.h"
#include "text_format.h"
#include "view_selection.h"

namespace pipescan::calibration {

namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
constexpr int kRowTerms = 5;

struct Sample {
  double rowErrorPx = 0.0;
  Eigen::Matrix<double, kRowTerms, 1> basis;  // 1, x, y, x y, y^2 (rectified normalised)
  Eigen::Vector3d pointMm = Eigen::Vector3d::Zero();
  double depthMm = 0.0;
};

double percentile(std::vector<double> values, double fraction) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double position = fraction * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  return values[below] + (position - static_cast<double>(below)) * (values[above] - values[below]);
}

// Robust scale: 1.4826 MAD, i.e. the standard deviation for Gaussian residuals.
double robustSigma(const std::vector<double>& residuals) {
  std::vector<double> magnitudes;
  magnitudes.reserve(residuals.size());
  for (double r : residuals) magnitudes.push_back(std::abs(r));
  return 1.4826 * median(std::move(magnitudes));
}

struct PlaneFit {
  geometry::Plane plane;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};

PlaneFit fitPlane(const std::vector<Sample>& samples, const std::vector<char>& use) {
  PlaneFit fit;
  int count = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!use[i]) continue;
    fit.centroid += samples[i].pointMm;
    ++count;
  }
  fit.centroid /= std::max(count, 1);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!use[i]) continue;
    const Eigen::Vector3d offset = samples[i].pointMm - fit.centroid;
    scatter += offset * offset.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  Eigen::Vector3d normal = solver.eigenvectors().col(0);  // smallest eigenvalue
  if (normal.z() < 0.0) normal = -normal;                 // forward, as the scan core orients it
  fit.plane.normal = normal;
  fit.plane.offset = -normal.dot(fit.centroid);
  return fit;
}

// The laser points both cameras can unproject with a positive disparity, rectified.
std::vector<Sample> rectifiedSamples(const geometry::Rig& rig,
                                     const geometry::StereoRectification& rectification,
                                     const std::vector<LaserCorrespondence>& correspondences) {
  const double focalPx = rectification.focalPx();
  const double baselineMm = rectification.baselineMm();
  std::vector<Sample> samples;
  samples.reserve(correspondences.size());
  for (const LaserCorrespondence& pair : correspondences) {
    const auto left = rig.left.unproject(pair.leftPx);
    const auto right = rig.right.unproject(pair.rightPx);
    if (!left || !right) continue;
    const Eigen::Vector2d leftRect = rectification.rectifyLeft(*left);
    const Eigen::Vector2d rightRect = rectification.rectifyRight(*right);
    const double disparityPx = rectification.disparity(leftRect.x(), rightRect.x());
    if (!(disparityPx > 0.0) || !leftRect.allFinite() || !rightRect.allFinite()) continue;
    Sample sample;
    sample.rowErrorPx = leftRect.y() - rightRect.y();
    const double x = (leftRect.x() - rectification.cxLeft()) / focalPx;
    const double y = (leftRect.y() - rectification.cy()) / focalPx;
    sample.basis << 1.0, x, y, x * y, y * y;
    sample.pointMm = rectification.triangulate(leftRect, disparityPx);
    sample.depthMm = focalPx * baselineMm / disparityPx;
    samples.push_back(sample);
  }
  return samples;
}

// The row-error model a + b x + c y + d xy + e y^2 over the inliers.
struct RowModel {
  std::vector<char> inlier;
  Eigen::Matrix<double, kRowTerms, 1> coefficients = Eigen::Matrix<double, kRowTerms, 1>::Zero();
  Eigen::Matrix<double, kRowTerms, kRowTerms> normalInverse;
  std::vector<double> residuals;
};

// Row model, fitted robustly: mismatched pairs (a reflection, the wrong side of the ring) must
// not pass for a rotated camera. Up to 6 rounds of least squares, rejecting beyond 4 robust
// sigma.
RowModel fitRowModel(const std::vector<Sample>& samples) {
  const std::size_t count = samples.size();
  RowModel model;
  model.inlier.assign(count, 1);
  model.residuals.assign(count, 0.0);
  std::vector<char>& inlier = model.inlier;
  std::vector<double>& residuals = model.residuals;
  double sigmaPx = 0.0;
  for (int round = 0; round < 6; ++round) {
    Eigen::Matrix<double, kRowTerms, kRowTerms> normal =
        Eigen::Matrix<double, kRowTerms, kRowTerms>::Zero();
    Eigen::Matrix<double, kRowTerms, 1> moment = Eigen::Matrix<double, kRowTerms, 1>::Zero();
    for (std::size_t i = 0; i < count; ++i) {
      if (!inlier[i]) continue;
      normal += samples[i].basis * samples[i].basis.transpose();
      moment += samples[i].basis * samples[i].rowErrorPx;
    }
    const Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix<double, kRowTerms, kRowTerms>>
        solver(normal);
    model.coefficients = solver.solve(moment);
    model.normalInverse = solver.pseudoInverse();
    std::vector<double> inlierResiduals;
    for (std::size_t i = 0; i < count; ++i) {
      residuals[i] = samples[i].rowErrorPx - samples[i].basis.dot(model.coefficients);
      if (inlier[i]) inlierResiduals.push_back(residuals[i]);
    }
    sigmaPx = std::max(robustSigma(inlierResiduals), 1e-3);
    bool changed = false;
    for (std::size_t i = 0; i < count; ++i) {
      const char keep = std::abs(residuals[i]) <= 4.0 * sigmaPx ? 1 : 0;
      changed = changed || keep != inlier[i];
      inlier[i] = keep;
    }
    if (!changed) break;
  }
  return model;
}

// Fills the report's row figures from the model; returns the largest 1-sigma uncertainty of
// the fitted model at any inlier, px.
double reportRows(const std::vector<Sample>& samples, const RowModel& model, double focalPx,
                  RigCheckReport& report) {
  std::vector<double> rowErrors;
  double systematicPx = 0.0;
  double worstFitSigmaPx = 0.0;
  double residualSquares = 0.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!model.inlier[i]) continue;
    rowErrors.push_back(std::abs(samples[i].rowErrorPx));
    systematicPx = std::max(systematicPx, std::abs(samples[i].basis.dot(model.coefficients)));
    worstFitSigmaPx = std::max(
        worstFitSigmaPx,
        std::sqrt(std::max(0.0, samples[i].basis.dot(model.normalInverse * samples[i].basis))));
    residualSquares += model.residuals[i] * model.residuals[i];
  }
  const int inliers = static_cast<int>(rowErrors.size());
  report.pointsUsed = inliers;
  report.rowOutliers = static_cast<int>(samples.size()) - inliers;
  report.rowErrorMedianPx = percentile(rowErrors, 0.5);
  report.rowErrorP95Px = percentile(rowErrors, 0.95);
  report.rowErrorMaxPx =
      rowErrors.empty() ? 0.0 : *std::max_element(rowErrors.begin(), rowErrors.end());
  report.systematicRowErrorPx = systematicPx;
  const int dof = std::max(1, inliers - kRowTerms);
  report.rowNoisePx = std::sqrt(residualSquares / dof);
  worstFitSigmaPx *= report.rowNoisePx;  // (A^T A)^-1 scaled by the residual variance
  report.apparentPitchDeg = model.coefficients(0) / focalPx * kDegPerRad;
  report.apparentRollDeg = model.coefficients(1) / focalPx * kDegPerRad;
  report.apparentYawDeg = model.coefficients(3) / focalPx * kDegPerRad;
  return worstFitSigmaPx;
}

// Plane through the triangulated row inliers, again robustly; `onPlane` receives its inliers.
PlaneFit fitLaserPlane(const std::vector<Sample>& samples, const std::vector<char>& inlier,
                       std::vector<char>& onPlane) {
  onPlane = inlier;
  PlaneFit fit = fitPlane(samples, onPlane);
  for (int round = 0; round < 6; ++round) {
    std::vector<double> distances;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (inlier[i]) distances.push_back(fit.plane.signedDistance(samples[i].pointMm));
    }
    const double sigmaMm = std::max(robustSigma(distances), 1e-4);
    bool changed = false;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (!inlier[i]) continue;
      const char keep = std::abs(fit.plane.signedDistance(samples[i].pointMm)) <= 4.0 * sigmaMm;
      changed = changed || keep != onPlane[i];
      onPlane[i] = keep;
    }
    fit = fitPlane(samples, onPlane);
    if (!changed) break;
  }
  return fit;
}

// What the plane's inliers say about the ring.
struct PlaneFigures {
  double pointsOnPlane = 1.0;  // at least 1, for the divisions
  double ringRadiusMm = 0.0;
};

// Fills the report's plane figures: scatter about the plane, the scatter the point noise
// explains, depth and ring diameter.
PlaneFigures reportPlane(const std::vector<Sample>& samples, const std::vector<char>& onPlane,
                         const PlaneFit& fit, const geometry::StereoRectification& rectification,
                         const RigCheckOptions& options, RigCheckReport& report) {
  const double focalPx = rectification.focalPx();
  const double baselineMm = rectification.baselineMm();
  double expectedSquares = 0.0;
  int planePoints = 0;
  double planeSquares = 0.0;
  double radialSquares = 0.0;
  std::vector<double> depths;
  // The row residuals measure the points' noise (two images' worth); a disparity carries the
  // same. Never less than the stated point noise, so a lucky sample does not tighten the limit.
  const double disparitySigmaPx =
      std::max(report.rowNoisePx, std::sqrt(2.0) * options.pointSigmaPx);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!onPlane[i]) continue;
    const Sample& sample = samples[i];
    const double distance = fit.plane.signedDistance(sample.pointMm);
    planeSquares += distance * distance;
    const Eigen::Vector3d offset = sample.pointMm - fit.centroid;
    radialSquares += (offset - fit.plane.normal * fit.plane.normal.dot(offset)).squaredNorm();
    // A disparity error moves the point along its ray by Z^2 / (f B) per px.
    const double alongNormal = std::abs(fit.plane.normal.dot(sample.pointMm)) / sample.depthMm;
    const double sigmaMm =
        alongNormal * sample.depthMm * sample.depthMm / (focalPx * baselineMm) * disparitySigmaPx;
    expectedSquares += sigmaMm * sigmaMm;
    depths.push_back(sample.depthMm);
    ++planePoints;
  }
  PlaneFigures figures;
  figures.pointsOnPlane = std::max(planePoints, 1);
  const double pointsOnPlane = figures.pointsOnPlane;
  report.planeOutliers = report.pointsUsed - planePoints;
  report.laserPlane = fit.plane;
  report.planeRmsMm = std::sqrt(planeSquares / pointsOnPlane);
  report.planeExpectedRmsMm = std::sqrt(expectedSquares / pointsOnPlane);
  report.depthMm = median(depths);
  figures.ringRadiusMm = std::sqrt(radialSquares / pointsOnPlane);
  report.ringDiameterMm = 2.0 * figures.ringRadiusMm;
  return figures;
}

// The verdict's ingredients: a check failed, or could not be made precisely enough.
struct Judgement {
  bool failed = false;
  bool unsure = false;
};

void judgeRows(double worstFitSigmaPx, double rowToleranceFromDepthPx, RigCheckReport& report,
               Judgement& judgement) {
  if (report.systematicRowErrorPx > report.rowTolerancePx) {
    judgement.failed = true;
    report.findings.push_back(formatText(
        "rows disagree after rectification by up to %.2f px (tolerance %.2f px): the cameras "
        "have turned relative to each other (apparent pitch %.3f, roll %.3f, yaw %.3f deg of "
        "the right camera); recalibrate with pipescan calibrate",
        report.systematicRowErrorPx, report.rowTolerancePx, report.apparentPitchDeg,
        report.apparentRollDeg, report.apparentYawDeg));
  } else if (3.0 * worstFitSigmaPx > rowToleranceFromDepthPx) {
    judgement.unsure = true;
    report.findings.push_back(formatText(
        "the rows can only be checked to %.2f px, more than the %.2f px the scan needs: use more "
        "laser points (more frames, the whole ring)",
        3.0 * worstFitSigmaPx, rowToleranceFromDepthPx));
  }
}

void judgePlaneScatter(RigCheckReport& report, Judgement& judgement) {
  const double planeLimitMm = 2.0 * report.planeExpectedRmsMm + 0.05;
  if (report.planeRmsMm > planeLimitMm) {
    judgement.failed = true;
    report.findings.push_back(formatText(
        "the laser points scatter %.2f mm RMS about their plane, the point noise explains %.2f "
        "mm (limit %.2f mm): mismatched points or a lens model that no longer fits",
        report.planeRmsMm, report.planeExpectedRmsMm, planeLimitMm));
  }
}

// The measured plane against the rig's stored one.
void judgeStoredPlane(const geometry::Plane& stored, const PlaneFit& fit,
                      const PlaneFigures& figures, RigCheckReport& report, Judgement& judgement) {
  const double pointsOnPlane = figures.pointsOnPlane;
  const double offsetMm = stored.signedDistance(fit.centroid);
  const double angleDeg =
      std::acos(std::clamp(std::abs(stored.normal.dot(fit.plane.normal)), 0.0, 1.0)) * kDegPerRad;
  report.storedPlaneOffsetMm = offsetMm;
  report.storedPlaneAngleDeg = angleDeg;
  const double offsetLimitMm =
      report.depthToleranceMm + 3.0 * report.planeExpectedRmsMm / std::sqrt(pointsOnPlane);
  const double angleLimitDeg =
      report.angleToleranceDeg +
      3.0 * report.planeExpectedRmsMm /
          (std::max(figures.ringRadiusMm, 1.0) * std::sqrt(pointsOnPlane / 2.0)) * kDegPerRad;
  if (std::abs(offsetMm) > offsetLimitMm) {
    judgement.failed = true;
    report.findings.push_back(formatText(
        "the laser points lie %.2f mm from the rig's laser plane (tolerance %.2f mm): depths "
        "have changed (the cameras' relative yaw or baseline, or the laser mount); "
        "recalibrate",
        offsetMm, offsetLimitMm));
  }
  if (angleDeg > angleLimitDeg) {
    judgement.failed = true;
    report.findings.push_back(formatText(
        "the laser plane is tilted %.3f deg from the rig's (tolerance %.3f deg): the cameras "
        "or the laser have moved; recalibrate",
        angleDeg, angleLimitDeg));
  }
}

}  // namespace

const char* toString(RigVerdict verdict) {
  switch (verdict) {
    case RigVerdict::Holds:
      return "holds";
    case RigVerdict::Fails:
      return "fails";
    case RigVerdict::Inconclusive:
      return "inconclusive";
  }
  return "?";
}

RigCheckReport checkRig(const geometry::Rig& rig,
                        const std::vector<LaserCorrespondence>& correspondences,
                        const RigCheckOptions& options) {
  RigCheckReport report;
  report.pointsGiven = static_cast<int>(correspondences.size());
  const geometry::StereoRectification rectification(rig);
  const double focalPx = rectification.focalPx();
  const double baselineMm = rectification.baselineMm();

  const std::vector<Sample> samples = rectifiedSamples(rig, rectification, correspondences);
  if (static_cast<int>(samples.size()) < options.minPoints) {
    report.pointsUsed = static_cast<int>(samples.size());
    report.verdict = RigVerdict::Inconclusive;
    report.findings.push_back(
        formatText("only %d usable laser points (of %d), at least %d are needed to check the rig",
                   report.pointsUsed, report.pointsGiven, options.minPoints));
    return report;
  }

  const RowModel rows = fitRowModel(samples);
  const double worstFitSigmaPx = reportRows(samples, rows, focalPx, report);
  std::vector<char> onPlane;
  const PlaneFit fit = fitLaserPlane(samples, rows.inlier, onPlane);
  const PlaneFigures figures = reportPlane(samples, onPlane, fit, rectification, options, report);

  // Tolerances from the diameter accuracy (see the header).
  const double depthToleranceMm =
      options.diameterToleranceMm * report.depthMm / std::max(report.ringDiameterMm, 1.0);
  report.depthToleranceMm = depthToleranceMm;
  const double rowToleranceFromDepthPx =
      depthToleranceMm * focalPx * baselineMm / (report.depthMm * report.depthMm);
  report.rowTolerancePx = rowToleranceFromDepthPx + 3.0 * worstFitSigmaPx;
  report.angleToleranceDeg = depthToleranceMm / std::max(figures.ringRadiusMm, 1.0) * kDegPerRad;

  Judgement judgement;
  judgeRows(worstFitSigmaPx, rowToleranceFromDepthPx, report, judgement);
  judgePlaneScatter(report, judgement);
  if (rig.laserPlane) judgeStoredPlane(*rig.laserPlane, fit, figures, report, judgement);
  report.verdict = judgement.failed   ? RigVerdict::Fails
                   : judgement.unsure ? RigVerdict::Inconclusive
                                      : RigVerdict::Holds;
  return report;
}

std::string formatRigCheckReport(const RigCheckReport& report) {
  std::string text = formatText("rig check: the rig %s\n", toString(report.verdict));
  for (const std::string& finding : report.findings) text += "  " + finding + "\n";
  text +=
      formatText("laser points: %d given, %d used, %d row outliers, %d plane outliers\n",
                 report.pointsGiven, report.pointsUsed, report.rowOutliers, report.planeOutliers);
  if (report.pointsUsed == 0) return text;
  text += formatText("row error after rectification: median %.3f  p95 %.3f  max %.3f px\n",
                     report.rowErrorMedianPx, report.rowErrorP95Px, report.rowErrorMaxPx);
  text += formatText("  systematic %.3f px (tolerance %.3f px), noise %.3f px RMS\n",
                     report.systematicRowErrorPx, report.rowTolerancePx, report.rowNoisePx);
  text +=
      formatText("  apparent rotation of the right camera: pitch %.3f  roll %.3f  yaw %.3f deg\n",
                 report.apparentPitchDeg, report.apparentRollDeg, report.apparentYawDeg);
  const geometry::Plane& plane = report.laserPlane;
  text += formatText(
      "laser plane: n (%.4f, %.4f, %.4f), d %.2f mm; residual %.3f mm RMS "
      "(noise alone %.3f mm)\n",
      plane.normal.x(), plane.normal.y(), plane.normal.z(), plane.offset, report.planeRmsMm,
      report.planeExpectedRmsMm);
  text += formatText("  ring %.1f mm across at %.1f mm depth; depth bias allowed %.3f mm\n",
                     report.ringDiameterMm, report.depthMm, report.depthToleranceMm);
  if (report.storedPlaneOffsetMm && report.storedPlaneAngleDeg) {
    text += formatText("  against the rig's laser plane: %.3f mm away, %.3f deg tilted\n",
                       *report.storedPlaneOffsetMm, *report.storedPlaneAngleDeg);
  } else {
    text +=
        "  the rig has no laser plane: a change of the baseline, and most of a change of the "
        "cameras' relative yaw, cannot be seen\n";
  }
  return text;
}

}  // namespace pipescan::calibration
