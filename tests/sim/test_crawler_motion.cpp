// The crawler's motion against its own ground truth: wheel slip over stretches, stops and
// reversals, side-slip, vibration; and the cameras' timing: the right exposure later than the
// left, the colour camera at its own rate.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <catch2/catch.hpp>

#include "../../src/sim/crawler_clock.h"
#include "pipescan/sim/robot_trajectory.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"

using namespace pipescan;
using namespace pipescan::sim;

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;
constexpr double kMmPerCount = std::numbers::pi * 70.0 / 4096.0;  // the built-in rigs' encoder

// The scenario's crawler alone (no cameras): its trajectory and exposure clock.
struct Crawler {
  ScenarioParams params;
  RobotTrajectory trajectory;
  detail::CrawlerClock clock;
  explicit Crawler(const ScenarioParams& p)
      : params(p),
        trajectory(p.motion, p.rig.mmPerCount(), p.seed, 20000.0),
        clock(params, trajectory) {}
};

double horizontalHeadingDeg(const Eigen::Vector3d& direction) {
  return std::atan2(direction.x(), direction.z()) / kRadPerDeg;
}

}  // namespace

TEST_CASE("attitudeOf inverts rotationFromYawPitchRoll", "[sim][motion]") {
  for (const double yaw : {-30.0, 0.0, 3.0, 170.0}) {
    for (const double pitch : {-60.0, -2.0, 0.0, 45.0}) {
      for (const double roll : {-120.0, 0.0, 6.0, 179.0}) {
        const Attitude a = detail::attitudeOf(geometry::rotationFromYawPitchRoll(yaw, pitch, roll));
        CHECK((geometry::rotationFromYawPitchRoll(a.yawDeg, a.pitchDeg, a.rollDeg) -
               geometry::rotationFromYawPitchRoll(yaw, pitch, roll))
                  .norm() < 1e-12);
      }
    }
  }
}

TEST_CASE("in a slip stretch the encoder over-reads by the stated share, elsewhere it matches",
          "[sim][motion][slip]") {
  struct Case {
    double fromMm, toMm, overRead;
  };
  for (const Case c : {Case{200.0, 700.0, 0.15}, Case{50.0, 130.0, 0.05}, Case{400.0, 410.0, 0.4},
                       Case{0.0, 900.0, 0.01}}) {
    ScenarioParams params = makeScenario("clean_300");
    params.motion.slipStretches = {{c.fromMm, c.toMm, c.overRead}};
    params.motion.speedMmPerS = 60.0;
    const Crawler crawler(params);
    INFO("stretch " << c.fromMm << ".." << c.toMm << " over-read " << c.overRead);
    // Frames 2 mm apart: each count step the encoder makes is the odometer's, quantised.
    for (std::int64_t frame = 0; frame < 500; ++frame) {
      const double s0 = crawler.clock.left(frame).pathMm;
      const double s1 = crawler.clock.left(frame + 1).pathMm;
      const double encoderMm = static_cast<double>(crawler.trajectory.encoderCounts(s1) -
                                                   crawler.trajectory.encoderCounts(s0)) *
                               kMmPerCount;
      // Inside the stretch the wheel rolls (1 + over-read) per true mm; the frame pair may
      // straddle an end: the true path inside the stretch is what counts.
      const double inside = std::max(0.0, std::min(s1, c.toMm) - std::max(s0, c.fromMm));
      const double expected = (s1 - s0) + c.overRead * inside;
      CHECK(std::abs(encoderMm - expected) <= kMmPerCount + 1e-9);
      const double mid = 0.5 * (s0 + s1);
      const bool in = mid >= c.fromMm && mid < c.toMm;
      CHECK(crawler.trajectory.overReadAt(mid) == (in ? c.overRead : 0.0));
    }
    // Over the whole stretch: the encoder says (1 + over-read) x its length.
    const double stretchMm = static_cast<double>(crawler.trajectory.encoderCounts(c.toMm) -
                                                 crawler.trajectory.encoderCounts(c.fromMm)) *
                             kMmPerCount;
    CHECK(stretchMm == Approx((1.0 + c.overRead) * (c.toMm - c.fromMm)).margin(kMmPerCount));
  }
  // With the random walk on top (2 mm / sqrt(m)) the stretch's over-read still shows: over a
  // 1 m stretch of 15 % the excess is 150 mm +- the walk (4 sigma = 8 mm) for every seed.
  for (std::uint64_t seed : {1u, 2u, 3u, 17u}) {
    MotionParams motion;
    motion.slipNoiseMmPerSqrtM = 2.0;
    motion.slipStretches = {{1000.0, 2000.0, 0.15}};
    const RobotTrajectory trajectory(motion, kMmPerCount, seed, 3000.0);
    const double excess =
        static_cast<double>(trajectory.encoderCounts(2000.0) - trajectory.encoderCounts(1000.0)) *
            kMmPerCount -
        1000.0;
    CHECK(std::abs(excess - 150.0) < 8.0);
  }
}

