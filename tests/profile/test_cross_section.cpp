#include <cmath>
#include <numbers>
#include <random>

#include <catch2/catch.hpp>

#include "pipescan/geometry/rigid_transform.h"
#include "pipescan/profile/axis_estimator.h"
#include "pipescan/profile/cross_section_fitter.h"
#include "pipescan/profile/scan_core.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"

using namespace pipescan;
using namespace pipescan::profile;

namespace {

constexpr double kPi = std::numbers::pi;

struct SyntheticSection {
  RingScan ring;
  Eigen::Vector3d axisInRig;
  Eigen::Vector3d centreInRig;
};

// An elliptic pipe (semi-axes horizontal/vertical) seen by a rig whose pose in the pipe is given,
// cut by the laser plane z_rig = planeZ. `defect(clockRad)` adds radial deviation (mm).
template <typename Defect>
SyntheticSection makeSection(int rays, double halfWidthMm, double halfHeightMm,
                             const geometry::RigidTransform& rigFromPipe, double planeZ,
                             double noiseMm, Defect defect, unsigned seed = 3) {
  SyntheticSection out;
  out.ring.points.resize(static_cast<std::size_t>(rays));
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0.0, noiseMm);
  const Eigen::Vector3d axisRig = rigFromPipe.rotation * Eigen::Vector3d::UnitZ();
  for (int i = 0; i < rays; ++i) {
    const double phi = 2.0 * kPi * i / rays;
    const double x = halfWidthMm * std::sin(phi);
    const double y = -halfHeightMm * std::cos(phi);
    const double clock = std::atan2(x, -y);
    const double scale = 1.0 + (defect(clock) + noise(random)) / std::hypot(x, y);
    // Point of the wall line (x, y, z) in the rig frame, z chosen to meet the plane.
    const Eigen::Vector3d base = rigFromPipe * Eigen::Vector3d(scale * x, scale * y, 0.0);
    const double z = (planeZ - base.z()) / axisRig.z();
    const Eigen::Vector3d point = base + z * axisRig;
    RingPoint& p = out.ring.points[static_cast<std::size_t>(i)];
    p.positionMm = point.cast<float>();
    p.valid = true;
  }
  const Eigen::Vector3d origin = rigFromPipe.translation;
  out.centreInRig = origin + (planeZ - origin.z()) / axisRig.z() * axisRig;
  out.axisInRig = axisRig;
  return out;
}

geometry::RigidTransform tiltedRig(double yawDeg, double pitchDeg, Eigen::Vector3d offset) {
  // The pipe seen from the rig: rotate the pipe frame by the inverse of the robot's heading.
  geometry::RigidTransform rigFromPipe;
  rigFromPipe.rotation = geometry::rotationFromYawPitchRoll(yawDeg, pitchDeg, 0.0).transpose();
  rigFromPipe.translation = offset;
  return rigFromPipe;
}

}  // namespace

TEST_CASE("a tilted oval section is measured perpendicular to the axis", "[profile][section]") {
  // 1 % oval 300 mm pipe, robot yawed 5 deg and pitched 4 deg, 30 mm off the axis.
  const double a = 151.5, b = 148.5;
  auto section = makeSection(3000, a, b, tiltedRig(5.0, 4.0, {-30.0, 20.0, 0.0}), 300.0, 0.1,
                             [](double) { return 0.0; });
  CrossSectionFitter fitter(1024, CrossSectionOptions{});
  const geometry::Plane plane{Eigen::Vector3d::UnitZ(), -300.0};
  const CrossSection fit = fitter.fit(section.ring, section.axisInRig, plane);
  REQUIRE(fit.valid);
  REQUIRE(section.ring.valid);
  // Noise 0.1 mm over 1000 fitted points: the radius is known to ~0.005 mm; the oval model's
  // second-order terms are ~e^2 R = 0.015 mm.
  CHECK(section.ring.diameterMm == Approx(a + b).margin(0.05));
  CHECK(section.ring.maxDiameterMm == Approx(2 * a).margin(0.1));
  CHECK(section.ring.minDiameterMm == Approx(2 * b).margin(0.1));
  CHECK(section.ring.ovalityPct == Approx(100.0 * (a - b) / (a + b)).margin(0.03));
  CHECK((section.ring.centerMm - section.centreInRig).norm() < 0.05);
  CHECK(section.ring.coveragePct == Approx(100.0));
  // Clock angles follow FORMAT.md: the first ray is at the top.
  CHECK((section.ring.points[0].clockDeg < 1.0f || section.ring.points[0].clockDeg > 359.0f));
  const float quarter = section.ring.points[750].clockDeg;
  CHECK(quarter == Approx(90.0f).margin(3.0f));
}

