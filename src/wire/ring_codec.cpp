#include "pipescan/wire/ring_codec.h"

#include <string>

#include "pipescan/wire/protocol.h"
#include "pipescan/wire/wire_error.h"
#include "wire/envelope.h"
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

}  // namespace

RingEncoder::RingEncoder() : message_(std::make_unique<RingScan>()) {}
RingEncoder::~RingEncoder() = default;

const std::string& RingEncoder::encode(const profile::RingScan& ring, const RingMeta& meta) {
  if (ring.points.size() > kMaxRayCount) {
    throw WireError("ring scan of frame " + std::to_string(ring.frameIndex) + " has " +
                    std::to_string(ring.points.size()) + " rays, more than the wire's limit of " +
                    std::to_string(kMaxRayCount) + "; configure at most that many rays");
  }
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
  message.set_valid(ring.valid);
  setVector(*message.mutable_center_mm(), ring.centerMm.x(), ring.centerMm.y(), ring.centerMm.z());
  setVector(*message.mutable_axis(), ring.axis.x(), ring.axis.y(), ring.axis.z());
  message.set_diameter_mm(ring.diameterMm);
  message.set_min_diameter_mm(ring.minDiameterMm);
  message.set_max_diameter_mm(ring.maxDiameterMm);
  message.set_ovality_pct(ring.ovalityPct);
  message.set_coverage_pct(ring.coveragePct);
  message.set_fit_rms_mm(ring.fitRmsMm);
  message.set_water_depth_mm(ring.waterDepthMm);
  RobotPose& pose = *message.mutable_pose();
  pose.set_offset_right_mm(ring.pose.offsetRightMm);
  pose.set_offset_down_mm(ring.pose.offsetDownMm);
  pose.set_yaw_deg(ring.pose.yawDeg);
  pose.set_pitch_deg(ring.pose.pitchDeg);
  message.set_ray_count(static_cast<std::uint32_t>(ring.points.size()));

  int count = 0;
  bool anyColour = false;
  for (const profile::RingPoint& point : ring.points) {
    if (!point.valid) continue;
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
    if (!point.valid) continue;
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

  meta.sequence = message.sequence();
  meta.publishTimeNs = message.publish_time_ns();
  meta.sessionId = message.session_id();

  ring.frameIndex = message.frame_index();
  ring.timestampNs = message.capture_time_ns();
  ring.distanceMm = message.distance_mm();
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

  ring.points.assign(message.ray_count(), profile::RingPoint{});
  const bool hasColourArray = message.colour_size() != 0;
  const std::string& methods = message.method();
  for (int i = 0; i < message.ray_index_size(); ++i) {
    profile::RingPoint& point = ring.points[message.ray_index(i)];
    point.valid = true;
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
  }
}

void decodeRing(std::string_view payload, profile::RingScan& ring, RingMeta& meta) {
  RingDecoder decoder;
  decoder.decode(payload, ring, meta);
}

}  // namespace pipescan::wire