TEST_CASE("the crawler stops, backs up and drives on, retracing its path", "[sim][motion]") {
  struct Case {
    double speed, fps, stopAt, stopS, reverseAt, backMm;
  };
  for (const Case c :
       {Case{30.0, 30.0, 100.0, 1.5, 200.0, 60.0}, Case{50.0, 25.0, 300.0, 0.4, 120.0, 100.0},
        Case{80.0, 30.0, 150.0, 2.0, 150.0, 40.0}}) {
    ScenarioParams params = makeScenario("tilted_oval_300");
    params.motion.speedMmPerS = c.speed;
    params.fps = c.fps;
    params.motion.stops = {{c.stopAt, c.stopS}};
    params.motion.reversals = {{c.reverseAt, c.backMm}};
    const Crawler crawler(params);
    INFO("speed " << c.speed << " fps " << c.fps << " stop at " << c.stopAt);
    const auto& events = crawler.clock.timeline().events();
    REQUIRE(events.size() == 2);
    // The stop comes first unless the reversal's place is reached first.
    const bool stopFirst = c.stopAt <= c.reverseAt;
    const detail::DriveEvent& stop = events[stopFirst ? 0 : 1];
    const detail::DriveEvent& reversal = events[stopFirst ? 1 : 0];
    CHECK(stop.kind == detail::DriveEvent::Kind::Stop);
    CHECK(stop.toS - stop.fromS == Approx(c.stopS));
    CHECK(reversal.kind == detail::DriveEvent::Kind::Reversal);
    CHECK(reversal.toS - reversal.fromS == Approx(2.0 * c.backMm / c.speed));
    CHECK(stop.atPathMm == Approx(c.stopAt));
    // Sample the whole programme frame by frame.
    const std::int64_t frames = static_cast<std::int64_t>(std::ceil(
        (std::max(c.stopAt, c.reverseAt) / c.speed + c.stopS + 2.0 * c.backMm / c.speed + 1.0) *
        c.fps));
    double lowestAfterTurn = 1e300;
    for (std::int64_t f = 0; f + 1 < frames; ++f) {
      const detail::Exposure now = crawler.clock.left(f);
      const detail::Exposure next = crawler.clock.left(f + 1);
      CHECK(next.timestampNs > now.timestampNs);
      const double t = now.timeS;
      const std::int64_t countsNow = crawler.trajectory.encoderCounts(now.pathMm);
      const std::int64_t countsNext = crawler.trajectory.encoderCounts(next.pathMm);
      if (t >= stop.fromS && next.timeS <= stop.toS) {
        CHECK(now.speedMmPerS == 0.0);
        CHECK(next.pathMm == now.pathMm);
        CHECK(countsNext == countsNow);
      } else if (t >= reversal.fromS && next.timeS <= reversal.fromS + c.backMm / c.speed) {
        CHECK(now.speedMmPerS == -c.speed);
        CHECK(next.pathMm < now.pathMm);
        CHECK(countsNext <= countsNow);
        lowestAfterTurn = std::min(lowestAfterTurn, next.pathMm);
      } else if (t >= 0.0 && next.timeS <= std::min(stop.fromS, reversal.fromS)) {
        CHECK(next.pathMm - now.pathMm == Approx(c.speed / c.fps));
      }
    }
    CHECK(lowestAfterTurn == Approx(c.reverseAt - c.backMm).margin(c.speed / c.fps));
    // Backing up retraces the path: each position while reversing lies on the curve driven
    // forward before (within half a frame's travel of a forward frame's position).
    const std::int64_t turnFrame = static_cast<std::int64_t>(std::ceil(reversal.fromS * c.fps));
    for (std::int64_t f = turnFrame + 1; f < turnFrame + c.backMm / c.speed * c.fps; f += 3) {
      const Eigen::Vector3d back = crawler.clock.left(f).pipeFromRig.translation;
      double nearest = 1e300;
      for (std::int64_t g = 0; g < turnFrame; ++g) {
        nearest = std::min(nearest, (crawler.clock.left(g).pipeFromRig.translation - back).norm());
      }
      CHECK(nearest <= 0.5 * c.speed / c.fps + 1e-9);
    }
  }
}

