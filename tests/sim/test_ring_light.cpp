// The laser ring's light against its ground truth: the brightness profile around the ring
// (smooth harmonics and sectors, up to 20x), blooming within its stated spread, and speckle
// with the grain and the decorrelation its physics gives.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "../../src/sim/laser_speckle.h"
#include "../../src/sim/sensor_bloom.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"
#include "sim_test_support.h"

using namespace pipescan;
using namespace pipescan::sim;
using pipescan::sim::testing::cutAcross;
using pipescan::sim::testing::laserDifference;
using pipescan::sim::testing::noiseFree;
using pipescan::sim::testing::ringNormal;

namespace {

// A frame with the laser on (7) and one with it off (8) of a crawler that barely moves, so that
// their difference is the laser light alone.
ScenarioParams onOffPair(ScenarioParams params) {
  params.imaging.renderRgb = false;
  params.motion.speedMmPerS = 1e-3;
  params.harsh.laserOffFrames = {8};
  return params;
}

struct OnOff {
  FrameSet on, off;
};

OnOff renderOnOff(Simulator& simulator) {
  OnOff frames;
  simulator.render(7, frames.on);
  simulator.render(8, frames.off);
  return frames;
}

// Photon-transfer variance of an 8-bit sample of value `dn`: read^2 + gain (dn - black) plus
// the rounding's 1/12.
double sampleVariance(const ImagingParams& im, double dn) {
  return im.readNoiseDn * im.readNoiseDn +
         im.gainDnPerElectron * std::max(0.0, dn - im.blackLevelDn) + 1.0 / 12.0;
}

}  // namespace

TEST_CASE("the stripe's brightness around the ring follows the truth's profile, 4x to 68x",
          "[sim][ring]") {
  struct Case {
    const char* what;
    double minDn, maxDn;
    int sectors;
    double gainMin, gainMax;
    std::uint64_t seed;
  };
  for (const Case c : {Case{"harmonics 10..200 DN", 10.0, 200.0, 0, 1.0, 1.0, 3},
                       Case{"dim sectors on 120..200 DN", 120.0, 200.0, 4, 0.08, 0.6, 11},
                       Case{"bright sectors on 50..80 DN", 50.0, 80.0, 3, 1.5, 2.5, 29}}) {
    INFO(c.what);
    // The reference: the same pipe, texture and pose under a flat 100 DN profile, noise-free.
    ScenarioParams reference = onOffPair(noiseFree("clean_300"));
    reference.seed = c.seed;
    reference.imaging.laserPeakMinDn = 100.0;
    reference.imaging.laserPeakMaxDn = 100.0;
    ScenarioParams uneven = onOffPair(makeScenario("clean_300"));
    uneven.seed = c.seed;
    uneven.imaging.laserPeakMinDn = c.minDn;
    uneven.imaging.laserPeakMaxDn = c.maxDn;
    uneven.ring.sectorCount = c.sectors;
    uneven.ring.sectorGainMin = c.gainMin;
    uneven.ring.sectorGainMax = c.gainMax;
    Simulator flat(reference);
    Simulator simulator(uneven);
    const OnOff refFrames = renderOnOff(flat);
    const OnOff frames = renderOnOff(simulator);
    const cv::Mat refDiff = laserDifference(refFrames.on.left, refFrames.off.left);
    const cv::Mat diff = laserDifference(frames.on.left, frames.off.left);
    cv::Mat onDn, offDn;
    frames.on.left.convertTo(onDn, CV_32F);
    frames.off.left.convertTo(offDn, CV_32F);

    const std::vector<TrueRingPoint> points = simulator.trueRingPoints(7, 720);
    std::vector<Eigen::Vector2d> pixels;
    for (const TrueRingPoint& p : points) pixels.push_back(p.leftPixel);
    double lowest = 1e300;
    double highest = 0.0;
    for (int degree = 0; degree < 360; ++degree) {
      lowest = std::min(lowest, simulator.laserProfileDn(degree));
      highest = std::max(highest, simulator.laserProfileDn(degree));
    }
    CHECK(highest / lowest > 3.0);  // 20 (harmonics), 68 (dim sectors), 4 (bright sectors)
    int used = 0;
    int outliers = 0;
    double sumResidual = 0.0;
    for (std::size_t k = 0; k < points.size(); ++k) {
      const TrueRingPoint& p = points[k];
      if (!p.visibleLeft || p.saturated) continue;
      const Eigen::Vector2d normal = ringNormal(pixels, k);
      // 1 px steps over +-7 px: samples that share few pixels, so their noise nearly adds.
      const double measured = cutAcross(diff, p.leftPixel, normal, 7.0, 1.0).integral;
      const double refIntegral = cutAcross(refDiff, p.leftPixel, normal, 7.0, 1.0).integral;
      const double profile = simulator.laserProfileDn(simulator.emitterClockDeg(p.inRigMm));
      const double expected = refIntegral * profile / 100.0;
      double variance = 0.0;
      for (double s = -7.0; s <= 7.0; s += 1.0) {
        const Eigen::Vector2d at = p.leftPixel + s * normal;
        // Noise of the on and the off sample, x 2 for the bilinear samples' correlation; the
        // reference's rounding, scaled by the profile.
        variance +=
            2.0 * (sampleVariance(uneven.imaging, testing::bilinear(onDn, at.x(), at.y())) +
                   sampleVariance(uneven.imaging, testing::bilinear(offDn, at.x(), at.y())));
        variance += 2.0 / 12.0 * (profile / 100.0) * (profile / 100.0);
      }
      const double sigma = std::sqrt(variance);
      const double residual = (measured - expected) / sigma;
      if (std::abs(residual) > 5.0) ++outliers;
      sumResidual += residual;
      ++used;
    }
    std::printf("ring profile %-28s max/min %.1f: %d points, mean residual %.3f sigma\n", c.what,
                highest / lowest, used, sumResidual / std::max(used, 1));
    CHECK(used > 600);
    CHECK(outliers <= 1);
    // No bias: the mean of `used` unit residuals is within 4 / sqrt(used) of 0 (the samples'
    // correlation inflates each sigma, so this is conservative).
    CHECK(std::abs(sumResidual / used) < 4.0 / std::sqrt(used));
  }
}

