#include "debris.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "counter_rng.h"

namespace pipescan::sim::detail {

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;
// Stream of the stones' draws (see counter_rng.h).
constexpr std::uint64_t kDebrisStream = 0xDEB415ull;

}  // namespace

Debris::Debris(const InvertParams& in, const PipeModel& pipe, std::uint64_t seed) {
  if (in.debrisCount <= 0) return;
  std::uint64_t draw = 0;
  auto uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * unitFromHash(streamKey(seed, kDebrisStream, draw++));
  };
  for (int attempt = 0;
       attempt < 200 * in.debrisCount && static_cast<int>(stones_.size()) < in.debrisCount;
       ++attempt) {
    DebrisStone stone;
    stone.clockDeg = 180.0 + uniform(-in.debrisSpreadDeg, in.debrisSpreadDeg);
    const double axial = uniform(in.debrisAxialFromMm, in.debrisAxialToMm);
    stone.radiusMm = uniform(in.debrisRadiusMinMm, in.debrisRadiusMaxMm);
    const double rest =
        pipe.wallRadiusMm(stone.clockDeg, axial) - (1.0 - in.debrisSunkFraction) * stone.radiusMm;
    const double clock = stone.clockDeg * kRadPerDeg;
    stone.centreMm = Eigen::Vector3d(rest * std::sin(clock), -rest * std::cos(clock), axial);
    bool overlaps = false;
    for (const DebrisStone& other : stones_) {
      overlaps =
          overlaps || (other.centreMm - stone.centreMm).norm() < other.radiusMm + stone.radiusMm;
    }
    if (!overlaps) stones_.push_back(stone);
  }
}

int Debris::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMin,
                      double tMax, double& t, const std::uint16_t* candidates,
                      std::size_t count) const {
  int nearest = -1;
  double best = tMax;
  const auto test = [&](std::size_t k) {
    const DebrisStone& stone = stones_[k];
    const Eigen::Vector3d toCentre = stone.centreMm - origin;
    const double along = toCentre.dot(dir);
    const double miss2 = toCentre.squaredNorm() - along * along;
    const double r2 = stone.radiusMm * stone.radiusMm;
    if (miss2 >= r2) return;
    const double entry = along - std::sqrt(r2 - miss2);
    if (entry > tMin && entry < best) {
      best = entry;
      nearest = static_cast<int>(k);
    }
  };
  if (candidates) {
    for (std::size_t j = 0; j < count; ++j) test(candidates[j]);
  } else {
    for (std::size_t k = 0; k < stones_.size(); ++k) test(k);
  }
  t = best;
  return nearest;
}

void Debris::cull(const CameraRays& rays, const Eigen::Vector3d& originPipe,
                  const Eigen::Matrix3d& rotation, TileLists& lists) const {
  const std::size_t tiles = rays.tileAxis.size();
  lists.start.assign(tiles + 1, 0u);
  lists.stones.clear();
  lists.any = false;
  if (stones_.empty()) return;
  // Each stone as a cone from the camera: its direction in the rig frame and angular radius.
  lists.cones.clear();
  const Eigen::Matrix3d rigFromPipe = rotation.transpose();
  for (std::size_t k = 0; k < stones_.size(); ++k) {
    const Eigen::Vector3d toCentre = rigFromPipe * (stones_[k].centreMm - originPipe);
    const double distance = toCentre.norm();
    if (!(distance > stones_[k].radiusMm)) continue;  // the camera is in it: not physical
    const double sinRadius = stones_[k].radiusMm / distance;
    lists.cones.push_back({(toCentre / distance).cast<float>(),
                           static_cast<float>(std::sqrt(1.0 - sinRadius * sinRadius)),
                           static_cast<float>(sinRadius), static_cast<std::uint16_t>(k)});
  }
  for (std::size_t t = 0; t < tiles; ++t) {
    lists.start[t] = static_cast<std::uint32_t>(lists.stones.size());
    const Eigen::Vector3f& axis = rays.tileAxis[t];
    const float tileCos = rays.tileCos[t];
    const float tileSin = std::sqrt(std::max(0.0f, 1.0f - tileCos * tileCos));
    for (const TileLists::Cone& cone : lists.cones) {
      // Two cones overlap when the angle between their axes is below the sum of their radii:
      // cos(between) > cos(a + b) = cos a cos b - sin a sin b.
      if (axis.dot(cone.axis) > tileCos * cone.cosRadius - tileSin * cone.sinRadius) {
        lists.stones.push_back(cone.stone);
      }
    }
  }
  lists.start[tiles] = static_cast<std::uint32_t>(lists.stones.size());
  lists.any = !lists.stones.empty();
}

}  // namespace pipescan::sim::detail
