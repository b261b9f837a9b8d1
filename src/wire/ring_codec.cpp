#include "pipescan/wire/ring_codec.h"

#include <cmath>
#include <string>

#include "pipescan/wire/protocol.h"
#include "pipescan/wire/wire_error.h"
#include "pipescan/wire/wire_limits.h"
#include "wire/envelope.h"
#include "wire/field_checks.h"
#include "wire/pipescan.pb.h"

namespace pipescan::wire {
namespace {

constexpr std::uint32_t kAlphaOpaque = 0xFF000000u;

std::uint32_t packColour(const profile::RingPoint& point) {
  return (point.hasColour ? kAlphaOpaque : 0u) | (std::uint32_t{point.red} << 16) |
         (std::uint32_t{point.green} << 8) | std::uint32_t{point.blue};
}

void setVector(Vector3& out, double x, double y, double z) {
  out.set_x(x);
  out.set_y(y);
  out.set_z(z);
}

// Names the ring in an error; built only when there is an error to report.
[[noreturn]] void fail(const RingScan& message, const std::string& problem) {
  throw WireError("ring scan (sequence " + std::to_string(message.sequence()) + ", frame " +
                  std::to_string(message.frame_index()) + "): " + problem +
                  "; the sender does not follow docs/wire.md");
}

void requireLength(const RingScan& message, const char* field, int size) {
  if (size != message.ray_index_size()) {
    fail(message, std::string(field) + " has " + std::to_string(size) +
                      " entries but ray_index has " + std::to_string(message.ray_index_size()) +
                      " (one entry per point in every point array)");
  }
}

// Checks everything the point loop relies on, so that decoding never reads out of bounds.
void validatePoints(const RingScan& message) {
  const std::uint32_t rayCount = message.ray_count();
  const int count = message.ray_index_size();
  if (rayCount > kMaxRayCount) {
    fail(message, "ray_count " + std::to_string(rayCount) + " is above the limit of " +
                      std::to_string(kMaxRayCount) + " rays");
  }
  if (rayCount == 0 && count > 0) {
    fail(message, "ray_count is 0 but " + std::to_string(count) + " points are listed");
  }
  requireLength(message, "x_mm", message.x_mm_size());
  requireLength(message, "y_mm", message.y_mm_size());
  requireLength(message, "z_mm", message.z_mm_size());
  requireLength(message, "clock_deg", message.clock_deg_size());
  requireLength(message, "radius_mm", message.radius_mm_size());
  requireLength(message, "deviation_mm", message.deviation_mm_size());
  requireLength(message, "local_deviation_mm", message.local_deviation_mm_size());
  requireLength(message, "sigma_mm", message.sigma_mm_size());
  requireLength(message, "quality", message.quality_size());
  requireLength(message, "method", static_cast<int>(message.method().size()));
  if (message.colour_size() != 0) requireLength(message, "colour", message.colour_size());

  std::int64_t previous = -1;
  for (int i = 0; i < count; ++i) {
    const std::uint32_t slot = message.ray_index(i);
    if (slot >= rayCount) {
      fail(message, "ray_index[" + std::to_string(i) + "] = " + std::to_string(slot) +
                        " is out of range for ray_count " + std::to_string(rayCount));
    }
    if (static_cast<std::int64_t>(slot) <= previous) {
      fail(message, "ray_index[" + std::to_string(i) + "] = " + std::to_string(slot) +
                        " does not increase strictly (previous " + std::to_string(previous) + ")");
    }
    previous = slot;
    const auto method = static_cast<unsigned char>(message.method()[static_cast<std::size_t>(i)]);
    if (method > static_cast<unsigned char>(profile::PointMethod::Fused)) {
      fail(message, "method[" + std::to_string(i) + "] = " + std::to_string(method) +
                        " is not a known method (0 stereo, 1 laser plane, 2 fused)");
    }
  }
}

// The 1.4 reason runs and shares (docs/wire.md "Limits"): every run names a known reason and
// at least one slot, the runs cover exactly ray_count slots, the listed slots are exactly the
// measured ones; the shares are percentages summing to 100.
void validateWallReasons(const RingScan& message) {
  const int runs = message.reason_runs_size();
  if (runs > 0) {
    std::uint64_t slot = 0;
    int listed = 0;  // the next ray_index entry to meet
    for (int r = 0; r < runs; ++r) {
      const std::uint32_t entry = message.reason_runs(r);
      const std::uint32_t reason = entry & ((1u << kReasonRunShift) - 1u);
      const std::uint32_t length = entry >> kReasonRunShift;
      if (reason >= profile::kWallReasonCount || length == 0) {
        fail(message, "reason_runs[" + std::to_string(r) + "] = " + std::to_string(entry) +
                          " has reason " + std::to_string(reason) + " and length " +
                          std::to_string(length) + " (reasons 0.." +
                          std::to_string(profile::kWallReasonCount - 1) + ", length >= 1)");
      }
      if (slot + length > message.ray_count()) break;  // reported below
      for (std::uint64_t end = slot + length; slot < end; ++slot) {
        const bool isListed =
            listed < message.ray_index_size() && message.ray_index(listed) == slot;
        if (isListed) ++listed;
        if (isListed != (reason == 0)) {
          fail(message, "slot " + std::to_string(slot) + " has reason " + std::to_string(reason) +
                            " in reason_runs but is " + (isListed ? "" : "not ") +
                            "listed in ray_index (a slot has a point exactly when its reason "
                            "is 0, measured)");
        }
      }
    }
    std::uint64_t total = 0;
    for (int r = 0; r < runs; ++r) total += message.reason_runs(r) >> kReasonRunShift;
    if (total != message.ray_count()) {
      fail(message, "reason_runs cover " + std::to_string(total) + " slots, not ray_count " +
                        std::to_string(message.ray_count()));
    }
  }
  const int shares = message.wall_share_pct_size();
  if (shares == 0) return;
  if (static_cast<std::size_t>(shares) < profile::kWallReasonCount) {
    fail(message, "wall_share_pct has " + std::to_string(shares) + " entries, fewer than the " +
                      std::to_string(profile::kWallReasonCount) + " reasons of version 1.4");
  }
  double sum = 0.0;
  for (int k = 0; k < shares; ++k) {
    const double share = static_cast<double>(message.wall_share_pct(k));
    if (!kPercentRange.contains(share)) {
      fail(message, "wall_share_pct[" + std::to_string(k) + "] = " + std::to_string(share) +
                        " is not a percentage in [0, 100]");
    }
    sum += share;
  }
  if (!(std::abs(sum - 100.0) <= kWallShareSumTolerancePct)) {
    fail(message, "wall_share_pct sums to " + std::to_string(sum) + ", not 100 (within " +
                      std::to_string(kWallShareSumTolerancePct) + ")");
  }
}

using detail::checkRange;
using detail::kFiniteRange;
using detail::OutOfRange;

// The first field of a point outside docs/wire.md "Limits", or none. Allocation-free: the
// encoder calls it for every point.
OutOfRange pointOutOfRange(const profile::RingPoint& point) {
  const auto check = [](const char* field, float value, ValueRange range, const char* unit) {
    return checkRange(field, static_cast<double>(value), range, unit);
  };
  if (auto problem = check("x_mm", point.positionMm.x(), kPositionRangeMm, "mm")) return problem;
  if (auto problem = check("y_mm", point.positionMm.y(), kPositionRangeMm, "mm")) return problem;
  if (auto problem = check("z_mm", point.positionMm.z(), kPositionRangeMm, "mm")) return problem;
  if (!(point.clockDeg >= 0.0f && point.clockDeg < 360.0f)) {
    return {"clock_deg", static_cast<double>(point.clockDeg), kClockRangeDeg, "deg", true};
  }
  if (auto problem = check("radius_mm", point.radiusMm, kPointRadiusRangeMm, "mm")) {
    return problem;
  }
  if (auto problem = check("deviation_mm", point.deviationMm, kDeviationRangeMm, "mm")) {
    return problem;
  }
  if (auto problem = check("local_deviation_mm", point.localDeviationMm, kDeviationRangeMm, "mm")) {
    return problem;
  }
  if (auto problem = check("sigma_mm", point.sigmaMm, kPointRadiusRangeMm, "mm")) return problem;
  return check("quality", point.quality, kQualityRange, "");
}

// Fields 8-17 of a valid ring against their physical ranges; of an invalid ring (where they
// mean nothing) only that they are numbers.
OutOfRange fitOutOfRange(const profile::RingScan& ring, bool valid) {
  const auto range = [valid](ValueRange physical) { return valid ? physical : kFiniteRange; };
  const char* const centre[] = {"center_mm.x", "center_mm.y", "center_mm.z"};
  const char* const axis[] = {"axis.x", "axis.y", "axis.z"};
  for (int k = 0; k < 3; ++k) {
    if (auto problem = checkRange(centre[k], ring.centerMm[k], range(kPositionRangeMm), "mm")) {
      return problem;
    }
    if (auto problem = checkRange(axis[k], ring.axis[k], kFiniteRange)) return problem;
  }
  if (valid) {
    const double length = ring.axis.norm();
    if (!(std::abs(length - 1.0) <= kUnitLengthTolerance)) {
      return {"axis (its length)",
              length,
              {1.0 - kUnitLengthTolerance, 1.0 + kUnitLengthTolerance},
              "",
              false};
    }
  }
  if (auto problem = checkRange("diameter_mm", ring.diameterMm, range(kDiameterRangeMm), "mm")) {
    return problem;
  }
  if (auto problem =
          checkRange("min_diameter_mm", ring.minDiameterMm, range(kMinDiameterRangeMm), "mm")) {
    return problem;
  }
  if (auto problem =
          checkRange("max_diameter_mm", ring.maxDiameterMm, range(kDiameterRangeMm), "mm")) {
    return problem;
  }
  if (auto problem = checkRange("ovality_pct", ring.ovalityPct, range(kPercentRange), "%")) {
    return problem;
  }
  if (auto problem = checkRange("fit_rms_mm", ring.fitRmsMm, range(kFitRmsRangeMm), "mm")) {
    return problem;
  }
  if (auto problem =
          checkRange("water_depth_mm", ring.waterDepthMm, range(kWaterDepthRangeMm), "mm")) {
    return problem;
  }
  const profile::RobotPose& pose = ring.pose;
  if (auto problem =
          checkRange("pose.offset_right_mm", pose.offsetRightMm, range(kPoseOffsetRangeMm), "mm")) {
    return problem;
  }
  if (auto problem =
          checkRange("pose.offset_down_mm", pose.offsetDownMm, range(kPoseOffsetRangeMm), "mm")) {
    return problem;
  }
  if (auto problem = checkRange("pose.yaw_deg", pose.yawDeg, range(kAngleRangeDeg), "deg")) {
    return problem;
  }
  return checkRange("pose.pitch_deg", pose.pitchDeg, range(kAngleRangeDeg), "deg");
}

// What every ring must hold, valid or not (the station uses these of every ring), in words.
std::optional<std::string> ringProblem(const profile::RingScan& ring, const RingMeta& meta) {
  if (auto problem = detail::counterProblem("sequence", meta.sequence, kMaxCounter)) {
    return problem;
  }
  if (ring.frameIndex < 0) {
    return "frame_index = " + std::to_string(ring.frameIndex) +
           " is negative (frame sets count from 0)";
  }
  if (meta.publishTimeNs < 0) {
    return "publish_time_ns = " + std::to_string(meta.publishTimeNs) +
           " is negative (the robot's CLOCK_MONOTONIC is not)";
  }
  if (auto problem = checkRange("distance_mm", ring.distanceMm, kDistanceRangeMm, "mm")) {
    return detail::describe(problem);
  }
  if (auto problem =
          checkRange("encoder_distance_mm", ring.encoderDistanceMm, kDistanceRangeMm, "mm")) {
    return detail::describe(problem);
  }
  if (auto problem = checkRange("coverage_pct", ring.coveragePct, kPercentRange, "%")) {
    return detail::describe(problem);
  }
  return std::nullopt;
}

// The reason of `ring`'s slot as sent: measured exactly when the point is sent; a point not
// sent but without a reason of its own (withheld by the limits) is an outlier.
template <typename Sent>
std::uint32_t sentReason(const profile::RingPoint& point, const Sent& sent) {
  if (sent(point)) return 0;
  const auto reason = static_cast<std::uint32_t>(point.reason);
  return reason == 0 || reason >= profile::kWallReasonCount
             ? static_cast<std::uint32_t>(profile::WallReason::Outlier)
             : reason;
}

// reason_runs and wall_share_pct (since 1.4) from the slots as sent. Allocation-free once the
// repeated fields have grown (Resize keeps their capacity).
template <typename Sent>
void encodeWallReasons(const profile::RingScan& ring, const Sent& sent, RingScan& message) {
  int runs = 0;
  std::uint32_t previous = kAlphaOpaque;  // no reason
  for (const profile::RingPoint& point : ring.points) {
    const std::uint32_t reason = sentReason(point, sent);
    if (reason != previous) ++runs;
    previous = reason;
  }
  message.mutable_reason_runs()->Resize(runs, 0u);
  const int shareCount = ring.points.empty() ? 0 : static_cast<int>(profile::kWallReasonCount);
  message.mutable_wall_share_pct()->Resize(shareCount, 0.0f);
  if (ring.points.empty()) return;
  std::uint32_t* run = message.mutable_reason_runs()->mutable_data() - 1;
  std::uint32_t counts[profile::kWallReasonCount] = {};
  previous = kAlphaOpaque;
  for (const profile::RingPoint& point : ring.points) {
    const std::uint32_t reason = sentReason(point, sent);
    ++counts[reason];
    if (reason != previous) *++run = reason;
    *run += 1u << kReasonRunShift;
    previous = reason;
  }
  // As profile::tallyWallShares computes them: the same bits for the same reasons.
  const double slots = static_cast<double>(ring.points.size());
  float* shares = message.mutable_wall_share_pct()->mutable_data();
  for (std::size_t k = 0; k < profile::kWallReasonCount; ++k) {
    shares[k] = static_cast<float>(100.0 * counts[k] / slots);
  }
}

// What the encoder sends for an invalid ring's fields 8-17: they mean nothing, but must be
// numbers.
double finiteOrZero(double value) {
  return std::isfinite(value) ? value : 0.0;
}

}  // namespace

RingEncoder::RingEncoder() : message_(std::make_unique<RingScan>()) {}
RingEncoder::~RingEncoder() = default;

const std::string& RingEncoder::encode(const profile::RingScan& ring, const RingMeta& meta) {
  if (ring.points.size() > kMaxRayCount) {
    throw WireError("ring scan of frame " + std::to_string(ring.frameIndex) + " has " +
                    std::to_string(ring.points.size()) + " rays, more than the wire's limit of " +
                    std::to_string(kMaxRayCount) + "; configure at most that many rays");
  }
  if (const auto problem = ringProblem(ring, meta)) {
    throw WireError("ring scan of frame " + std::to_string(ring.frameIndex) + " cannot be sent: " +
                    *problem + " (docs/wire.md \"Limits\"; a broken odometry or clock?)");
  }
  // A valid ring whose fit is not a pipe (docs/wire.md "Limits") goes out as invalid.
  const bool valid = ring.valid && !fitOutOfRange(ring, true);
  if (ring.valid && !valid) ++ringsInvalidated_;
  const auto fit = [valid](double value) { return valid ? value : finiteOrZero(value); };
  // Every field is set on every call instead of Clear(): proto3's Clear() deletes sub-messages,
  // which would cost allocations per ring. Repeated fields are resized, which keeps capacity.
  RingScan& message = *message_;
  detail::stampVersion(*message.mutable_version());
  message.set_sequence(meta.sequence);
  message.set_frame_index(ring.frameIndex);
  message.set_capture_time_ns(ring.timestampNs);
  message.set_publish_time_ns(meta.publishTimeNs);
  message.set_session_id(meta.sessionId);
  message.set_distance_mm(ring.distanceMm);
  message.set_encoder_distance_mm(ring.encoderDistanceMm);
  message.set_slipping(ring.slipping);
  message.set_valid(valid);
  setVector(*message.mutable_center_mm(), fit(ring.centerMm.x()), fit(ring.centerMm.y()),
            fit(ring.centerMm.z()));
  setVector(*message.mutable_axis(), fit(ring.axis.x()), fit(ring.axis.y()), fit(ring.axis.z()));
  message.set_diameter_mm(fit(ring.diameterMm));
  message.set_min_diameter_mm(fit(ring.minDiameterMm));
  message.set_max_diameter_mm(fit(ring.maxDiameterMm));
  message.set_ovality_pct(fit(ring.ovalityPct));
  message.set_coverage_pct(ring.coveragePct);
  message.set_fit_rms_mm(fit(ring.fitRmsMm));
  message.set_water_depth_mm(fit(ring.waterDepthMm));
  RobotPose& pose = *message.mutable_pose();
  pose.set_offset_right_mm(fit(ring.pose.offsetRightMm));
  pose.set_offset_down_mm(fit(ring.pose.offsetDownMm));
  pose.set_yaw_deg(fit(ring.pose.yawDeg));
  pose.set_pitch_deg(fit(ring.pose.pitchDeg));
  message.set_ray_count(static_cast<std::uint32_t>(ring.points.size()));

  // A point outside the limits (a NaN, a grazing ray's intersection kilometres away) is not
  // a measurement: it is withheld, and its slot goes without a point.
  const auto sent = [](const profile::RingPoint& point) {
    return point.valid && !pointOutOfRange(point);
  };
  int count = 0;
  bool anyColour = false;
  for (const profile::RingPoint& point : ring.points) {
    if (!sent(point)) {
      if (point.valid) ++pointsWithheld_;
      continue;
    }
    ++count;
    anyColour = anyColour || packColour(point) != 0;
  }
  message.mutable_ray_index()->Resize(count, 0);
  for (auto* array : {message.mutable_x_mm(), message.mutable_y_mm(), message.mutable_z_mm(),
                      message.mutable_clock_deg(), message.mutable_radius_mm(),
                      message.mutable_deviation_mm(), message.mutable_local_deviation_mm(),
                      message.mutable_sigma_mm(), message.mutable_quality()}) {
    array->Resize(count, 0.0f);
  }
  std::string& methods = *message.mutable_method();
  methods.resize(static_cast<std::size_t>(count));
  message.mutable_colour()->Resize(anyColour ? count : 0, 0u);

  std::uint32_t* rayIndex = message.mutable_ray_index()->mutable_data();
  float* x = message.mutable_x_mm()->mutable_data();
  float* y = message.mutable_y_mm()->mutable_data();
  float* z = message.mutable_z_mm()->mutable_data();
  float* clock = message.mutable_clock_deg()->mutable_data();
  float* radius = message.mutable_radius_mm()->mutable_data();
  float* deviation = message.mutable_deviation_mm()->mutable_data();
  float* localDeviation = message.mutable_local_deviation_mm()->mutable_data();
  float* sigma = message.mutable_sigma_mm()->mutable_data();
  float* quality = message.mutable_quality()->mutable_data();
  std::uint32_t* colour = anyColour ? message.mutable_colour()->mutable_data() : nullptr;
  std::size_t j = 0;
  for (std::size_t slot = 0; slot < ring.points.size(); ++slot) {
    const profile::RingPoint& point = ring.points[slot];
    if (!sent(point)) continue;
    rayIndex[j] = static_cast<std::uint32_t>(slot);
    x[j] = point.positionMm.x();
    y[j] = point.positionMm.y();
    z[j] = point.positionMm.z();
    clock[j] = point.clockDeg;
    radius[j] = point.radiusMm;
    deviation[j] = point.deviationMm;
    localDeviation[j] = point.localDeviationMm;
    sigma[j] = point.sigmaMm;
    quality[j] = point.quality;
    methods[j] = static_cast<char>(point.method);
    if (colour != nullptr) colour[j] = packColour(point);
    ++j;
  }

  encodeWallReasons(ring, sent, message);

  payload_.clear();  // Keeps its capacity: SerializeToString then appends without allocating.
  if (!message.SerializeToString(&payload_)) {
    throw WireError("ring scan of frame " + std::to_string(ring.frameIndex) +
                    " could not be serialized (protobuf refused it)");
  }
  return payload_;
}

RingDecoder::RingDecoder() : message_(std::make_unique<RingScan>()) {}
RingDecoder::~RingDecoder() = default;

void RingDecoder::decode(std::string_view payload, profile::RingScan& ring, RingMeta& meta) {
  RingScan& message = *message_;
  detail::parseOrThrow(payload, message, "ring scan");
  detail::checkVersion(message.has_version(), message.version(), "ring scan");
  validatePoints(message);
  validateWallReasons(message);

  meta.sequence = message.sequence();
  meta.publishTimeNs = message.publish_time_ns();
  meta.sessionId = message.session_id();

  ring.frameIndex = message.frame_index();
  ring.timestampNs = message.capture_time_ns();
  ring.distanceMm = message.distance_mm();
  ring.encoderDistanceMm = message.encoder_distance_mm();
  ring.slipping = message.slipping();
  ring.valid = message.valid();
  ring.centerMm = {message.center_mm().x(), message.center_mm().y(), message.center_mm().z()};
  ring.axis = {message.axis().x(), message.axis().y(), message.axis().z()};
  ring.diameterMm = message.diameter_mm();
  ring.minDiameterMm = message.min_diameter_mm();
  ring.maxDiameterMm = message.max_diameter_mm();
  ring.ovalityPct = message.ovality_pct();
  ring.coveragePct = message.coverage_pct();
  ring.fitRmsMm = message.fit_rms_mm();
  ring.waterDepthMm = message.water_depth_mm();
  ring.pose.offsetRightMm = message.pose().offset_right_mm();
  ring.pose.offsetDownMm = message.pose().offset_down_mm();
  ring.pose.yawDeg = message.pose().yaw_deg();
  ring.pose.pitchDeg = message.pose().pitch_deg();
  if (const auto problem = ringProblem(ring, meta)) fail(message, *problem);
  if (const auto problem = fitOutOfRange(ring, ring.valid)) {
    fail(message, detail::describe(problem) +
                      (ring.valid ? ""
                                  : " (fields 8-17 of an invalid ring mean nothing, but are "
                                    "numbers)"));
  }

  ring.points.assign(message.ray_count(), profile::RingPoint{});
  // Reasons from the runs (validated above); without them (before 1.4) a slot without a point
  // is "not known", decoded as an outlier.
  if (message.reason_runs_size() > 0) {
    std::size_t slot = 0;
    for (const std::uint32_t entry : message.reason_runs()) {
      const auto reason = static_cast<profile::WallReason>(entry & ((1u << kReasonRunShift) - 1u));
      for (std::uint32_t k = 0; k < entry >> kReasonRunShift; ++k) {
        ring.points[slot++].reason = reason;
      }
    }
  } else {
    for (profile::RingPoint& point : ring.points) point.reason = profile::WallReason::Outlier;
  }
  ring.wallSharePct.fill(0.0f);
  for (std::size_t k = 0;
       k < profile::kWallReasonCount && k < static_cast<std::size_t>(message.wall_share_pct_size());
       ++k) {
    ring.wallSharePct[k] = message.wall_share_pct(static_cast<int>(k));
  }
  const bool hasColourArray = message.colour_size() != 0;
  const std::string& methods = message.method();
  for (int i = 0; i < message.ray_index_size(); ++i) {
    profile::RingPoint& point = ring.points[message.ray_index(i)];
    point.valid = true;
    point.reason = profile::WallReason::Measured;
    point.positionMm = {message.x_mm(i), message.y_mm(i), message.z_mm(i)};
    point.clockDeg = message.clock_deg(i);
    point.radiusMm = message.radius_mm(i);
    point.deviationMm = message.deviation_mm(i);
    point.localDeviationMm = message.local_deviation_mm(i);
    point.sigmaMm = message.sigma_mm(i);
    point.quality = message.quality(i);
    point.method = static_cast<profile::PointMethod>(methods[static_cast<std::size_t>(i)]);
    if (hasColourArray) {
      const std::uint32_t colour = message.colour(i);
      point.hasColour = (colour >> 24) != 0;
      point.red = static_cast<std::uint8_t>(colour >> 16);
      point.green = static_cast<std::uint8_t>(colour >> 8);
      point.blue = static_cast<std::uint8_t>(colour);
    }
    if (const auto problem = pointOutOfRange(point)) {
      fail(message, "point " + std::to_string(i) + " (slot " +
                        std::to_string(message.ray_index(i)) + "): " + detail::describe(problem));
    }
  }
}

void decodeRing(std::string_view payload, profile::RingScan& ring, RingMeta& meta) {
  RingDecoder decoder;
  decoder.decode(payload, ring, meta);
}

}  // namespace pipescan::wire