TEST_CASE("blooming spills the excess charge along the column as far as it fills, no further",
          "[sim][bloom]") {
  struct Case {
    double fullWell, spill, halo, sigma;
    int maxSpread;
    double excess;
  };
  for (const Case c :
       {Case{250.0, 0.5, 0.0, 2.0, 40, 1000.0}, Case{400.0, 1.0, 0.0, 2.0, 10, 2e5},
        Case{300.0, 0.6, 0.2, 3.0, 60, 3000.0}, Case{150.0, 0.0, 0.4, 1.5, 5, 800.0}}) {
    INFO("full well " << c.fullWell << " spill " << c.spill << " halo " << c.halo << " excess "
                      << c.excess);
    BloomParams params{c.fullWell, c.spill, c.maxSpread, c.halo, c.sigma};
    const float black = 4.0f;
    const float dark = 20.0f;  // the charge already in every pixel, DN above black
    detail::SensorBloom bloom(params, black);
    const int width = 61;
    const int height = 401;
    std::vector<float> signal(static_cast<std::size_t>(width * height), black + dark);
    const int u = 30;
    const int v = 200;
    const float full = black + static_cast<float>(c.fullWell);
    signal[static_cast<std::size_t>(v * width + u)] = full + static_cast<float>(c.excess);
    std::vector<float> before = signal;
    bloom.apply(signal.data(), width, height);

    double added = 0.0;
    int streakUp = 0;
    int streakDown = 0;
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        const std::size_t i = static_cast<std::size_t>(y * width + x);
        CHECK(signal[i] <= full + 1e-3f);
        const double change =
            static_cast<double>(signal[i]) - (i == static_cast<std::size_t>(v * width + u)
                                                  ? static_cast<double>(full)
                                                  : static_cast<double>(before[i]));
        added += change;
        if (change <= 1e-6) continue;
        const bool column = x == u;
        const bool halo =
            (x - u) * (x - u) + (y - v) * (y - v) <= bloom.haloRadiusPx() * bloom.haloRadiusPx();
        // Nothing changes outside the column's spread and the halo's reach.
        CHECK(((column && std::abs(y - v) <= c.maxSpread) || halo));
        if (column && signal[i] >= full - 1e-3f) {
          if (y < v) streakUp = std::max(streakUp, v - y);
          if (y > v) streakDown = std::max(streakDown, y - v);
        }
      }
    }
    // The spill fills whole pixels (room = full well - dark) one after another, half each way.
    const double room = c.fullWell - static_cast<double>(dark);
    const double perSide = 0.5 * c.spill * c.excess;
    const int filled = std::min(c.maxSpread, static_cast<int>(std::floor(perSide / room)));
    CHECK(streakUp == filled);
    CHECK(streakDown == filled);
    // Charge: what spilt within the spread plus the halo (where the halo does not overflow);
    // never more than (spill + halo) of the excess.
    const double spilt = 2.0 * std::min(perSide, c.maxSpread * room);
    CHECK(added <= (c.spill + c.halo) * c.excess * 1.0001 + 1e-3);
    if (c.halo == 0.0) CHECK(added == Approx(spilt).epsilon(1e-4));
  }
}