TEST_CASE("with side-slip the path heads the truth's angle right of the body axis",
          "[sim][motion]") {
  struct Case {
    double slipDeg, periodMm, yawDeg, yawDriftDeg;
  };
  for (const Case c :
       {Case{2.0, 1500.0, 0.0, 0.0}, Case{-1.5, 700.0, 3.0, 0.0}, Case{0.5, 400.0, -2.0, 1.0}}) {
    MotionParams motion;
    motion.sideSlipDeg = c.slipDeg;
    motion.sideSlipPeriodMm = c.periodMm;
    motion.yawDeg = c.yawDeg;
    motion.yawDriftDeg = c.yawDriftDeg;
    motion.yawDriftPeriodMm = 900.0;
    motion.rollDeg = 20.0;  // side-slip is across the invert whatever the roll
    const RobotTrajectory trajectory(motion, kMmPerCount, 1, 2000.0);
    double largest = 0.0;
    for (double s = 10.0; s < 2400.0; s += 37.0) {  // beyond the tabulated range too
      const double h = 0.01;
      const Eigen::Vector3d velocity =
          trajectory.pipeFromRig(s + h).translation - trajectory.pipeFromRig(s - h).translation;
      const Eigen::Vector3d body = trajectory.pipeFromRig(s).rotation.col(2);
      const double slip = horizontalHeadingDeg(velocity) - horizontalHeadingDeg(body);
      INFO("side-slip " << c.slipDeg << " at s = " << s);
      CHECK(slip == Approx(trajectory.sideSlipDeg(s)).margin(1e-5));
      CHECK(std::abs(trajectory.sideSlipDeg(s)) <= std::abs(c.slipDeg) + 1e-12);
      largest = std::max(largest, std::abs(slip));
    }
    // Sampled densely over more than a period: the path reaches the stated angle.
    CHECK(largest == Approx(std::abs(c.slipDeg)).epsilon(0.02));
  }
}

TEST_CASE("vibration shakes the pose by the stated rms at the stated frequency, not when stopped",
          "[sim][motion][vibration]") {
  struct Case {
    double mm, deg, hz;
    std::uint64_t seed;
  };
  for (const Case c :
       {Case{0.2, 0.1, 25.0, 1}, Case{0.05, 0.3, 60.0, 7}, Case{1.0, 0.02, 10.0, 3}}) {
    ScenarioParams shaking = makeScenario("clean_300");
    shaking.seed = c.seed;
    shaking.fps = 500.0;  // well above the vibration, to see its frequency
    shaking.motion.vibrationMm = c.mm;
    shaking.motion.vibrationDeg = c.deg;
    shaking.motion.vibrationHz = c.hz;
    shaking.motion.stops = {{300.0, 2.0}};  // 10 s of driving, then 2 s standing still
    const Crawler crawler(shaking);
    INFO("vibration " << c.mm << " mm " << c.deg << " deg " << c.hz << " Hz");
    double sumMm2 = 0.0;
    double sumDeg2 = 0.0;
    int crossings = 0;
    double previous = 0.0;
    int samples = 0;
    for (std::int64_t f = 0; f < 5000; ++f) {  // the first 10 s, driving
      const detail::Exposure e = crawler.clock.left(f);
      const geometry::RigidTransform base = crawler.trajectory.pipeFromRig(e.pathMm);
      const geometry::RigidTransform jitter = base.inverse() * e.pipeFromRig;
      const Attitude a = detail::attitudeOf(jitter.rotation);
      sumMm2 += jitter.translation.squaredNorm() / 3.0;
      sumDeg2 += (a.yawDeg * a.yawDeg + a.pitchDeg * a.pitchDeg + a.rollDeg * a.rollDeg) / 3.0;
      if (f > 0 && (jitter.translation.x() > 0.0) != (previous > 0.0)) ++crossings;
      previous = jitter.translation.x();
      ++samples;
    }
    // The tones are spaced >= 1/8 of the frequency apart: over 10 s their cross terms average
    // to a few % of the power, so the rms is the stated one within 10 %.
    CHECK(std::sqrt(sumMm2 / samples) == Approx(c.mm).epsilon(0.1));
    CHECK(std::sqrt(sumDeg2 / samples) == Approx(c.deg).epsilon(0.1));
    // Tones in [0.6, 1.6] x the frequency: a zero crossing rate of 2 x their rms frequency.
    CHECK(crossings >= static_cast<int>(10.0 * 2.0 * 0.6 * c.hz));
    CHECK(crossings <= static_cast<int>(10.0 * 2.0 * 1.6 * c.hz) + 1);
    // Standing still: no vibration (the motors are off), the pose is the path's exactly.
    for (std::int64_t f = 5100; f < 5900; f += 50) {
      const detail::Exposure e = crawler.clock.left(f);
      CHECK(e.speedMmPerS == 0.0);
      CHECK((e.pipeFromRig.translation - crawler.trajectory.pipeFromRig(e.pathMm).translation)
                .norm() == 0.0);
    }
  }
}

