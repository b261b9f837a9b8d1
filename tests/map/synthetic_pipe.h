#pragma once

// Synthetic ground truth for the map and report tests: a pipe wall with known defects, sampled
// into RingScans the way the scan core reports them (one slot per ray, positions in the rig
// frame, deviation from the fitted reference circle, Gaussian noise and isolated outliers).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pipescan/map/cross_section_frame.h"
#include "pipescan/profile/ring_scan.h"

namespace pipescan::testing {

/// A patch of the wall departing from the reference: a flat plate or hole with sharp edges
/// (the paper's artificial defects), or a round dish (a corrosion pit).
struct SyntheticDefect {
  enum class Shape { Flat, Dish };
  Shape shape = Shape::Flat;
  double startMm = 0.0;  ///< Axial extent (Flat) or centre +- half size (Dish: centre, size).
  double endMm = 0.0;
  double clockFromDeg = 0.0;  ///< Clockwise from -> to; may cross 0.
  double clockToDeg = 0.0;
  double depthMm = 0.0;   ///< Signed: + cavity (further out), - protrusion (further in).
  bool allRound = false;  ///< Flat: the whole circumference (a joint, a band), clock ignored.
};

/// A round pit centred at (distance, clock) with the given diameter and depth (+).
inline SyntheticDefect pit(double distanceMm, double clockDeg, double diameterMm, double depthMm,
                           double radiusMm) {
  const double halfDeg = 0.5 * diameterMm / radiusMm * 180.0 / std::numbers::pi;
  SyntheticDefect d;
  d.shape = SyntheticDefect::Shape::Dish;
  d.startMm = distanceMm - 0.5 * diameterMm;
  d.endMm = distanceMm + 0.5 * diameterMm;
  d.clockFromDeg = std::fmod(clockDeg - halfDeg + 360.0, 360.0);
  d.clockToDeg = std::fmod(clockDeg + halfDeg, 360.0);
  d.depthMm = depthMm;
  return d;
}

/// A flat plate/hole of the given axial length and arc width (mm) at (start, centre clock).
inline SyntheticDefect plate(double startMm, double lengthMm, double centreClockDeg, double widthMm,
                             double depthMm, double radiusMm) {
  const double halfDeg = 0.5 * widthMm / radiusMm * 180.0 / std::numbers::pi;
  SyntheticDefect d;
  d.shape = SyntheticDefect::Shape::Flat;
  d.startMm = startMm;
  d.endMm = startMm + lengthMm;
  d.clockFromDeg = std::fmod(centreClockDeg - halfDeg + 360.0, 360.0);
  d.clockToDeg = std::fmod(centreClockDeg + halfDeg, 360.0);
  d.depthMm = depthMm;
  return d;
}

/// Clockwise angle from `fromDeg` to `toDeg`, [0, 360).
inline double clockwiseDeg(double fromDeg, double toDeg) {
  double d = std::fmod(toDeg - fromDeg, 360.0);
  return d < 0.0 ? d + 360.0 : d;
}

struct SyntheticPipe {
  double radiusMm = 150.0;          ///< Reference (fitted circle) radius.
  double ovalityAmplitudeMm = 0.0;  ///< r = R + A cos(2 clock): ASTM ovality 100 A / R.
  std::vector<SyntheticDefect> defects;

