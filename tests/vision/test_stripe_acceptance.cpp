// Stripe acceptance along a real, uneven ring: each stripe is judged against its neighbours,
// not against the whole ring; clipped hot spots keep their centre.
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "pipescan/vision/image_ring_tracker.h"
#include "synthetic_ring_image.h"

using namespace pipescan::vision;
using pipescan::testing::unevenRingImage;

namespace {

constexpr double kCx = 330.3;
constexpr double kCy = 241.7;
constexpr double kRadius = 180.37;
constexpr int kRays = 2000;

// 1 inside [from, to] deg, 0 outside, raised-cosine edges `edge` deg wide (a real ring's
// sectors change over a few degrees).
double sector(double clock, double from, double to, double edge) {
  const auto ramp = [edge](double d) {
    if (d <= 0.0) return 0.0;
    if (d >= edge) return 1.0;
    return 0.5 - 0.5 * std::cos(3.14159265358979323846 * d / edge);
  };
  return std::min(ramp(clock - from + edge), ramp(to + edge - clock));
}

struct SectorHits {
  int rays = 0;
  int valid = 0;
  int localDips = 0;
  double meanErrorPx = 0.0;
};

SectorHits hitsIn(const ImageRingTracker& tracker, double from, double to) {
  SectorHits result;
  double sumError = 0.0;
  for (int ray = 0; ray < tracker.rayCount(); ++ray) {
    const double clock = 360.0 * ray / tracker.rayCount();
    if (clock < from || clock > to) continue;
    ++result.rays;
    const StripeHit& hit = tracker.hits()[static_cast<std::size_t>(ray)];
    if (hit.reject == static_cast<std::uint8_t>(StripeReject::LocalDip)) ++result.localDips;
    if (!hit.valid) continue;
    ++result.valid;
    const Eigen::Vector2f point = tracker.hitPointPx(ray);
    sumError +=
        std::hypot(static_cast<double>(point.x()) - kCx, static_cast<double>(point.y()) - kCy) -
        kRadius;
  }
  result.meanErrorPx = result.valid > 0 ? sumError / result.valid : 0.0;
  return result;
}

}  // namespace

TEST_CASE("an evenly faint sector of the ring is kept", "[vision][tracker][acceptance]") {
  // 200 DN around most of the ring, 6-8x fainter over 60 deg (above the 18 DN floor): far
  // below a third of the ring's median, but even within the sector. Two noise seeds and two
  // faint levels.
  for (const double faint : {25.0, 35.0}) {
    for (const unsigned seed : {1u, 2u}) {
      const auto amplitude = [faint](double clock) {
        return 200.0 - (200.0 - faint) * sector(clock, 100.0, 160.0, 6.0);
      };
      const cv::Mat image =
          unevenRingImage(660, 480, kCx, kCy, kRadius, 1.6, amplitude, 20.0, 2.0, seed);
      ImageRingTracker tracker(kRays, 660, 480, RingTrackerOptions{});
      REQUIRE(tracker.track(image));
      REQUIRE(tracker.track(image));
      const SectorHits faintSector = hitsIn(tracker, 100.0, 160.0);
      INFO("faint " << faint << " DN, seed " << seed << ": " << faintSector.valid << " of "
                    << faintSector.rays << " valid");
      CHECK(faintSector.valid >= 0.97 * faintSector.rays);
      CHECK(std::abs(faintSector.meanErrorPx) < 0.05);
    }
  }
}

TEST_CASE("a stripe partly hidden behind a protrusion is still rejected",
          "[vision][tracker][acceptance]") {
  // A local dip over 1.5 deg to a fifth or a quarter of its neighbours (the stripe half behind
  // an edge), inside a bright and inside a faint sector.
  for (const double base : {200.0, 60.0}) {
    for (const double share : {0.2, 0.25}) {
      const auto amplitude = [base, share](double clock) {
        return base * (1.0 - (1.0 - share) * sector(clock, 200.0, 201.5, 0.3));
      };
      const cv::Mat image =
          unevenRingImage(660, 480, kCx, kCy, kRadius, 1.6, amplitude, 20.0, 1.0, 3);
      ImageRingTracker tracker(kRays, 660, 480, RingTrackerOptions{});
      REQUIRE(tracker.track(image));
      REQUIRE(tracker.track(image));
      const SectorHits dip = hitsIn(tracker, 200.2, 201.3);
      INFO("base " << base << " DN, dip to " << share << ": " << dip.valid << " of " << dip.rays
                   << " valid");
      CHECK(dip.valid == 0);
      // In the bright sector the dip is above the absolute floor: the neighbours reject it.
      if (base > 100.0) CHECK(dip.localDips >= dip.rays / 2);
      // Its neighbours are not.
      CHECK(hitsIn(tracker, 190.0, 198.0).valid >= 0.97 * hitsIn(tracker, 190.0, 198.0).rays);
    }
  }
}

TEST_CASE("a clipped hot spot keeps its centre and says it is clipped",
          "[vision][tracker][acceptance]") {
  // 150 DN around the ring, 4-8x over 40 deg: the stripe clips at 255 over a wide plateau.
  for (const double hot : {600.0, 1200.0}) {
    const auto amplitude = [hot](double clock) {
      return 150.0 + (hot - 150.0) * sector(clock, 30.0, 70.0, 8.0);
    };
    const cv::Mat image = unevenRingImage(660, 480, kCx, kCy, kRadius, 1.6, amplitude, 20.0);
    ImageRingTracker tracker(kRays, 660, 480, RingTrackerOptions{});
    REQUIRE(tracker.track(image));
    REQUIRE(tracker.track(image));
    const SectorHits spot = hitsIn(tracker, 35.0, 65.0);
    INFO("hot " << hot << " DN: mean error " << spot.meanErrorPx << " px");
    CHECK(spot.valid == spot.rays);
    CHECK(std::abs(spot.meanErrorPx) < 0.03);
    int saturated = 0;
    for (int ray = 0; ray < tracker.rayCount(); ++ray) {
      const double clock = 360.0 * ray / tracker.rayCount();
      const StripeHit& hit = tracker.hits()[static_cast<std::size_t>(ray)];
      if (clock >= 35.0 && clock <= 65.0 && hit.saturated) {
        ++saturated;
        // Its flat top is worth less than the noise model says: fusion must know.
        CHECK(hit.sigmaPx >= static_cast<float>(StripeOptions{}.saturatedSigmaPx));
      }
    }
    CHECK(saturated == spot.rays);
  }
}