TEST_CASE("the right camera exposes later: its pose is the left's moved by velocity x offset",
          "[sim][timing]") {
  // Driving straight at 30 mm/s (defects_300: offset, roll): the right camera's rig pose is the
  // left's moved along the path by speed x offset, the rotation the same.
  for (const double offsetMs : {0.5, 2.0, 5.0, -3.0, 10.0}) {
    ScenarioParams params = makeScenario("defects_300");
    params.timing.rightOffsetMs = offsetMs;
    const Crawler crawler(params);
    for (std::int64_t frame : {0, 3, 40, 211}) {
      INFO("offset " << offsetMs << " ms, frame " << frame);
      const detail::Exposure left = crawler.clock.left(frame);
      const detail::Exposure right = crawler.clock.right(frame);
      CHECK(right.timestampNs - left.timestampNs == std::llround(offsetMs * 1e6));
      const Eigen::Vector3d velocity = 30.0 * left.pipeFromRig.rotation.col(2);
      const Eigen::Vector3d moved = right.pipeFromRig.translation - left.pipeFromRig.translation;
      CHECK((moved - velocity * 1e-3 * offsetMs).norm() < 1e-9);
      CHECK((right.pipeFromRig.rotation - left.pipeFromRig.rotation).norm() < 1e-12);
    }
  }
  // Vibrating, the offset is a time, not a distance: the right pose of frame k, 1/300 s after
  // the left, is the left pose a 300 fps camera takes at that instant (its frame 10 k + 1).
  for (const double hz : {20.0, 45.0}) {
    ScenarioParams params = makeScenario("tilted_oval_300");
    params.motion.vibrationMm = 0.3;
    params.motion.vibrationDeg = 0.15;
    params.motion.vibrationHz = hz;
    params.timing.rightOffsetMs = 1000.0 / 300.0;
    const Crawler crawler(params);
    ScenarioParams fast = params;
    fast.fps = 300.0;
    fast.timing.rightOffsetMs = 0.0;
    const Crawler camera300(fast);
    double largestMoveMm = 0.0;
    for (std::int64_t frame : {0, 7, 100, 299}) {
      INFO(hz << " Hz, frame " << frame);
      const geometry::RigidTransform right = crawler.clock.right(frame).pipeFromRig;
      const geometry::RigidTransform same = camera300.clock.left(10 * frame + 1).pipeFromRig;
      CHECK((right.translation - same.translation).norm() < 1e-9);
      CHECK((right.rotation - same.rotation).norm() < 1e-12);
      largestMoveMm =
          std::max(largestMoveMm,
                   (right.translation - crawler.clock.left(frame).pipeFromRig.translation).norm());
    }
    CHECK(largestMoveMm > 0.1);  // 30 mm/s x 3.3 ms, plus the shaking
  }
}

TEST_CASE("the colour camera runs at its own rate, with its own timestamps", "[sim][timing]") {
  struct Case {
    double rgbFps, offsetMs;
  };
  for (const Case c : {Case{15.0, 0.0}, Case{15.0, 12.0}, Case{12.5, 7.0}, Case{24.0, 30.0}}) {
    ScenarioParams params = makeScenario("clean_300");
    params.timing.rgbFps = c.rgbFps;
    params.timing.rgbOffsetMs = c.offsetMs;
    const Crawler crawler(params);
    INFO("colour at " << c.rgbFps << " fps from " << c.offsetMs << " ms");
    std::int64_t expected = 0;  // the next colour frame the sets must carry
    int fresh = 0;
    for (std::int64_t frame = 0; frame < 300; ++frame) {
      const std::int64_t setNs = crawler.clock.left(frame).timestampNs;
      const std::optional<std::int64_t> colour = crawler.clock.colourFrame(frame);
      // The newest colour frame exposed by the set's time, by the colour camera's clock alone.
      std::int64_t newest = -1;
      while (std::llround(c.offsetMs * 1e6 + static_cast<double>(newest + 1) * 1e9 / c.rgbFps) <=
             setNs) {
        ++newest;
      }
      if (newest >= expected) {
        REQUIRE(colour);
        CHECK(*colour == newest);
        const detail::Exposure e = crawler.clock.colour(*colour);
        CHECK(e.timestampNs ==
              std::llround(c.offsetMs * 1e6 + static_cast<double>(*colour) * 1e9 / c.rgbFps));
        CHECK(e.timestampNs <= setNs);
        CHECK(e.pathMm == Approx(30.0 * e.timestampNs * 1e-9).margin(1e-6));
        expected = newest + 1;
        ++fresh;
      } else {
        CHECK_FALSE(colour);
      }
    }
    // 10 s of sets: about rgb_fps x 10 colour images (a slower camera: never more than one per
    // set).
    CHECK(std::abs(fresh - c.rgbFps * 10.0) <= 1.0);
  }
}
