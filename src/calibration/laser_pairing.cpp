#include "pipescan/calibration/laser_pairing.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "pipescan/common/input_error.h"

namespace pipescan::calibration {

namespace {

int checkedRayCount(int rayCount) {
  if (rayCount < 90 || rayCount > 12000) {
    throw InputError("laser pairing: rayCount " + std::to_string(rayCount) +
                     " is outside 90..12000");
  }
  return rayCount;
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace

LaserPairer::LaserPairer(const geometry::Rig& rig, const LaserPairingOptions& options)
    : rig_(rig),
      options_(options),
      rectification_(rig),
      leftTracker_(checkedRayCount(options.rayCount), rig.left.widthPx, rig.left.heightPx,
                   options.tracker),
      rightTracker_(options.rayCount, rig.right.widthPx, rig.right.heightPx, options.tracker) {
  for (Ring* ring : {&left_, &right_}) {
    const auto n = static_cast<std::size_t>(options.rayCount);
    ring->rawPx.resize(n);
    ring->pairingPx.resize(n);
    ring->valid.resize(n);
    ring->normalised.resize(n);
    ring->angle.resize(n);
    ring->byAngle.reserve(n);
  }
}

FramePairingResult LaserPairer::extract(vision::ImageRingTracker& tracker, const cv::Mat& image,
                                        bool isLeft, Ring& ring) {
  tracker.reset();  // frames may be far apart: always a full search
  if (!tracker.track(image)) return FramePairingResult::NoRing;
  const geometry::CameraModel& camera = isLeft ? rig_.left : rig_.right;
  const int n = options_.rayCount;
  int validCount = 0;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    ring.valid[k] = 0;
    if (!tracker.hits()[k].valid) continue;
    ring.rawPx[k] = tracker.hitPointPx(i).cast<double>();
    if (options_.method == RingPairing::RawClock) {
      ring.pairingPx[k] = ring.rawPx[k];
    } else {
      const auto normalised = camera.unproject(ring.rawPx[k]);
      if (!normalised) continue;
      ring.pairingPx[k] = isLeft ? rectification_.rectifyLeft(*normalised)
                                 : rectification_.rectifyRight(*normalised);
    }
    ring.valid[k] = 1;
    ++validCount;
  }
  if (validCount < options_.minValidFraction * n) return FramePairingResult::RingIncomplete;
  // The longest run of invalid rays, cyclically.
  int longest = 0;
  int run = 0;
  for (int i = 0; i < 2 * n; ++i) {
    run = ring.valid[static_cast<std::size_t>(i % n)] ? 0 : run + 1;
    longest = std::max(longest, std::min(run, n));
  }
  return longest * 360.0 / n <= options_.maxGapDeg ? FramePairingResult::Paired
                                                   : FramePairingResult::RingIncomplete;
}

// Centroid and second moments of the region the ring encloses (the polygon through its valid
// points in ray order), then the row-preserving whitening (RectifiedShape) or none.
void LaserPairer::normalise(Ring& ring) const {
  const int n = options_.rayCount;
  std::vector<int>& order = ring.byAngle;
  order.clear();
  for (int i = 0; i < n; ++i) {
    if (ring.valid[static_cast<std::size_t>(i)]) order.push_back(i);
  }
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  for (int i : order) origin += ring.pairingPx[static_cast<std::size_t>(i)];
  origin /= static_cast<double>(order.size());
  double area = 0.0;
  double mx = 0.0;
  double my = 0.0;
  double mxx = 0.0;
  double myy = 0.0;
  double mxy = 0.0;
  for (std::size_t j = 0; j < order.size(); ++j) {
    const Eigen::Vector2d a = ring.pairingPx[static_cast<std::size_t>(order[j])] - origin;
    const Eigen::Vector2d b =
        ring.pairingPx[static_cast<std::size_t>(order[(j + 1) % order.size()])] - origin;
    const double c = cross(a, b);
    area += c;
    mx += (a.x() + b.x()) * c;
    my += (a.y() + b.y()) * c;
    mxx += (a.x() * a.x() + a.x() * b.x() + b.x() * b.x()) * c;
    myy += (a.y() * a.y() + a.y() * b.y() + b.y() * b.y()) * c;
    mxy += (a.x() * b.y() + 2.0 * a.x() * a.y() + 2.0 * b.x() * b.y() + b.x() * a.y()) * c;
  }
  area *= 0.5;
  const Eigen::Vector2d centroid(mx / (6.0 * area), my / (6.0 * area));
  double alpha = 1.0;
  double beta = 0.0;
  double gamma = 1.0;
  if (options_.method == RingPairing::RectifiedShape) {
    const double sxx = mxx / (12.0 * area) - centroid.x() * centroid.x();
    const double syy = myy / (12.0 * area) - centroid.y() * centroid.y();
    const double sxy = mxy / (24.0 * area) - centroid.x() * centroid.y();
    // Sigma = A A^T with A = [alpha beta; 0 gamma]: A^-1 keeps rows rows.
    gamma = std::sqrt(syy);
    beta = sxy / gamma;
    alpha = std::sqrt(std::max(sxx - beta * beta, 1e-12));
  }
  for (int i : order) {
    const auto k = static_cast<std::size_t>(i);
    const Eigen::Vector2d d = ring.pairingPx[k] - origin - centroid;
    const double y = d.y() / gamma;
    ring.normalised[k] = Eigen::Vector2d((d.x() - beta * y) / alpha, y);
    ring.angle[k] = std::atan2(ring.normalised[k].y(), ring.normalised[k].x());
  }
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return ring.angle[static_cast<std::size_t>(a)] < ring.angle[static_cast<std::size_t>(b)];
  });
}

