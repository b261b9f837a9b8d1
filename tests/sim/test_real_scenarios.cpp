// The real-world scenarios: listed with their descriptions, saved and read back whole, and the
// stripe self-check (true ring points projected through the rig on the rendered stripe's
// centre) wherever their ring is not clipped, reflected or shadowed; each camera at its own
// exposure's instant.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"
#include "sim_test_support.h"
#include "support/temp_dir.h"

using namespace pipescan;
using namespace pipescan::sim;
using pipescan::sim::testing::cutAcross;
using pipescan::sim::testing::laserDifference;
using pipescan::sim::testing::noiseFree;
using pipescan::sim::testing::ringNormal;

namespace {

const std::vector<std::string> kRealScenarios = {"real_300", "slip_5m",        "oblique_oval_300",
                                                 "pits_600", "wet_debris_300", "shaky_300"};

struct SelfCheck {
  double meanPx = 1e9;
  double worstPx = 1e9;
  int points = 0;
};

// Stripe centre offsets at the clean true points of one image: `on` - `off` sampled along the
// ring's normal at each point's pixel.
SelfCheck selfCheck(const cv::Mat& on, const cv::Mat& off, const std::vector<TrueRingPoint>& points,
                    bool left) {
  const cv::Mat light = laserDifference(on, off);
  std::vector<Eigen::Vector2d> pixels;
  for (const TrueRingPoint& p : points) pixels.push_back(left ? p.leftPixel : p.rightPixel);
  SelfCheck check;
  double sum = 0.0;
  double worst = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const TrueRingPoint& p = points[k];
    const bool visible = left ? p.visibleLeft : p.visibleRight;
    if (!visible || p.saturated || p.reflected || p.shadowed || p.crowded || p.deviationMm != 0.0) {
      continue;
    }
    const sim::testing::StripeCut cut = cutAcross(light, pixels[k], ringNormal(pixels, k));
    if (!(cut.peak > 5.0)) continue;
    sum += std::abs(cut.centroidPx);
    worst = std::max(worst, std::abs(cut.centroidPx));
    ++n;
  }
  if (n > 0) check = {sum / n, worst, n};
  return check;
}

// The scenario noise-free with the speckle off (speckle moves a stripe's centre by design: a
// scan core meets it; the self-check is about geometry), and the same with the laser off in
// `frame`: the difference of their renders is the laser light of the very same pose.
struct OnOffPair {
  ScenarioParams on, off;
};

OnOffPair onOffPair(const std::string& name, std::int64_t frame) {
  OnOffPair pair;
  pair.on = noiseFree(name);
  pair.on.imaging.renderRgb = false;
  pair.on.speckle.contrast = 0.0;
  pair.off = pair.on;
  pair.off.harsh.laserOffFrames = {frame};
  return pair;
}

// `minimumPoints`: of 1440 true points, how many must be clean (wet scenarios flag most: the
// water's mirror lays its light along the crown's ring, the hot sectors clip).
void checkScenario(const std::string& name, std::int64_t frame, int minimumPoints) {
  const OnOffPair pair = onOffPair(name, frame);
  Simulator lit(pair.on);
  Simulator dark(pair.off);
  FrameSet on, off;
  lit.render(frame, on);
  dark.render(frame, off);
  const std::vector<TrueRingPoint> points = lit.trueRingPoints(frame, 1440);
  const SelfCheck left = selfCheck(on.left, off.left, points, true);
  const SelfCheck right = selfCheck(on.right, off.right, points, false);
  int flagged = 0;
  for (const TrueRingPoint& p : points) {
    flagged += p.saturated || p.reflected || p.shadowed || p.crowded;
  }
  std::printf(
      "self-check %-17s frame %4lld: left mean %.4f px worst %.3f (%d points), right mean "
      "%.4f px worst %.3f (%d points); %d points clipped, reflected, shadowed or crowded\n",
      name.c_str(), static_cast<long long>(frame), left.meanPx, left.worstPx, left.points,
      right.meanPx, right.worstPx, right.points, flagged);
  INFO(name << " frame " << frame);
  CHECK(left.points >= minimumPoints);
  CHECK(right.points >= minimumPoints);
  CHECK(left.meanPx < 0.05);
  CHECK(right.meanPx < 0.05);
  CHECK(left.worstPx < 0.3);
  CHECK(right.worstPx < 0.3);
}

}  // namespace