TEST_CASE("blooming in a rendered image stays within its spread of the clipped pixels",
          "[sim][bloom]") {
  for (const std::uint64_t seed : {5u, 6u}) {
    ScenarioParams params = noiseFree("clean_300");
    params.seed = seed;
    params.imaging.renderRgb = false;
    params.imaging.laserPeakMinDn = 120.0;
    params.imaging.laserPeakMaxDn = 200.0;
    params.ring.sectorCount = 2;
    params.ring.sectorGainMin = 2.0;
    params.ring.sectorGainMax = 3.0;  // hot sectors, 400..600 DN
    ScenarioParams bloomed = params;
    bloomed.bloom = {260.0, 0.7, 25, 0.1, 3.0};
    Simulator plain(params);
    Simulator blooming(bloomed);
    FrameSet a, b;
    plain.render(3, a);
    blooming.render(3, b);
    // Every over-full pixel clips at 255 without blooming (full well + black > 255).
    const int alongPx = bloomed.bloom.maxSpreadPx;
    const int haloPx = static_cast<int>(std::ceil(3.0 * bloomed.bloom.haloSigmaPx));
    cv::Mat clipped = a.left == 255;
    // Grow the clipped set by the spread: a column of +-alongPx, a disc of haloPx.
    cv::Mat reach;
    cv::dilate(clipped, reach,
               cv::getStructuringElement(cv::MORPH_RECT, cv::Size(1, 2 * alongPx + 1)));
    cv::Mat disc;
    cv::dilate(
        clipped, disc,
        cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * haloPx + 1, 2 * haloPx + 1)));
    reach |= disc;
    cv::Mat changed = a.left != b.left;
    INFO("seed " << seed);
    CHECK(cv::countNonZero(clipped) > 200);
    CHECK(cv::countNonZero(changed) > 100);  // it does bloom
    cv::Mat outside = changed & ~reach;
    CHECK(cv::countNonZero(outside) == 0);
    // Blooming only adds charge where the image was not clipped.
    cv::Mat darker = b.left < a.left;
    CHECK(cv::countNonZero(darker) == 0);
  }
}

