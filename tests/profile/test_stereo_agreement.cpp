// The frame-wide check of stereo against the laser plane: a frame whose stereo errs by its own
// sigma is fused; one whose stereo errs coherently by many sigmas (cameras exposing apart while
// the rig shakes) is measured by the plane alone.
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "pipescan/profile/stereo_agreement.h"

using namespace pipescan;

namespace {

// A ring of `rays` left rays on the plane z = 300 mm, stereo depth = plane depth + an error of
// `noiseSigmas` x its sigma (Gaussian) + `biasMm` x a smooth function of the clock angle.
profile::StereoFrame ringFrame(int rays, double noiseSigmas, double biasMm, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  profile::StereoFrame frame;
  frame.rays.resize(static_cast<std::size_t>(rays));
  for (int i = 0; i < rays; ++i) {
    const double angle = 2.0 * std::numbers::pi * i / rays;
    const Eigen::Vector3d point(150.0 * std::sin(angle), -150.0 * std::cos(angle), 300.0);
    profile::RayDepth& depth = frame.rays[static_cast<std::size_t>(i)];
    depth.direction = point.normalized().cast<float>();
    depth.hasRay = true;
    depth.hasStereo = true;
    const double sigma = 0.2;
    depth.stereoRangeSigma = static_cast<float>(sigma);
    const double error = noiseSigmas * sigma * gauss(random) + biasMm * std::sin(2.0 * angle + 0.3);
    depth.stereoRange = static_cast<float>(point.norm() + error);
  }
  return frame;
}

const geometry::Plane kPlane{Eigen::Vector3d::UnitZ(), -300.0};

}  // namespace

TEST_CASE("Stereo that errs by its own sigma agrees with the laser plane", "[profile][stereo]") {
  std::vector<float> scratch;
  scratch.reserve(3000);
  for (const unsigned seed : {1u, 2u, 3u}) {
    const profile::StereoAgreement agreement =
        profile::measureStereoAgreement(ringFrame(3000, 1.0, 0.0, seed), kPlane, 0.05, scratch);
    CHECK(agreement.rays == 3000);
    CHECK(agreement.consistent);
    // A Gaussian's median |z| is 0.674; the plane's own sigma adds a little to the denominator.
    CHECK(agreement.medianAbsZ == Approx(0.674 * 0.2 / std::hypot(0.2, 0.05 / 1.0)).margin(0.06));
  }
}

TEST_CASE("Stereo that errs coherently by millimetres is not trusted for the frame",
          "[profile][stereo]") {
  std::vector<float> scratch;
  for (const double biasMm : {1.5, 3.0, 10.0}) {
    const profile::StereoAgreement agreement =
        profile::measureStereoAgreement(ringFrame(3000, 1.0, biasMm, 7), kPlane, 0.05, scratch);
    INFO("bias " << biasMm << " mm: median |z| " << agreement.medianAbsZ);
    CHECK_FALSE(agreement.consistent);
    CHECK(agreement.medianAbsZ > profile::kMaxStereoMedianAbsZ);
  }
  // Half a sigma of coherent error is still the stereo's own noise: fused.
  const profile::StereoAgreement small =
      profile::measureStereoAgreement(ringFrame(3000, 1.0, 0.1, 7), kPlane, 0.05, scratch);
  CHECK(small.consistent);
}

TEST_CASE("Too few stereo rays cannot tell and leave the stereo trusted", "[profile][stereo]") {
  std::vector<float> scratch;
  profile::StereoFrame frame = ringFrame(3000, 1.0, 10.0, 3);
  for (std::size_t i = 0; i < frame.rays.size(); ++i) frame.rays[i].hasStereo = i % 100 == 0;
  const profile::StereoAgreement agreement =
      profile::measureStereoAgreement(frame, kPlane, 0.05, scratch);
  CHECK(agreement.rays == 30);
  CHECK(agreement.consistent);
}