TEST_CASE("the real-world scenarios are listed, described and read back whole", "[sim][scenario]") {
  const std::string help = scenarioHelp();
  const pipescan::testing::TempDir dir("pipescan-sim-real");
  for (const std::string& name : kRealScenarios) {
    INFO(name);
    CHECK(std::find(scenarioNames().begin(), scenarioNames().end(), name) != scenarioNames().end());
    const ScenarioParams original = makeScenario(name);
    CHECK(help.find(name + ": " + original.description) != std::string::npos);
    // pits_600 needs no new key: small deep pits are corrosion pits of version 1.
    CHECK(hasExtendedEffects(original) == (name != "pits_600"));
    saveScenarioFile(original, dir / (name + ".yaml"));
    ScenarioParams loaded = makeScenario("clean_300");
    applyScenarioFile(loaded, dir / (name + ".yaml"));
    CHECK(loaded.frameCount == original.frameCount);
    CHECK(loaded.motion == original.motion);
    CHECK(loaded.ring == original.ring);
    CHECK(loaded.bloom == original.bloom);
    CHECK(loaded.speckle == original.speckle);
    CHECK(loaded.reflection == original.reflection);
    CHECK(loaded.invert == original.invert);
    CHECK(loaded.timing == original.timing);
    CHECK(loaded.pipe.defects.size() == original.pipe.defects.size());
  }
  // real_300's ring varies 20:1 around the ring (the brief's "up to 20x").
  const ScenarioParams real = makeScenario("real_300");
  ScenarioParams irOnly = real;
  irOnly.imaging.renderRgb = false;
  const Simulator simulator(irOnly);
  double lowest = 1e300;
  double highest = 0.0;
  for (int degree = 0; degree < 360; ++degree) {
    lowest = std::min(lowest, simulator.laserProfileDn(degree));
    highest = std::max(highest, simulator.laserProfileDn(degree));
  }
  CHECK(highest / lowest == Approx(20.0).epsilon(0.05));
}

TEST_CASE("the ring of the wet and dirty scenarios passes the stripe self-check where clean",
          "[sim][stripe][scenario]") {
  checkScenario("real_300", 40, 150);
  checkScenario("wet_debris_300", 120, 50);
  checkScenario("pits_600", 150, 400);
}

TEST_CASE("the ring of the moving scenarios passes the stripe self-check in both images",
          "[sim][stripe][scenario]") {
  checkScenario("oblique_oval_300", 200, 500);
  checkScenario("slip_5m", 2400, 500);  // backing up through the slip stretch
  checkScenario("shaky_300", 77, 500);
}

TEST_CASE("each IR camera is rendered at its own exposure's pose", "[sim][timing][stripe]") {
  // shaky_300's right camera exposes 5 ms after the left while the crawler shakes: its stripe
  // lies on the ring of its own instant, measurably off the left instant's.
  const OnOffPair pair = onOffPair("shaky_300", 77);
  Simulator lit(pair.on);
  Simulator dark(pair.off);
  FrameSet on, off;
  lit.render(77, on);
  dark.render(77, off);
  const std::vector<TrueRingPoint> points = lit.trueRingPoints(77, 720);
  ScenarioParams together = pair.on;
  together.timing.rightOffsetMs = 0.0;
  const std::vector<TrueRingPoint> atLeftInstant = Simulator(together).trueRingPoints(77, 720);
  std::vector<TrueRingPoint> wrong = points;
  for (std::size_t k = 0; k < wrong.size(); ++k) wrong[k].rightPixel = atLeftInstant[k].rightPixel;
  const SelfCheck own = selfCheck(on.right, off.right, points, false);
  const SelfCheck other = selfCheck(on.right, off.right, wrong, false);
  INFO("own instant " << own.meanPx << " px, left's instant " << other.meanPx << " px");
  CHECK(own.meanPx < 0.05);
  CHECK(other.meanPx > 4.0 * own.meanPx);
}

TEST_CASE("the colour camera is rendered at its own exposure's pose", "[sim][timing][rgb]") {
  // Colour at 15 fps from 1/60 s: colour frame j is exposed at (1 + 4 j) / 60 s, which a
  // synchronised 60 fps rig exposes as its frame 1 + 4 j. Shaking, so that a wrong instant
  // shows.
  ScenarioParams params = noiseFree("clean_300");
  params.motion.vibrationMm = 0.3;
  params.motion.vibrationDeg = 0.15;
  params.motion.vibrationHz = 30.0;
  params.timing.rgbFps = 15.0;
  params.timing.rgbOffsetMs = 1000.0 / 60.0;
  ScenarioParams synchronous = params;
  synchronous.timing = TimingParams{};
  synchronous.fps = 60.0;
  Simulator own(params);
  Simulator reference(synchronous);
  int compared = 0;
  for (std::int64_t frame = 0; frame < 12; ++frame) {
    const FrameTruth truth = own.truth(frame);
    if (!truth.rgbFresh) continue;
    FrameSet a, b;
    own.render(frame, a);
    reference.render(1 + 4 * truth.rgbFrame, b);
    INFO("frame " << frame << " colour frame " << truth.rgbFrame);
    REQUIRE_FALSE(a.rgb.empty());
    CHECK(truth.rgbTimestampNs == std::llround((1.0 + 4.0 * truth.rgbFrame) * 1e9 / 60.0));
    // The two paths agree to rounding (1e-13 mm): a few pixels may round the other way.
    cv::Mat difference;
    cv::absdiff(a.rgb, b.rgb, difference);
    double largest = 0.0;
    cv::minMaxLoc(difference.reshape(1), nullptr, &largest);
    CHECK(largest <= 1.0);
    CHECK(cv::countNonZero(difference.reshape(1)) < 100);
    // The IR set's own instant shows another image.
    FrameSet setInstant;
    reference.render(4 * frame, setInstant);
    CHECK(cv::norm(a.rgb, setInstant.rgb, cv::NORM_L1) > 1e5);
    ++compared;
  }
  CHECK(compared >= 5);  // every other set of 12 carries a colour image
}