TEST_CASE("defects do not bias the diameter and show as local deviations", "[profile][section]") {
  // The paper's defects: a 10 mm protrusion at 3 o'clock over 30 deg, a 3 mm hole at 8 o'clock.
  auto defect = [](double clock) {
    const double deg = std::fmod(clock * 180.0 / kPi + 360.0, 360.0);
    if (deg > 75.0 && deg < 105.0) return -10.0;
    if (deg > 235.0 && deg < 245.0) return 3.0;
    return 0.0;
  };
  auto section =
      makeSection(3000, 150.0, 150.0, tiltedRig(0.0, 0.0, {0.0, 0.0, 0.0}), 300.0, 0.1, defect);
  CrossSectionFitter fitter(1024, CrossSectionOptions{});
  const CrossSection fit =
      fitter.fit(section.ring, Eigen::Vector3d::UnitZ(), {Eigen::Vector3d::UnitZ(), -300.0});
  REQUIRE(fit.valid);
  CHECK(section.ring.diameterMm == Approx(300.0).margin(0.05));
  CHECK(section.ring.ovalityPct < 0.05);
  int protrusion = 0, hole = 0;
  for (const RingPoint& point : section.ring.points) {
    if (point.clockDeg > 80.0f && point.clockDeg < 100.0f) {
      CHECK(point.localDeviationMm == Approx(-10.0f).margin(0.5f));
      ++protrusion;
    }
    if (point.clockDeg > 237.0f && point.clockDeg < 243.0f) {
      CHECK(point.localDeviationMm == Approx(3.0f).margin(0.5f));
      ++hole;
    }
  }
  CHECK(protrusion > 100);
  CHECK(hole > 30);
}

TEST_CASE("the pipe axis follows from the ring centre's motion with odometry", "[profile][axis]") {
  const Eigen::Vector3d axis = Eigen::Vector3d(-0.06, 0.05, 1.0).normalized();
  const Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  // Travel ds along the rig z axis moves the piercing point by ds ((n.z)/(n.a) a - z).
  const Eigen::Vector3d perMm = normal.z() / normal.dot(axis) * axis - Eigen::Vector3d::UnitZ();
  AxisEstimator estimator(AxisEstimatorOptions{});
  const Eigen::Vector3d fallback = Eigen::Vector3d::UnitZ();
  std::mt19937 random(9);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (int frame = 0; frame < 300; ++frame) {
    const double s = frame * 1.0;
    const Eigen::Vector3d centre = Eigen::Vector3d(20.0, -10.0, 300.0) + s * perMm +
                                   Eigen::Vector3d(noise(random), noise(random), 0.0);
    estimator.addRing(s, centre);
    if (frame == 10) CHECK(estimator.axis(fallback) == fallback);  // too little travel yet
  }
  REQUIRE(estimator.hasEstimate());
  const Eigen::Vector3d estimate = estimator.axis(fallback);
  // theta = (c - q) / L: 0.01 mm of centre noise over L = 300 mm is 5e-5 rad per ring, and the
  // start's 40 mm line fit (1.4e-4 rad per axis) has decayed to ~40 % after 260 mm: 3e-4 is
  // about 3 sigma.
  CHECK(std::acos(std::min(1.0, estimate.dot(axis))) < 3e-4);
}

