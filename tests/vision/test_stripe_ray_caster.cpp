#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "pipescan/vision/image_ring_tracker.h"
#include "pipescan/vision/stripe_ray_caster.h"
#include "synthetic_ring_image.h"

using namespace pipescan::vision;
using pipescan::testing::syntheticRingImage;

namespace {
constexpr double kCx = 330.3;
constexpr double kCy = 241.7;
constexpr double kRadius = 180.37;
}  // namespace

TEST_CASE("stripe centres are unbiased to 0.02 px on an ideal stripe", "[vision][stripe]") {
  // Noise-free and quantised only: what remains is the method's own bias (window truncation,
  // sampling and interpolation, background line). Stripe sigma 1.6 px as the rig images it.
  const cv::Mat image = syntheticRingImage(660, 480, kCx, kCy, kRadius, 1.6, 170.0, 20.0);
  StripeRayCaster caster(2000, StripeOptions{});
  std::vector<StripeHit> hits;
  const int valid = caster.cast(image, {kCx, kCy}, {}, hits);
  REQUIRE(valid == 2000);
  double sumError = 0.0;
  double worst = 0.0;
  for (const StripeHit& hit : hits) {
    const double error = static_cast<double>(hit.radiusPx) - kRadius;
    sumError += error;
    worst = std::max(worst, std::abs(error));
  }
  // 8-bit quantisation alone moves a centroid by up to ~0.01 px; the mean bias must be below
  // the simulator's own 0.02 px contract, the worst case within 0.05 px.
  CHECK(std::abs(sumError / 2000.0) < 0.02);
  CHECK(worst < 0.05);
}

TEST_CASE("stripe noise matches the predicted per-point sigma", "[vision][stripe]") {
  const double noiseDn = 3.0;
  const cv::Mat image =
      syntheticRingImage(660, 480, kCx, kCy, kRadius, 1.6, 150.0, 25.0, noiseDn, 42);
  StripeOptions options;
  options.readNoiseDn = noiseDn;  // Gaussian noise of known level, no shot noise
  options.shotNoiseGainDn = 0.0;
  StripeRayCaster caster(3000, options);
  std::vector<StripeHit> hits;
  REQUIRE(caster.cast(image, {kCx, kCy}, {}, hits) > 2950);
  double sumSquares = 0.0;
  double sumPredicted = 0.0;
  int n = 0;
  for (const StripeHit& hit : hits) {
    if (!hit.valid) continue;
    const double error = static_cast<double>(hit.radiusPx) - kRadius;
    sumSquares += error * error;
    sumPredicted += static_cast<double>(hit.sigmaPx);
    ++n;
  }
  const double rms = std::sqrt(sumSquares / n);
  const double predicted = sumPredicted / n;
  // Neighbouring rays share pixels, so the empirical spread is estimated from ~600 independent
  // samples: agreement within 35 % is what the sigma model promises.
  CHECK(rms == Approx(predicted).epsilon(0.35));
  CHECK(rms < 0.1);
}

TEST_CASE("saturated stripes keep their centre", "[vision][stripe]") {
  // A hot spot clips the profile's top; the flat-topped profile is still symmetric.
  const cv::Mat image = syntheticRingImage(660, 480, kCx, kCy, kRadius, 1.6, 600.0, 20.0);
  StripeRayCaster caster(1000, StripeOptions{});
  std::vector<StripeHit> hits;
  REQUIRE(caster.cast(image, {kCx, kCy}, {}, hits) == 1000);
  double sumError = 0.0;
  for (const StripeHit& hit : hits) sumError += static_cast<double>(hit.radiusPx) - kRadius;
  CHECK(std::abs(sumError / 1000.0) < 0.03);
}

TEST_CASE("rays without a stripe report nothing", "[vision][stripe]") {
  const cv::Mat image = syntheticRingImage(660, 480, kCx, kCy, kRadius, 1.6, 0.0, 20.0, 2.0, 3);
  StripeRayCaster caster(1000, StripeOptions{});
  std::vector<StripeHit> hits;
  CHECK(caster.cast(image, {kCx, kCy}, {}, hits) == 0);
}