  /// Wall deviation from the reference circle at a wall position.
  double deviationMm(double clockDeg, double axialMm) const {
    const double clockRad = clockDeg * std::numbers::pi / 180.0;
    double deviation = ovalityAmplitudeMm * std::cos(2.0 * clockRad);
    for (const SyntheticDefect& d : defects) {
      if (axialMm < d.startMm || axialMm > d.endMm) continue;
      if (d.allRound) {
        deviation += d.depthMm;
        continue;
      }
      const double width = clockwiseDeg(d.clockFromDeg, d.clockToDeg);
      const double into = clockwiseDeg(d.clockFromDeg, clockDeg);
      if (into > width) continue;
      if (d.shape == SyntheticDefect::Shape::Flat) {
        deviation += d.depthMm;
      } else {
        // Dish: depth (1 - rho^2) over the pit's disc, rho the normalised distance from centre.
        const double halfArcMm = 0.5 * width * std::numbers::pi / 180.0 * radiusMm;
        const double arcMm = (into - 0.5 * width) * std::numbers::pi / 180.0 * radiusMm;
        const double halfLength = 0.5 * (d.endMm - d.startMm);
        const double axial = axialMm - 0.5 * (d.startMm + d.endMm);
        const double rho2 =
            (arcMm * arcMm) / (halfArcMm * halfArcMm) + axial * axial / (halfLength * halfLength);
        if (rho2 < 1.0) deviation += d.depthMm * (1.0 - rho2);
      }
    }
    return deviation;
  }
};

/// How rings are sampled from the pipe.
struct RingSampling {
  int points = 1500;
  double noiseMm = 0.2;          ///< 1-sigma radial noise per point.
  double outlierFraction = 0.0;  ///< Share of points moved by +-(3..10) mm.
  double yawDeg = 0.0;           ///< Pipe axis direction in the rig frame.
  double pitchDeg = 0.0;
  Eigen::Vector3d centerMm{4.0, -3.0, 250.0};  ///< Ring centre in the rig frame.
  double invalidFraction = 0.0;                ///< Share of rays that find no point.
  /// A smooth shape (mm) the emulated scan core's oval fit leaves in the local deviation, as a
  /// large defect or a centre error would: misfit (cos(2 clock - 0.7) + 0.5 cos(clock + 1)).
  double localMisfitMm = 0.0;
};

/// The pipe axis for yaw (towards +x) and pitch (towards -y, up).
inline Eigen::Vector3d axisOf(const RingSampling& sampling) {
  const double yaw = sampling.yawDeg * std::numbers::pi / 180.0;
  const double pitch = sampling.pitchDeg * std::numbers::pi / 180.0;
  return Eigen::Vector3d(std::sin(yaw) * std::cos(pitch), -std::sin(pitch),
                         std::cos(yaw) * std::cos(pitch))
      .normalized();
}

/// One ring at odometry distance `distanceMm`: rays in the laser plane (perpendicular to the
/// rig's z axis through the ring centre) at equal angles, each meeting the wall where the pipe
/// (reference radius plus deviation) is; the point's axial position is distance + its offset
/// along the axis from the centre.
inline profile::RingScan sampleRing(const SyntheticPipe& pipe, double distanceMm,
                                    const RingSampling& sampling, std::mt19937& random,
                                    std::int64_t frameIndex = 0) {
  profile::RingScan ring;
  ring.frameIndex = frameIndex;
  ring.timestampNs = frameIndex * 33'333'333;
  ring.distanceMm = distanceMm;
  ring.valid = true;
  ring.centerMm = sampling.centerMm;
  ring.axis = axisOf(sampling);
  const double r = pipe.radiusMm;
  const double a = pipe.ovalityAmplitudeMm;
  ring.diameterMm = 2.0 * r;
  ring.minDiameterMm = 2.0 * (r - std::abs(a));
  ring.maxDiameterMm = 2.0 * (r + std::abs(a));
  ring.ovalityPct = 100.0 * std::abs(a) / r;
  ring.points.resize(static_cast<std::size_t>(sampling.points));
  const map::CrossSectionFrame frame(ring.centerMm, ring.axis);
  const Eigen::Matrix3d sectionFromRig = frame.sectionFromRig().cast<double>();
  std::normal_distribution<double> noise(0.0, sampling.noiseMm);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int validCount = 0;
  for (int i = 0; i < sampling.points; ++i) {
    profile::RingPoint& point = ring.points[static_cast<std::size_t>(i)];
    if (unit(random) < sampling.invalidFraction) continue;
    const double phi = 2.0 * std::numbers::pi * i / sampling.points;
    const Eigen::Vector3d direction(std::sin(phi), -std::cos(phi), 0.0);
    // Fixed-point iteration on the ray parameter: the radial distance from the axis grows
    // linearly with t (slope `gain`), so t = t * wallRadius / radialDistance converges fast.
    double t = r;
    double clock = 0.0;
    double axial = 0.0;
    double wall = r;
    for (int iteration = 0; iteration < 6; ++iteration) {
      const Eigen::Vector3d s = sectionFromRig * (t * direction);
      const double radial = std::hypot(s.x(), s.y());
      clock =
          map::CrossSectionFrame::clockDeg(static_cast<float>(s.x()), static_cast<float>(s.y()));
      axial = s.z();
      wall = r + pipe.deviationMm(clock, distanceMm + axial);
      t *= wall / radial;
    }
    double offset = noise(random);
    if (unit(random) < sampling.outlierFraction) {
      offset += (unit(random) < 0.5 ? -1.0 : 1.0) * (3.0 + 7.0 * unit(random));
    }
    const Eigen::Vector3d s = sectionFromRig * (t * direction);
    const double radial = std::hypot(s.x(), s.y());
    const double tNoisy = t * (radial + offset) / radial;
    point.positionMm = (ring.centerMm + tNoisy * direction).cast<float>();
    point.radiusMm = static_cast<float>(radial + offset);
    point.deviationMm = static_cast<float>(radial + offset - r);
    // The scan core's local deviation: wall minus its fitted oval (here the true one).
    const double clockRad = clock * std::numbers::pi / 180.0;
    const double oval = r + a * std::cos(2.0 * clockRad);
    const double misfit =
        sampling.localMisfitMm * (std::cos(2.0 * clockRad - 0.7) + 0.5 * std::cos(clockRad + 1.0));
    point.localDeviationMm = static_cast<float>(radial + offset - oval + misfit);
    point.clockDeg = static_cast<float>(clock);
    point.sigmaMm = static_cast<float>(sampling.noiseMm);
    point.quality = 1.0f;
    point.valid = true;
    ++validCount;
  }
  ring.coveragePct = 100.0 * validCount / sampling.points;
  // The scan core fits each ring's circle robustly (defects excluded): its radius follows an
  // all-round change of the wall. Emulated by the median of the points' radius less the oval.
  std::vector<double> radii;  // the points' local deviation from the true reference
  for (const auto& point : ring.points) {
    if (point.valid) radii.push_back(static_cast<double>(point.localDeviationMm));
  }
  if (!radii.empty()) {
    std::nth_element(radii.begin(), radii.begin() + static_cast<std::ptrdiff_t>(radii.size() / 2),
                     radii.end());
    const double shift = radii[radii.size() / 2];
    for (auto& point : ring.points) {
      if (!point.valid) continue;
      point.deviationMm -= static_cast<float>(shift);
      point.localDeviationMm -= static_cast<float>(shift);
    }
    ring.diameterMm += 2.0 * shift;
    ring.minDiameterMm += 2.0 * shift;
    ring.maxDiameterMm += 2.0 * shift;
  }
  return ring;
}

}  // namespace pipescan::testing
