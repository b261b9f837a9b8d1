#include "wire_test_data.h"

#include <bit>
#include <cmath>
#include <limits>
#include <random>

namespace pipescan::wire::test {
namespace {

bool sameBits(float a, float b) {
  return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
}
bool sameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

bool samePoint(const profile::RingPoint& a, const profile::RingPoint& b) {
  return a.valid == b.valid && sameBits(a.positionMm.x(), b.positionMm.x()) &&
         sameBits(a.positionMm.y(), b.positionMm.y()) &&
         sameBits(a.positionMm.z(), b.positionMm.z()) && sameBits(a.clockDeg, b.clockDeg) &&
         sameBits(a.radiusMm, b.radiusMm) && sameBits(a.deviationMm, b.deviationMm) &&
         sameBits(a.localDeviationMm, b.localDeviationMm) && sameBits(a.sigmaMm, b.sigmaMm) &&
         sameBits(a.quality, b.quality) && a.method == b.method && a.hasColour == b.hasColour &&
         a.red == b.red && a.green == b.green && a.blue == b.blue;
}

}  // namespace

profile::RingScan syntheticRing(const SyntheticRingOptions& options) {
  std::mt19937 random(options.seed);
  std::uniform_real_distribution<float> millimetres(-400.0f, 400.0f);
  std::uniform_real_distribution<double> wide(-1e6, 1e6);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> method(0, 2);

  profile::RingScan ring;
  ring.frameIndex = static_cast<std::int64_t>(random()) << 20;
  ring.timestampNs = 1'700'000'000'123'456'789 + static_cast<std::int64_t>(random());
  ring.distanceMm = wide(random);
  ring.encoderDistanceMm = wide(random);
  ring.slipping = (random() & 1u) != 0;
  ring.valid = true;
  // Within docs/wire.md "Limits" (the decoder refuses the rest), but with many digits.
  std::uniform_real_distribution<double> offset(-100.0, 100.0);
  ring.centerMm = {offset(random), offset(random), 300.0 + offset(random)};
  ring.axis = Eigen::Vector3d(unit(random), unit(random), 1.0).normalized();
  ring.diameterMm = 300.0 + unit(random);
  ring.minDiameterMm = 299.0 + unit(random);
  ring.maxDiameterMm = 301.0 + unit(random);
  ring.ovalityPct = unit(random) / 3.0;
  ring.coveragePct = 100.0 * (1.0 - options.invalidShare);
  ring.fitRmsMm = unit(random) * 1e-3;
  ring.waterDepthMm = -0.0;  // A signed zero must survive.
  ring.pose = {offset(random), offset(random), unit(random) - 0.5, -unit(random)};

  ring.points.resize(static_cast<std::size_t>(options.rayCount));
  for (std::size_t i = 0; i < ring.points.size(); ++i) {
    if (unit(random) < options.invalidShare) {
      // Why the slot has no point: any reason but "measured", in runs like a real ring's.
      ring.points[i].reason =
          static_cast<profile::WallReason>(1 + (i / 7) % (profile::kWallReasonCount - 1));
      continue;
    }
    profile::RingPoint& point = ring.points[i];
    point.valid = true;
    point.positionMm = {millimetres(random), millimetres(random), millimetres(random)};
    point.clockDeg = 360.0f * static_cast<float>(i) / static_cast<float>(ring.points.size());
    point.radiusMm = 150.0f + millimetres(random) / 100.0f;
    point.deviationMm = millimetres(random) / 100.0f;
    point.localDeviationMm = (i % 7 == 0) ? -0.0f : millimetres(random) / 1000.0f;
    point.sigmaMm = std::numeric_limits<float>::denorm_min() * static_cast<float>(i % 5);
    point.quality = static_cast<float>(unit(random));
    point.method = static_cast<profile::PointMethod>(method(random));
    if (options.colour && unit(random) < 0.8) {
      point.hasColour = true;
      point.red = static_cast<std::uint8_t>(byte(random));
      point.green = static_cast<std::uint8_t>(byte(random));
      point.blue = static_cast<std::uint8_t>(byte(random));
    }
  }
  // A negative denormal: decoders must copy bits, not values. (A NaN would be refused.)
  for (profile::RingPoint& point : ring.points) {
    if (!point.valid) continue;
    point.deviationMm = -std::numeric_limits<float>::denorm_min();
    break;
  }
  profile::tallyWallShares(ring);
  return ring;
}

std::string ringDifference(const profile::RingScan& a, const profile::RingScan& b) {
  if (a.frameIndex != b.frameIndex) return "frameIndex";
  if (a.timestampNs != b.timestampNs) return "timestampNs";
  if (!sameBits(a.distanceMm, b.distanceMm)) return "distanceMm";
  if (!sameBits(a.encoderDistanceMm, b.encoderDistanceMm)) return "encoderDistanceMm";
  if (a.slipping != b.slipping) return "slipping";
  if (a.valid != b.valid) return "valid";
  for (int k = 0; k < 3; ++k) {
    if (!sameBits(a.centerMm[k], b.centerMm[k])) return "centerMm";
    if (!sameBits(a.axis[k], b.axis[k])) return "axis";
  }
  if (!sameBits(a.diameterMm, b.diameterMm)) return "diameterMm";
  if (!sameBits(a.minDiameterMm, b.minDiameterMm)) return "minDiameterMm";
  if (!sameBits(a.maxDiameterMm, b.maxDiameterMm)) return "maxDiameterMm";
  if (!sameBits(a.ovalityPct, b.ovalityPct)) return "ovalityPct";
  if (!sameBits(a.coveragePct, b.coveragePct)) return "coveragePct";
  if (!sameBits(a.fitRmsMm, b.fitRmsMm)) return "fitRmsMm";
  if (!sameBits(a.waterDepthMm, b.waterDepthMm)) return "waterDepthMm";
  if (!sameBits(a.pose.offsetRightMm, b.pose.offsetRightMm) ||
      !sameBits(a.pose.offsetDownMm, b.pose.offsetDownMm) ||
      !sameBits(a.pose.yawDeg, b.pose.yawDeg) || !sameBits(a.pose.pitchDeg, b.pose.pitchDeg)) {
    return "pose";
  }
  if (a.points.size() != b.points.size()) {
    return "points.size " + std::to_string(a.points.size()) + " vs " +
           std::to_string(b.points.size());
  }
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    const profile::RingPoint& pointA = a.points[i];
    const profile::RingPoint& pointB = b.points[i];
    // The wire carries no data for invalid slots: they must come back as RingPoint{}, with
    // their reason (a slot not valid without one is an outlier).
    const bool same =
        pointA.valid ? samePoint(pointA, pointB) : samePoint(profile::RingPoint{}, pointB);
    if (!same) return "point " + std::to_string(i);
    profile::WallReason expected = pointA.valid ? profile::WallReason::Measured : pointA.reason;
    if (!pointA.valid && expected == profile::WallReason::Measured) {
      expected = profile::WallReason::Outlier;
    }
    if (pointB.reason != expected) {
      return "point " + std::to_string(i) + " reason " +
             std::to_string(static_cast<int>(pointB.reason)) + " vs " +
             std::to_string(static_cast<int>(expected));
    }
  }
  for (std::size_t k = 0; k < profile::kWallReasonCount; ++k) {
    if (std::abs(a.wallSharePct[k] - b.wallSharePct[k]) > 1e-4f) {
      return "wallSharePct[" + std::to_string(k) + "]";
    }
  }
  return {};
}

void appendVarint(std::string& bytes, std::uint64_t value) {
  while (value >= 0x80) {
    bytes.push_back(static_cast<char>((value & 0x7F) | 0x80));
    value >>= 7;
  }
  bytes.push_back(static_cast<char>(value));
}

void appendLengthDelimited(std::string& bytes, std::uint32_t field, std::string_view content) {
  appendVarint(bytes, (std::uint64_t{field} << 3) | 2u);
  appendVarint(bytes, content.size());
  bytes.append(content);
}

void appendVarintField(std::string& bytes, std::uint32_t field, std::uint64_t value) {
  appendVarint(bytes, std::uint64_t{field} << 3);
  appendVarint(bytes, value);
}

}  // namespace pipescan::wire::test