TEST_CASE("the axis estimate separates tilt from a turning heading", "[profile][axis]") {
  // Exact kinematics: q' = theta(s), c = q + L theta, with a steering oscillation of 1.5 deg
  // amplitude and 1.2 m period on top of a 3 deg yaw and -2 deg pitch.
  const double lever = 300.0;
  const double period = 1200.0;
  auto theta = [&](double s) {
    return Eigen::Vector2d(std::tan(3.0 * kPi / 180.0) + 0.026 * std::sin(2.0 * kPi * s / period),
                           std::tan(-2.0 * kPi / 180.0));
  };
  AxisEstimator estimator(AxisEstimatorOptions{});
  Eigen::Vector2d q(15.0, -10.0);
  std::mt19937 random(4);
  std::normal_distribution<double> noise(0.0, 0.01);
  double worstDeg = 0.0;
  for (int frame = 0; frame <= 1500; ++frame) {
    const double s = frame * 1.0;
    if (frame > 0) q += 0.5 * (theta(s - 1.0) + theta(s));  // trapezoid on q' = theta
    const Eigen::Vector2d c = q + lever * theta(s);
    estimator.addRing(s, Eigen::Vector3d(c.x() + noise(random), c.y() + noise(random), lever));
    // The start-up error (a straight-line fit ignores the turning) decays as exp(-s / L).
    if (frame < 900) continue;
    const Eigen::Vector3d estimate = estimator.axis(Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d truth = Eigen::Vector3d(theta(s).x(), theta(s).y(), 1.0).normalized();
    worstDeg = std::max(worstDeg, std::acos(std::min(1.0, estimate.dot(truth))) * 180.0 / kPi);
  }
  // After 3 L the start-up error is below exp(-3) of L theta' (2.3 deg): 0.12 deg; noise adds
  // ~0.01 deg.
  CHECK(worstDeg < 0.15);
}

TEST_CASE("standing water at the invert is found and left out of the wall", "[profile][section]") {
  // Water 28 mm deep: the laser draws a flat chord over 73 deg at the bottom.
  const double radius = 150.0, depth = 28.0;
  auto section = makeSection(3000, radius, radius, tiltedRig(0.0, 0.0, {0.0, 0.0, 0.0}), 300.0, 0.1,
                             [](double) { return 0.0; });
  const double surface = radius - depth;  // v of the water surface below the centre
  int underWater = 0;
  for (RingPoint& point : section.ring.points) {
    const double x = static_cast<double>(point.positionMm.x());
    const double y = static_cast<double>(point.positionMm.y());
    if (y > surface) {
      // The ray to this wall point meets the water surface first: put the point on it.
      point.positionMm.x() = static_cast<float>(x * surface / y);
      point.positionMm.y() = static_cast<float>(surface);
      ++underWater;
    }
  }
  CrossSectionFitter fitter(1024, CrossSectionOptions{});
  const CrossSection fit =
      fitter.fit(section.ring, Eigen::Vector3d::UnitZ(), {Eigen::Vector3d::UnitZ(), -300.0});
  REQUIRE(fit.valid);
  CHECK(section.ring.diameterMm == Approx(300.0).margin(0.05));
  CHECK(section.ring.waterDepthMm == Approx(depth).margin(0.2));
  int left = 0;
  for (const RingPoint& point : section.ring.points) {
    if (point.valid && static_cast<double>(point.positionMm.y()) > surface - 0.5) ++left;
  }
  // Only the points where the surface meets the wall (within the line tolerance) may remain.
  CHECK(left < underWater / 50);
  CHECK(section.ring.coveragePct == Approx(100.0 * (3000 - underWater) / 3000.0).margin(1.0));
}

namespace {

struct ArcScore {
  double worstDiameterErrorMm = 0.0;
  double worstCentreErrorMm = 0.0;
  double worstOvalityErrorPct = 0.0;
};

// Rings of a 2 % oval 300 mm pipe with a 4 mm protrusion and a 2 mm hole, 0.1 mm noise, seen
// by a rig yawed and pitched in it, 3 mm apart; after `fullRings` whole rings only the arc of
// `arcDeg` centred on `keptClockDeg` is measured (water, faint sectors, occlusion hide the rest).
// Scores the partial rings against the truth.
ArcScore scorePartialArcs(double arcDeg, double keptClockDeg, int fullRings, unsigned seed) {
  const double a = 151.5, b = 148.5;  // 2 % oval
  const double trueDiameter = a + b;
  const double trueOvalityPct = 100.0 * (a - b) / (a + b);
  auto defect = [](double clock) {
    const double deg = std::fmod(clock * 180.0 / kPi + 360.0, 360.0);
    if (deg > 40.0 && deg < 60.0) return -4.0;
    if (deg > 300.0 && deg < 306.0) return 2.0;
    return 0.0;
  };
  CrossSectionFitter fitter(1024, CrossSectionOptions{});
  const geometry::Plane plane{Eigen::Vector3d::UnitZ(), -300.0};
  ArcScore score;
  for (int k = 0; k < fullRings + 20; ++k) {
    auto section = makeSection(3000, a, b, tiltedRig(3.0, -2.0, {-8.0, 6.0, 0.0}), 300.0, 0.1,
                               defect, seed * 1000u + static_cast<unsigned>(k));
    section.ring.distanceMm = 3.0 * k;
    const bool partial = k >= fullRings;
    if (partial) {
      for (std::size_t i = 0; i < section.ring.points.size(); ++i) {
        // Ray i is at image clock 360 i / N; the rig is tilted only a few degrees.
        const double clock = 360.0 * static_cast<double>(i) / 3000.0;
        const double fromKept = std::abs(std::remainder(clock - keptClockDeg, 360.0));
        if (fromKept > 0.5 * arcDeg) section.ring.points[i].valid = false;
      }
    }
    const CrossSection fit = fitter.fit(section.ring, section.axisInRig, plane);
    REQUIRE(fit.valid);
    if (!partial) continue;
    score.worstDiameterErrorMm =
        std::max(score.worstDiameterErrorMm, std::abs(section.ring.diameterMm - trueDiameter));
    score.worstCentreErrorMm =
        std::max(score.worstCentreErrorMm, (section.ring.centerMm - section.centreInRig).norm());
    score.worstOvalityErrorPct =
        std::max(score.worstOvalityErrorPct, std::abs(section.ring.ovalityPct - trueOvalityPct));
  }
  return score;
}

}  // namespace

TEST_CASE("a fit on a partial arc down to 180 degrees does not drift", "[profile][section]") {
  // Measured worst errors over 20 partial rings (two seeds, three arcs kept), the free oval fit
  // -> with the ovality prior: 180 deg: diameter 0.09-0.27 -> 0.04-0.15 mm, centre 0.09-0.24
  // -> 0.04-0.13 mm; 225 deg: diameter 0.04-0.06 -> 0.02-0.04 mm.
  // The arc kept: the crown (water over the invert), a side (a wall sector too faint).
  for (const double keptClock : {0.0, 90.0, 250.0}) {
    for (const double arc : {360.0, 270.0, 225.0, 180.0}) {
      for (const unsigned seed : {1u, 2u}) {
        const ArcScore score = scorePartialArcs(arc, keptClock, 10, seed);
        INFO("arc " << arc << " deg about clock " << keptClock << ", seed " << seed);
        CHECK(score.worstDiameterErrorMm < 0.2);
        CHECK(score.worstCentreErrorMm < 0.3);
        CHECK(score.worstOvalityErrorPct < 0.1);
      }
    }
  }
}

TEST_CASE("a change of pipe shows at once despite the ovality prior", "[profile][section]") {
  // 2 % oval 300 mm pipe, then a round one (a new pipe section), then a 290 mm one: each first
  // ring of the new pipe must already be right, on full rings and on half rings alike.
  struct Pipe {
    double a, b;
  };
  for (const double arc : {360.0, 200.0}) {
    CrossSectionFitter fitter(1024, CrossSectionOptions{});
    const geometry::Plane plane{Eigen::Vector3d::UnitZ(), -300.0};
    int k = 0;
    for (const Pipe pipe : {Pipe{151.5, 148.5}, Pipe{150.0, 150.0}, Pipe{145.0, 145.0}}) {
      for (int ring = 0; ring < 8; ++ring, ++k) {
        auto section = makeSection(
            3000, pipe.a, pipe.b, tiltedRig(2.0, 1.0, {4.0, -3.0, 0.0}), 300.0, 0.1,
            [](double) { return 0.0; }, static_cast<unsigned>(k + 7));
        section.ring.distanceMm = 3.0 * k;
        // The first pipe's rings are whole; the others lose the invert beyond `arc`.
        if (pipe.a != 151.5) {
          for (std::size_t i = 0; i < section.ring.points.size(); ++i) {
            const double clock = 360.0 * static_cast<double>(i) / 3000.0;
            if (std::abs(std::remainder(clock, 360.0)) > 0.5 * arc) {
              section.ring.points[i].valid = false;
            }
          }
        }
        REQUIRE(fitter.fit(section.ring, section.axisInRig, plane).valid);
        INFO("arc " << arc << ", pipe " << pipe.a << " x " << pipe.b << ", ring " << ring);
        CHECK(section.ring.diameterMm == Approx(pipe.a + pipe.b).margin(0.2));
        CHECK(section.ring.ovalityPct ==
              Approx(100.0 * (pipe.a - pipe.b) / (pipe.a + pipe.b)).margin(0.1));
      }
    }
  }
}

namespace {

// Exact kinematics of a side-slipping crawler in a straight pipe: the axis line in the rig
// frame is q + t (theta, 1); the rig travels along (beta, 1), so q' = theta - beta; the ring
// centre is c = q + L theta. Returns the worst axis error (deg) after `settleMm` of travel,
// with the estimator given the travel direction or not.
double worstAxisErrorDeg(double slipDeg, double slipPeriodMm, bool measuredTravel, unsigned seed) {
  const double lever = 300.0;
  const double settleMm = 900.0;
  auto theta = [&](double s) {
    return Eigen::Vector2d(std::tan(3.0 * kPi / 180.0) + 0.017 * std::sin(2.0 * kPi * s / 900.0),
                           std::tan(-2.0 * kPi / 180.0));
  };
  auto beta = [&](double s) {
    return Eigen::Vector2d(std::tan(slipDeg * kPi / 180.0 * std::sin(2.0 * kPi * s / slipPeriodMm)),
                           0.0);
  };
  AxisEstimator estimator(AxisEstimatorOptions{});
  Eigen::Vector2d q(-5.0, 4.0);
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::normal_distribution<double> travelNoise(0.0, 0.002);  // VO direction noise, rad
  double worstDeg = 0.0;
  for (int frame = 0; frame <= 1800; ++frame) {
    const double s = frame * 1.0;
    if (frame > 0) {
      q += 0.5 * (theta(s - 1.0) - beta(s - 1.0) + theta(s) - beta(s));  // trapezoid
      if (measuredTravel) {
        const Eigen::Vector2d b = beta(s - 0.5);
        estimator.setTravelDirection(
            Eigen::Vector3d(b.x() + travelNoise(random), b.y() + travelNoise(random), 1.0));
      }
    }
    const Eigen::Vector2d c = q + lever * theta(s);
    estimator.addRing(s, Eigen::Vector3d(c.x() + noise(random), c.y() + noise(random), lever));
    if (s < settleMm) continue;
    const Eigen::Vector3d estimate = estimator.axis(Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d truth = Eigen::Vector3d(theta(s).x(), theta(s).y(), 1.0).normalized();
    worstDeg = std::max(worstDeg, std::acos(std::min(1.0, estimate.dot(truth))) * 180.0 / kPi);
  }
  return worstDeg;
}

}  // namespace

TEST_CASE("a side-slipping crawler's axis comes from its measured travel direction",
          "[profile][axis]") {
  for (const unsigned seed : {1u, 2u}) {
    for (const double period : {1200.0, 2000.0}) {
      INFO("seed " << seed << ", slip period " << period << " mm");
      // The no-slip model takes the slip for tilt: its error follows beta (up to 2 deg).
      CHECK(worstAxisErrorDeg(2.0, period, false, seed) > 1.0);
      // With the travel direction measured, only the filter's lag and the noise remain.
      CHECK(worstAxisErrorDeg(2.0, period, true, seed) < 0.15);
      // Without slip both agree.
      CHECK(worstAxisErrorDeg(0.0, period, true, seed) < 0.15);
    }
  }
}

namespace {

struct ObliqueScore {
  int rings = 0;
  double diameterBiasMm = 0.0;
  double worstOvalityErrorPct = 0.0;
};

// oblique_oval_300 (yaw 3 deg, pitch -2 deg, 3 % oval, side-slip up to 2 deg), run for 800 mm,
// every 5th frame measured; when `measuredTravel`, the scan core gets the rig's true travel
// direction between the measured frames (what the visual odometry measures). Scored after the
// first 300 mm.
ObliqueScore scoreObliqueOval(std::uint64_t seed, double slipPeriodMm, bool measuredTravel) {
  sim::ScenarioParams params = sim::makeScenario("oblique_oval_300");
  params.seed = seed;
  params.frameCount = 800;  // the 3 deg yaw takes the rig 42 mm across the pipe
  params.motion.sideSlipPeriodMm = slipPeriodMm;
  sim::Simulator simulator(params);
  ScanCoreOptions options;
  options.rayCount = 1500;
  ScanCore core(simulator.rig(), options);
  FrameSet frame;
  RingScan ring;
  ObliqueScore score;
  sim::FrameTruth previous;
  double sumError = 0.0;
  for (std::int64_t index = 0; index < params.frameCount; index += 5) {
    simulator.render(index, frame);
    const sim::FrameTruth truth = simulator.truth(index);
    if (measuredTravel && index > 0) {
      const Eigen::Vector3d travelInPipe =
          truth.pipeFromRig.translation - previous.pipeFromRig.translation;
      core.setTravelDirection(previous.pipeFromRig.rotation.transpose() * travelInPipe);
    }
    previous = truth;
    core.process(frame, ring);
    if (!ring.valid || truth.distanceMm < 300.0) continue;
    ++score.rings;
    sumError += ring.diameterMm - truth.meanDiameterMm;
    score.worstOvalityErrorPct =
        std::max(score.worstOvalityErrorPct, std::abs(ring.ovalityPct - params.pipe.ovalityPct));
  }
  score.diameterBiasMm = score.rings > 0 ? sumError / score.rings : 0.0;
  return score;
}

}  // namespace

TEST_CASE(
    "an oblique oval pipe seen by a side-slipping crawler is measured perpendicular to "
    "its axis when the travel direction is measured",
    "[profile][axis][slow]") {
  for (const auto& [seed, period] : {std::pair<std::uint64_t, double>{1, 1200.0}, {2, 800.0}}) {
    const ObliqueScore measured = scoreObliqueOval(seed, period, true);
    INFO("seed " << seed << ", slip period " << period << " mm: " << measured.rings
                 << " rings, bias " << measured.diameterBiasMm << " mm, ovality worst "
                 << measured.worstOvalityErrorPct << " %");
    REQUIRE(measured.rings > 80);
    // Issue 13's bars are 0.2 mm and 0.1 %. Measured: bias 0.002 / 0.0005 mm, ovality worst
    // 0.002 %; the no-slip model gave -0.17 / -0.04 mm and 0.08 / 0.07 % on the same runs, so
    // a quarter of the bars still tells the two apart.
    CHECK(std::abs(measured.diameterBiasMm) <= 0.05);
    CHECK(measured.worstOvalityErrorPct <= 0.025);
  }
}