TEST_CASE("speckle has the stated contrast, the grain of its aperture and renews as it moves",
          "[sim][speckle]") {
  struct Case {
    double contrast, wavelengthNm, fNumber, pitchUm;
  };
  for (const Case c : {Case{1.0, 850.0, 8.0, 3.0}, Case{0.5, 850.0, 5.6, 2.2},
                       Case{0.8, 940.0, 11.0, 3.75}, Case{0.3, 850.0, 2.4, 3.0}}) {
    SpeckleParams params{c.contrast, c.wavelengthNm, c.fNumber, c.pitchUm, 0.5};
    const detail::LaserSpeckle speckle(params, 9);
    INFO("contrast " << c.contrast << " N " << c.fNumber << " lambda " << c.wavelengthNm);
    CHECK(speckle.grainPx() == Approx(2.44 * c.wavelengthNm * 1e-3 * c.fNumber / c.pitchUm));
    const auto pattern = speckle.pattern(detail::kLeftNoise, 300.0);
    const int size = 200;
    std::vector<double> values(static_cast<std::size_t>(size * size));
    double sum = 0.0;
    for (int v = 0; v < size; ++v) {
      for (int u = 0; u < size; ++u) {
        values[static_cast<std::size_t>(v * size + u)] = speckle.factor(pattern, u, v, 1280);
        sum += values[static_cast<std::size_t>(v * size + u)];
      }
    }
    const double mean = sum / values.size();
    double variance = 0.0;
    for (const double value : values) variance += (value - mean) * (value - mean);
    variance /= values.size();
    // 40000 samples in grains of a few px: mean and contrast within a few %.
    CHECK(mean == Approx(1.0).margin(0.03));
    CHECK(std::sqrt(variance) == Approx(c.contrast).epsilon(0.06));
    // Autocovariance along a row against the aperture's |2 J1(x) / x|^2, x = pi r / (lambda N),
    // in its Gaussian form exp(-x^2 / 4): at lag 1 px, and beyond the Airy radius ~0.
    const double lambdaN = c.wavelengthNm * 1e-3 * c.fNumber / c.pitchUm;  // px
    for (const int lag : {1, 2, static_cast<int>(std::ceil(1.22 * lambdaN)) + 1}) {
      double covariance = 0.0;
      int n = 0;
      for (int v = 0; v < size; ++v) {
        for (int u = 0; u + lag < size; ++u) {
          covariance += (values[static_cast<std::size_t>(v * size + u)] - mean) *
                        (values[static_cast<std::size_t>(v * size + u + lag)] - mean);
          ++n;
        }
      }
      const double correlation = covariance / n / variance;
      const double x = std::numbers::pi * lag / lambdaN;
      INFO("lag " << lag);
      CHECK(correlation == Approx(std::exp(-x * x / 4.0)).margin(0.08));
    }
    // In time: the same ring position gives the same pattern, half a decorrelation length on
    // an intensity correlation of cos^2(pi / 4) = 0.5 (fully developed speckle), two lengths
    // none; the other camera its own.
    auto correlationWith = [&](const detail::LaserSpeckle::Pattern& other) {
      double covariance = 0.0;
      double otherSum = 0.0;
      double otherSq = 0.0;
      for (int v = 0; v < size; ++v) {
        for (int u = 0; u < size; ++u) {
          const double a = values[static_cast<std::size_t>(v * size + u)] - mean;
          const double b = speckle.factor(other, u, v, 1280);
          covariance += a * b;
          otherSum += b;
          otherSq += b * b;
        }
      }
      const double n = static_cast<double>(values.size());
      const double otherVar = otherSq / n - (otherSum / n) * (otherSum / n);
      return (covariance / n) / std::sqrt(variance * otherVar);
    };
    CHECK(correlationWith(speckle.pattern(detail::kLeftNoise, 300.0)) == Approx(1.0));
    if (c.contrast == 1.0) {
      CHECK(correlationWith(speckle.pattern(detail::kLeftNoise, 300.25)) ==
            Approx(0.5).margin(0.05));
    }
    CHECK(std::abs(correlationWith(speckle.pattern(detail::kLeftNoise, 301.0))) < 0.05);
    CHECK(std::abs(correlationWith(speckle.pattern(detail::kRightNoise, 300.0))) < 0.05);
  }
}