TEST_CASE("the tracker acquires a ring off-centre and ignores a fainter ghost ring",
          "[vision][tracker]") {
  cv::Mat image = syntheticRingImage(660, 480, kCx + 25.0, kCy - 15.0, kRadius, 1.6, 160.0, 20.0);
  // A fainter ghost ring (a reflection) inside the true one.
  const cv::Mat ghost =
      syntheticRingImage(660, 480, kCx + 10.0, kCy - 5.0, 0.75 * kRadius, 1.6, 70.0, 0.0);
  image += ghost;
  ImageRingTracker tracker(2000, 660, 480, RingTrackerOptions{});
  REQUIRE(tracker.track(image));
  // The second frame tracks from the first.
  REQUIRE(tracker.track(image));
  const Circle2& circle = tracker.lastCircle();
  CHECK(circle.centre.x() == Approx(kCx + 25.0).margin(0.05));
  CHECK(circle.centre.y() == Approx(kCy - 15.0).margin(0.05));
  CHECK(circle.radius == Approx(kRadius).margin(0.05));
  int onTrueRing = 0;
  for (int ray = 0; ray < tracker.rayCount(); ++ray) {
    if (!tracker.hits()[static_cast<std::size_t>(ray)].valid) continue;
    const Eigen::Vector2f point = tracker.hitPointPx(ray);
    const double distance = std::hypot(static_cast<double>(point.x()) - (kCx + 25.0),
                                       static_cast<double>(point.y()) - (kCy - 15.0));
    if (std::abs(distance - kRadius) < 0.1) ++onTrueRing;
  }
  CHECK(onTrueRing >= 1990);
}

TEST_CASE("a frame without laser leaves the tracker's state for the next frame",
          "[vision][tracker]") {
  const cv::Mat ring = syntheticRingImage(660, 480, kCx, kCy, kRadius, 1.6, 160.0, 20.0);
  const cv::Mat dark(480, 660, CV_8UC1, cv::Scalar(20));
  ImageRingTracker tracker(1000, 660, 480, RingTrackerOptions{});
  REQUIRE(tracker.track(ring));
  const auto acquisitions = tracker.acquisitions();
  CHECK_FALSE(tracker.track(dark));
  CHECK(tracker.acquired());
  CHECK(tracker.track(ring));
  CHECK(tracker.acquisitions() == acquisitions);
}

TEST_CASE("rays running off the image edge find nothing there and stay exact elsewhere",
          "[vision][stripe]") {
  // The ring leaves the image on the left and at the top: the sampler's bounds checks (both
  // major-axis directions and both minor-axis ends) decide per ray.
  const double cx = 150.25;
  const double cy = 120.6;
  const double radius = 180.37;
  const cv::Mat image = syntheticRingImage(660, 480, cx, cy, radius, 1.6, 170.0, 20.0);
  StripeRayCaster caster(2000, StripeOptions{});
  std::vector<StripeHit> hits;
  const int valid = caster.cast(image, {cx, cy}, {}, hits);
  int inside = 0;
  double worst = 0.0;
  for (int ray = 0; ray < caster.rayCount(); ++ray) {
    const Eigen::Vector2f d = caster.direction(ray);
    const double x = cx + radius * static_cast<double>(d.x());
    const double y = cy + radius * static_cast<double>(d.y());
    const bool wellInside = x > 10.0 && y > 10.0 && x < 650.0 && y < 470.0;
    const StripeHit& hit = hits[static_cast<std::size_t>(ray)];
    if (wellInside) {
      ++inside;
      REQUIRE(hit.valid);
      worst = std::max(worst, std::abs(static_cast<double>(hit.radiusPx) - radius));
    } else if (hit.valid) {
      // A hit on a ray whose stripe lies outside would be something else than the stripe.
      const double hx = cx + static_cast<double>(hit.radiusPx * d.x());
      const double hy = cy + static_cast<double>(hit.radiusPx * d.y());
      CHECK((hx >= 0.0 && hy >= 0.0 && hx <= 659.0 && hy <= 479.0));
      CHECK(std::abs(static_cast<double>(hit.radiusPx) - radius) < 0.1);
    }
  }
  CHECK(inside > 500);
  CHECK(valid >= inside);
  CHECK(worst < 0.05);
}