// The right ring's point where the ray from its centre at `angle` (normalised frame) crosses
// it, interpolated between the two valid neighbouring rays around it, in raw pixels.
bool LaserPairer::rightAtAngle(double angle, Eigen::Vector2d& rawPx) const {
  const std::vector<int>& order = right_.byAngle;
  const auto above = std::upper_bound(
      order.begin(), order.end(), angle,
      [&](double value, int ray) { return value < right_.angle[static_cast<std::size_t>(ray)]; });
  const int second = above == order.end() ? order.front() : *above;
  const int first = above == order.begin() ? order.back() : *(above - 1);
  const int n = options_.rayCount;
  if ((first + 1) % n != second && (second + 1) % n != first) return false;  // a gap
  const auto a = static_cast<std::size_t>(first);
  const auto b = static_cast<std::size_t>(second);
  const Eigen::Vector2d direction(std::cos(angle), std::sin(angle));
  const Eigen::Vector2d step = right_.normalised[b] - right_.normalised[a];
  const double denominator = cross(direction, step);
  if (std::abs(denominator) < 1e-12) return false;
  const double t = -cross(direction, right_.normalised[a]) / denominator;
  if (t < -0.01 || t > 1.01) return false;
  rawPx = right_.rawPx[a] + t * (right_.rawPx[b] - right_.rawPx[a]);
  return true;
}

FramePairingResult LaserPairer::pairFrame(const cv::Mat& left, const cv::Mat& right,
                                          std::vector<LaserCorrespondence>& out) {
  const FramePairingResult leftFound = extract(leftTracker_, left, true, left_);
  const FramePairingResult rightFound = extract(rightTracker_, right, false, right_);
  if (leftFound == FramePairingResult::NoRing || rightFound == FramePairingResult::NoRing) {
    return FramePairingResult::NoRing;
  }
  if (leftFound != FramePairingResult::Paired || rightFound != FramePairingResult::Paired) {
    return FramePairingResult::RingIncomplete;
  }
  normalise(left_);
  const int n = options_.rayCount;
  const double maxTilt = std::tan(options_.maxTiltFromVerticalDeg * std::numbers::pi / 180.0);
  if (options_.method != RingPairing::RawClock) normalise(right_);
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const auto previous = static_cast<std::size_t>((i + n - 1) % n);
    const auto next = static_cast<std::size_t>((i + 1) % n);
    if (!left_.valid[k] || !left_.valid[previous] || !left_.valid[next]) continue;
    const Eigen::Vector2d tangent = left_.pairingPx[next] - left_.pairingPx[previous];
    if (std::abs(tangent.x()) > maxTilt * std::abs(tangent.y())) continue;
    LaserCorrespondence pair;
    pair.leftPx = left_.rawPx[k];
    if (options_.method == RingPairing::RawClock) {
      if (!right_.valid[k]) continue;
      pair.rightPx = right_.rawPx[k];
    } else if (!rightAtAngle(left_.angle[k], pair.rightPx)) {
      continue;
    }
    out.push_back(pair);
  }
  return FramePairingResult::Paired;
}

}  // namespace pipescan::calibration