TEST_CASE("rendered speckle stands still with the crawler and changes as it drives",
          "[sim][speckle]") {
  ScenarioParams params = noiseFree("clean_300");
  params.imaging.renderRgb = false;
  params.speckle.contrast = 0.6;
  params.speckle.fNumber = 4.0;
  params.motion.stops = {{3.0, 1.0}};  // frames 3..33 stand still at path 3 mm
  Simulator simulator(params);
  FrameSet a, b, c;
  simulator.render(10, a);
  simulator.render(20, b);
  simulator.render(40, c);  // 7 mm further: another pattern, a slightly other wall
  CHECK(cv::norm(a.left, b.left, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(a.right, b.right, cv::NORM_INF) == 0.0);
  // Along the stripe the speckle makes the light vary by about its contrast (lowered by the
  // blur); after driving the variation is as large but elsewhere.
  ScenarioParams smooth = params;
  smooth.speckle.contrast = 0.0;
  Simulator plain(smooth);
  FrameSet p;
  plain.render(10, p);
  cv::Mat speckled, unspeckled, later;
  a.left.convertTo(speckled, CV_32F);
  p.left.convertTo(unspeckled, CV_32F);
  c.left.convertTo(later, CV_32F);
  double ratioSum = 0.0;
  double ratioSq = 0.0;
  double changedSum = 0.0;
  int n = 0;
  for (const TrueRingPoint& point : simulator.trueRingPoints(10, 720)) {
    if (!point.visibleLeft) continue;
    const double base = testing::bilinear(unspeckled, point.leftPixel.x(), point.leftPixel.y());
    if (base < 120.0) continue;
    const double ratio =
        testing::bilinear(speckled, point.leftPixel.x(), point.leftPixel.y()) / base;
    ratioSum += ratio;
    ratioSq += ratio * ratio;
    changedSum += std::abs(testing::bilinear(later, point.leftPixel.x(), point.leftPixel.y()) -
                           testing::bilinear(speckled, point.leftPixel.x(), point.leftPixel.y()));
    ++n;
  }
  REQUIRE(n > 300);
  const double spread = std::sqrt(ratioSq / n - (ratioSum / n) * (ratioSum / n));
  CHECK(spread > 0.1);
  CHECK(spread < 0.6);
  CHECK(changedSum / n > 10.0);  // DN: the pattern moved on
}

TEST_CASE("where the uneven ring is not clipped the stripe centre still matches the truth",
          "[sim][ring][stripe]") {
  for (const std::uint64_t seed : {2u, 8u}) {
    ScenarioParams params = onOffPair(noiseFree("defects_300"));
    params.seed = seed;
    params.imaging.laserPeakMinDn = 20.0;
    params.imaging.laserPeakMaxDn = 300.0;
    params.ring.sectorCount = 4;
    params.ring.sectorGainMin = 0.2;
    params.ring.sectorGainMax = 3.0;
    params.bloom = {300.0, 0.6, 30, 0.05, 3.0};
    Simulator simulator(params);
    const OnOff frames = renderOnOff(simulator);
    const cv::Mat diff = laserDifference(frames.on.left, frames.off.left);
    const std::vector<TrueRingPoint> points = simulator.trueRingPoints(7, 720);
    std::vector<Eigen::Vector2d> pixels;
    for (const TrueRingPoint& p : points) pixels.push_back(p.leftPixel);
    double sum = 0.0;
    int n = 0;
    int saturated = 0;
    for (std::size_t k = 0; k < points.size(); ++k) {
      const TrueRingPoint& p = points[k];
      if (p.saturated) ++saturated;
      if (!p.visibleLeft || p.saturated || p.deviationMm != 0.0) continue;
      sum += std::abs(cutAcross(diff, p.leftPixel, ringNormal(pixels, k)).centroidPx);
      ++n;
    }
    INFO("seed " << seed << ": " << n << " clean points, " << saturated << " saturated");
    CHECK(saturated > 20);  // the test sees clipping, and leaves it out
    REQUIRE(n > 250);
    CHECK(sum / n < 0.05);
  }
}
