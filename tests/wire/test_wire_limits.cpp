// docs/wire.md "Limits": the decoders refuse each out-of-range field with a message naming the
// field, the value and the valid range; our encoders' output always decodes, and the rings our
// own scan core measures in every simulated scenario go through unchanged.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "pipescan/common/frame_set.h"
#include "pipescan/profile/scan_core.h"
#include "pipescan/sim/scenario.h"
#include "pipescan/sim/simulator.h"
#include "pipescan/wire/control.h"
#include "pipescan/wire/daemon_status.h"
#include "pipescan/wire/position_mark.h"
#include "pipescan/wire/ring_codec.h"
#include "pipescan/wire/wire_error.h"
#include "pipescan/wire/wire_limits.h"
#include "wire/pipescan.pb.h"
#include "wire_test_data.h"

namespace wire = pipescan::wire;
using pipescan::profile::RingScan;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();
constexpr float kInff = std::numeric_limits<float>::infinity();

const wire::RingMeta kMeta{.sequence = 41, .publishTimeNs = 5'000'000'000, .sessionId = 7};

// What decoding `payload` with `decode` throws, or "" when it decodes.
std::string refusal(const std::function<void()>& decode) {
  try {
    decode();
  } catch (const wire::WireError& error) {
    return error.what();
  }
  return "";
}

std::string ringRefusal(const std::string& payload) {
  return refusal([&] {
    RingScan ring;
    wire::RingMeta meta;
    wire::decodeRing(payload, ring, meta);
  });
}

wire::RingScan ringMessage(const RingScan& ring, const wire::RingMeta& meta = kMeta) {
  wire::RingEncoder encoder;
  wire::RingScan message;
  REQUIRE(message.ParseFromString(encoder.encode(ring, meta)));
  return message;
}

// A valid ring as the scan core makes them: 1000 rays, 20 % without a point.
RingScan sampleRing() {
  return wire::test::syntheticRing({.rayCount = 1000, .invalidShare = 0.2, .seed = 21});
}

struct Case {
  const char* what;
  std::function<void(wire::RingScan&)> change;
  std::string expected;  // The refusal must contain this.
};

wire::DaemonStatus sampleStatus() {
  wire::DaemonStatus status;
  status.sequence = 12;
  status.timeNs = 86'400'000'000'000;
  status.uptimeS = 3600.5;
  status.state = "scanning";
  status.health = "ok";
  status.source = "sim defects_300";
  status.stages.push_back({"capture", 30.0, 1, 4, 108'000, 3, 14.0, 0.01});
  status.stages.push_back({"fusion", 29.9, 2, 4, 107'990, 0, 71.0, -0.002});
  status.framesCaptured = 108'000;
  status.ringsPublished = 107'990;
  status.distanceMm = 812'345.5;
  status.diameterMm = 299.7;
  status.ovalityPct = 0.4;
  status.nominalDiameterMm = 300.0;
  status.laserPlane = {true, Eigen::Vector3d(0.02, -0.01, 1.0).normalized(), 300.2, 0.05};
  status.recorder = {true, true,      "/var/lib/pipescan/run.mcap", 5ull << 30, 200'000, 2,
                     "",   1ull << 36};
  status.sessionId = 0xFEEDFACECAFEBEEFull;
  status.lastRingSequence = 107'989;
  status.marks = 2;
  return status;
}

std::string statusRefusal(const wire::Status& message) {
  return refusal([&] { wire::decodeStatus(message.SerializeAsString()); });
}

wire::Status statusMessage(const wire::DaemonStatus& status) {
  wire::Status message;
  REQUIRE(message.ParseFromString(wire::encodeStatus(status)));
  return message;
}

}  // namespace

TEST_CASE("a ring field outside the limits is refused, naming field, value and range") {
  const RingScan ring = sampleRing();
  const std::vector<Case> cases = {
      {"sequence", [](wire::RingScan& m) { m.set_sequence(7658109145786016965ull); },
       "sequence = 7658109145786016965 is not below the limit of 281474976710656 (2^48)"},
      {"frame", [](wire::RingScan& m) { m.set_frame_index(-1); }, "frame_index = -1 is negative"},
      {"publish time", [](wire::RingScan& m) { m.set_publish_time_ns(-5); },
       "publish_time_ns = -5 is negative"},
      {"distance NaN", [](wire::RingScan& m) { m.set_distance_mm(kNaN); },
       "distance_mm = nan is outside [-1e+08, 1e+08] mm"},
      {"distance far", [](wire::RingScan& m) { m.set_distance_mm(-1.5e8); },
       "distance_mm = -1.5e+08 is outside"},
      {"coverage", [](wire::RingScan& m) { m.set_coverage_pct(100.5); },
       "coverage_pct = 100.5 is outside [0, 100] %"},
      {"centre", [](wire::RingScan& m) { m.mutable_center_mm()->set_z(2e5); },
       "center_mm.z = 2e+05 is outside [-1e+05, 1e+05] mm"},
      {"centre NaN", [](wire::RingScan& m) { m.mutable_center_mm()->set_x(kNaN); },
       "center_mm.x = nan"},
      {"axis length", [](wire::RingScan& m) { m.mutable_axis()->set_z(2.0); },
       "axis (its length) = "},
      {"axis infinite", [](wire::RingScan& m) { m.mutable_axis()->set_y(kInf); },
       "axis.y = inf is not a finite number"},
      {"diameter NaN", [](wire::RingScan& m) { m.set_diameter_mm(kNaN); },
       "diameter_mm = nan is outside [10, 6000] mm"},
      {"diameter 1e300", [](wire::RingScan& m) { m.set_diameter_mm(1e300); },
       "diameter_mm = 1e+300 is outside [10, 6000] mm"},
      {"diameter tiny", [](wire::RingScan& m) { m.set_diameter_mm(5.0); },
       "diameter_mm = 5 is outside"},
      {"min diameter", [](wire::RingScan& m) { m.set_min_diameter_mm(-1.0); },
       "min_diameter_mm = -1 is outside [0, 6000] mm"},
      {"max diameter", [](wire::RingScan& m) { m.set_max_diameter_mm(7000.0); },
       "max_diameter_mm = 7000 is outside [10, 6000] mm"},
      {"ovality", [](wire::RingScan& m) { m.set_ovality_pct(-0.1); },
       "ovality_pct = -0.1 is outside [0, 100] %"},
      {"fit rms", [](wire::RingScan& m) { m.set_fit_rms_mm(kInf); }, "fit_rms_mm = inf"},
      {"water", [](wire::RingScan& m) { m.set_water_depth_mm(-3.0); }, "water_depth_mm = -3"},
      {"pose offset", [](wire::RingScan& m) { m.mutable_pose()->set_offset_down_mm(4000.0); },
       "pose.offset_down_mm = 4000 is outside [-3000, 3000] mm"},
      {"pose yaw", [](wire::RingScan& m) { m.mutable_pose()->set_yaw_deg(200.0); },
       "pose.yaw_deg = 200 is outside [-180, 180] deg"},
      {"pose pitch", [](wire::RingScan& m) { m.mutable_pose()->set_pitch_deg(kNaN); },
       "pose.pitch_deg = nan"},
      {"point x", [](wire::RingScan& m) { m.set_x_mm(3, kNaNf); }, "point 3 (slot " /* any */},
      {"point x value", [](wire::RingScan& m) { m.set_x_mm(3, kNaNf); },
       "x_mm = nan is outside [-1e+05, 1e+05] mm"},
      {"point y", [](wire::RingScan& m) { m.set_y_mm(0, -kInff); }, "y_mm = -inf"},
      {"point z", [](wire::RingScan& m) { m.set_z_mm(1, 2e5f); }, "z_mm = 2e+05 is outside"},
      {"point clock 360", [](wire::RingScan& m) { m.set_clock_deg(2, 360.0f); },
       "clock_deg = 360 is outside [0, 360) deg"},
      {"point clock negative", [](wire::RingScan& m) { m.set_clock_deg(2, -0.5f); },
       "clock_deg = -0.5"},
      {"point radius", [](wire::RingScan& m) { m.set_radius_mm(4, -1.0f); },
       "radius_mm = -1 is outside [0, 1e+05] mm"},
      {"point deviation", [](wire::RingScan& m) { m.set_deviation_mm(5, 1e30f); },
       "deviation_mm = 1.0000000150474662e+30 is outside [-1e+05, 1e+05] mm"},
      {"point local deviation", [](wire::RingScan& m) { m.set_local_deviation_mm(6, kNaNf); },
       "local_deviation_mm = nan"},
      {"point sigma", [](wire::RingScan& m) { m.set_sigma_mm(7, -0.25f); }, "sigma_mm = -0.25"},
      {"point quality", [](wire::RingScan& m) { m.set_quality(8, 1.5f); },
       "quality = 1.5 is outside [0, 1]"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    wire::RingScan message = ringMessage(ring);
    REQUIRE(ringRefusal(message.SerializeAsString()).empty());  // untouched, it decodes
    c.change(message);
    const std::string why = ringRefusal(message.SerializeAsString());
    CHECK_THAT(why, Catch::Contains(c.expected));
    CHECK_THAT(why, Catch::StartsWith("ring scan (sequence"));
  }
}

TEST_CASE("an invalid ring's fit fields may be anything finite, but not NaN") {
  RingScan ring = sampleRing();
  ring.valid = false;
  wire::RingScan message = ringMessage(ring);
  message.set_diameter_mm(1e300);  // meaningless (docs/wire.md), and a number
  message.mutable_pose()->set_yaw_deg(-1e200);
  message.mutable_axis()->set_z(0.0);
  CHECK(ringRefusal(message.SerializeAsString()).empty());
  message.set_ovality_pct(kNaN);
  CHECK_THAT(ringRefusal(message.SerializeAsString()),
             Catch::Contains("ovality_pct = nan is not a finite number") &&
                 Catch::Contains("fields 8-17 of an invalid ring"));
  // Its distance and coverage, which the station uses, are checked like any ring's.
  message.set_ovality_pct(0.0);
  message.set_coverage_pct(-1.0);
  CHECK_THAT(ringRefusal(message.SerializeAsString()), Catch::Contains("coverage_pct = -1"));
}

TEST_CASE("the ring encoder sends only what decodes: garbage points withheld, bad fits invalid") {
  RingScan ring = sampleRing();
  int garbage = 0;
  for (std::size_t i = 0; i < ring.points.size(); i += 37) {
    if (!ring.points[i].valid) continue;
    switch (garbage++ % 5) {
      case 0:
        ring.points[i].positionMm.x() = kNaNf;
        break;
      case 1:
        ring.points[i].positionMm.z() = 3e6f;  // a grazing ray kilometres away
        break;
      case 2:
        ring.points[i].clockDeg = 360.0f;
        break;
      case 3:
        ring.points[i].sigmaMm = kInff;
        break;
      default:
        ring.points[i].quality = -0.5f;
    }
  }
  REQUIRE(garbage > 10);
  ring.diameterMm = 20'000.0;  // not a pipe
  ring.ovalityPct = kNaN;

  wire::RingEncoder encoder;
  const std::string& payload = encoder.encode(ring, kMeta);
  CHECK(encoder.pointsWithheld() == static_cast<std::uint64_t>(garbage));
  CHECK(encoder.ringsInvalidated() == 1);
  RingScan decoded;
  wire::RingMeta meta;
  REQUIRE_NOTHROW(wire::decodeRing(payload, decoded, meta));
  CHECK_FALSE(decoded.valid);
  CHECK(decoded.ovalityPct == 0.0);       // not a number: sent as 0
  CHECK(decoded.diameterMm == 20'000.0);  // finite: an invalid ring's fields are kept
  std::size_t sent = 0;
  std::size_t valid = 0;
  for (std::size_t i = 0; i < ring.points.size(); ++i) {
    valid += ring.points[i].valid ? 1 : 0;
    sent += decoded.points[i].valid ? 1 : 0;
  }
  CHECK(sent + static_cast<std::size_t>(garbage) == valid);

  // A clean ring afterwards goes through unchanged and the counters stay.
  const RingScan clean = sampleRing();
  RingScan again;
  wire::decodeRing(encoder.encode(clean, kMeta), again, meta);
  CHECK(wire::test::ringDifference(clean, again).empty());
  CHECK(encoder.ringsInvalidated() == 1);
}

TEST_CASE("random garbage in any ring field never makes a payload that does not decode") {
  std::mt19937 random(99);
  const std::vector<double> hostile = {kNaN,   kInf,   -kInf,
                                       1e300,  -1e300, 1e60,
                                       2e5,    -0.0,   std::numeric_limits<double>::denorm_min(),
                                       7000.0, -1.0};
  std::uniform_int_distribution<std::size_t> pick(0, hostile.size() - 1);
  std::uniform_int_distribution<int> field(0, 19);
  wire::RingEncoder encoder;
  int encoded = 0;
  for (int trial = 0; trial < 300; ++trial) {
    RingScan ring = wire::test::syntheticRing(
        {.rayCount = 200, .invalidShare = 0.3, .seed = static_cast<std::uint32_t>(trial)});
    ring.valid = trial % 3 != 0;
    for (int change = 0; change < 4; ++change) {
      const double value = hostile[pick(random)];
      const auto single = static_cast<float>(value);
      auto& point = ring.points[static_cast<std::size_t>(random() % ring.points.size())];
      switch (field(random)) {
        case 0:
          ring.centerMm.x() = value;
          break;
        case 1:
          ring.axis.y() = value;
          break;
        case 2:
          ring.diameterMm = value;
          break;
        case 3:
          ring.minDiameterMm = value;
          break;
        case 4:
          ring.maxDiameterMm = value;
          break;
        case 5:
          ring.ovalityPct = value;
          break;
        case 6:
          ring.fitRmsMm = value;
          break;
        case 7:
          ring.waterDepthMm = value;
          break;
        case 8:
          ring.pose.offsetRightMm = value;
          break;
        case 9:
          ring.pose.pitchDeg = value;
          break;
        case 10:
          point.positionMm.y() = single;
          break;
        case 11:
          point.clockDeg = single;
          break;
        case 12:
          point.radiusMm = single;
          break;
        case 13:
          point.deviationMm = single;
          break;
        case 14:
          point.localDeviationMm = single;
          break;
        case 15:
          point.sigmaMm = single;
          break;
        case 16:
          point.quality = single;
          break;
        case 17:
          point.positionMm.z() = single;
          break;
        case 18:
          ring.axis.z() = value;
          break;
        default:
          ring.centerMm.z() = value;
      }
    }
    const std::string payload = encoder.encode(ring, kMeta);
    INFO("trial " << trial);
    CHECK(ringRefusal(payload).empty());
    ++encoded;
  }
  CHECK(encoded == 300);
  CHECK(encoder.pointsWithheld() > 0);
  CHECK(encoder.ringsInvalidated() > 0);
}

TEST_CASE("the ring encoder refuses what it cannot send honestly") {
  RingScan ring = sampleRing();
  wire::RingEncoder encoder;
  ring.distanceMm = kNaN;
  CHECK_THROWS_WITH(encoder.encode(ring, kMeta), Catch::Contains("distance_mm = nan"));
  ring.distanceMm = 2e8;  // 200 km: a broken odometry
  CHECK_THROWS_WITH(encoder.encode(ring, kMeta), Catch::Contains("broken odometry"));
  ring.distanceMm = 0.0;
  wire::RingMeta meta = kMeta;
  meta.sequence = wire::kMaxCounter;
  CHECK_THROWS_WITH(encoder.encode(ring, meta), Catch::Contains("sequence"));
}

TEST_CASE("our scan core's rings of every simulated scenario go through the wire unchanged") {
  int rings = 0;
  int valid = 0;
  int invalid = 0;
  for (const std::string& name : pipescan::sim::scenarioNames()) {
    INFO("scenario " << name);
    pipescan::sim::Simulator simulator(pipescan::sim::makeScenario(name));
    pipescan::profile::ScanCoreOptions options;
    options.rayCount = 1500;
    pipescan::profile::ScanCore core(simulator.rig(), options);
    pipescan::FrameSet frame;
    RingScan ring;
    wire::RingEncoder encoder;
    wire::RingDecoder decoder;
    RingScan decoded;
    wire::RingMeta meta;
    // Consecutive frames, so that the laser plane and the axis settle, and harsh_300's frames
    // without laser (37..39) for invalid rings with points.
    const std::int64_t frames = std::min<std::int64_t>(simulator.frameCount(), 42);
    for (std::int64_t index = 0; index < frames; index += index < 30 ? 3 : 1) {
      simulator.render(index, frame);
      core.process(frame, ring);
      wire::RingMeta sent = kMeta;
      sent.sequence = static_cast<std::uint64_t>(index);
      const std::string& payload = encoder.encode(ring, sent);
      INFO("frame " << index);
      REQUIRE_NOTHROW(decoder.decode(payload, decoded, meta));
      CHECK(wire::test::ringDifference(ring, decoded).empty());
      ++rings;
      (ring.valid ? valid : invalid) += 1;
    }
    CHECK(encoder.pointsWithheld() == 0);
    CHECK(encoder.ringsInvalidated() == 0);
  }
  CHECK(valid > 50);
  CHECK(invalid > 0);
  CHECK(rings == valid + invalid);
}

TEST_CASE("a status field outside the limits is refused, naming field, value and range") {
  const wire::DaemonStatus status = sampleStatus();
  REQUIRE(statusRefusal(statusMessage(status)).empty());
  const std::vector<std::pair<std::function<void(wire::Status&)>, std::string>> cases = {
      {[](wire::Status& m) { m.set_sequence(1ull << 60); }, "sequence = 1152921504606846976"},
      {[](wire::Status& m) { m.set_time_ns(-1); }, "time_ns = -1 is negative"},
      {[](wire::Status& m) { m.set_uptime_s(kNaN); }, "uptime_s = nan is outside [0, 1e+09] s"},
      {[](wire::Status& m) { m.set_health(std::string(9000, 'x')); },
       "health has 9000 bytes, more than the limit of 8192"},
      {[](wire::Status& m) { m.set_state("scan\x1b[2Jning"); },
       "state contains a control character (code 27) at byte 4"},
      {[](wire::Status& m) { m.mutable_stages(1)->set_fps(kNaN); },
       "stages[1].fps = nan is outside [0, 1e+06] per s"},
      {[](wire::Status& m) { m.mutable_stages(0)->set_fps(-3.0); }, "stages[0].fps = -3"},
      {[](wire::Status& m) { m.mutable_stages(0)->set_busy_pct(kInf); },
       "stages[0].busy_pct = inf"},
      {[](wire::Status& m) { m.mutable_stages(1)->set_last_progress_age_s(-30.0); },
       "stages[1].last_progress_age_s = -30 is outside [-1, 1e+09] s"},
      {[](wire::Status& m) { m.mutable_stages(0)->set_dropped(1ull << 50); },
       "stages[0].dropped = 1125899906842624 is not below the limit"},
      {[](wire::Status& m) { m.mutable_stages(0)->set_name(std::string(65, 'n')); },
       "stages[0].name has 65 bytes, more than the limit of 64"},
      {[](wire::Status& m) {
         for (int i = 0; i < 70; ++i) m.add_stages()->set_name("s");
       },
       "stages has 72 entries, more than the limit of 64"},
      {[](wire::Status& m) { m.set_frames_captured(~0ull); },
       "frames_captured = 18446744073709551615"},
      {[](wire::Status& m) { m.set_publish_dropped(1ull << 48); }, "publish_dropped"},
      {[](wire::Status& m) { m.set_distance_mm(kInf); }, "distance_mm = inf"},
      {[](wire::Status& m) { m.set_diameter_mm(kNaN); },
       "diameter_mm = nan is outside [10, 6000] mm and is not 0 (none yet)"},
      {[](wire::Status& m) { m.set_ovality_pct(250.0); },
       "ovality_pct = 250 is outside [0, 100] %"},
      {[](wire::Status& m) { m.set_nominal_diameter_mm(1e6); },
       "nominal_diameter_mm = 1e+06 is outside [10, 6000] mm and is not 0 (unknown)"},
      {[](wire::Status& m) { m.mutable_laser_plane()->mutable_normal()->set_x(0.5); },
       "laser_plane.normal has length"},
      {[](wire::Status& m) { m.mutable_laser_plane()->set_offset_mm(kNaN); },
       "laser_plane.offset_mm = nan"},
      {[](wire::Status& m) { m.mutable_laser_plane()->set_residual_mm(-1.0); },
       "laser_plane.residual_mm = -1"},
      {[](wire::Status& m) {
         m.mutable_laser_plane()->set_known(false);
         m.mutable_laser_plane()->set_offset_mm(kNaN);
       },
       "laser_plane.offset_mm = nan is not a finite number"},
      {[](wire::Status& m) { m.mutable_recorder()->set_bytes_written(~0ull); },
       "recorder.bytes_written = 18446744073709551615 is not below the limit of "
       "72057594037927936 (2^56)"},
      {[](wire::Status& m) { m.mutable_recorder()->set_current_file("/tmp/\x07.mcap"); },
       "recorder.current_file contains a control character (code 7)"},
      {[](wire::Status& m) { m.mutable_recorder()->set_stopped_reason("disk\n"); },
       "recorder.stopped_reason contains a control character (code 10)"},
      {[](wire::Status& m) { m.set_last_ring_sequence(7658109145786016965ull); },
       "last_ring_sequence = 7658109145786016965"},
      {[](wire::Status& m) { m.set_marks(1ull << 62); }, "marks = "},
  };
  int index = 0;
  for (const auto& [change, expected] : cases) {
    INFO("case " << index++ << ": " << expected);
    wire::Status message = statusMessage(status);
    change(message);
    const std::string why = statusRefusal(message);
    CHECK_THAT(why, Catch::Contains(expected));
    CHECK_THAT(why, Catch::StartsWith("status (sequence"));
  }
}

TEST_CASE("encodeStatus sends only what decodes: figures it cannot vouch for as 0") {
  wire::DaemonStatus status = sampleStatus();
  status.uptimeS = kNaN;
  status.stages[0].fps = kInf;
  status.stages[1].busyPct = -5.0;
  status.stages[1].lastProgressAgeS = kNaN;
  status.distanceMm = 1e300;
  status.diameterMm = 25'000.0;
  status.ovalityPct = 0.5;
  status.nominalDiameterMm = 0.1;  // a rig.yaml typo
  status.laserPlane.normal = Eigen::Vector3d(0.0, 0.0, 0.0);
  status.health = std::string("stall\x1b[31m ") + std::string(10'000, 'h');
  status.source = "bad \xff utf-8";
  const wire::StageStatus extra = status.stages[0];
  status.stages.resize(80, extra);
  const wire::DaemonStatus decoded = wire::decodeStatus(wire::encodeStatus(status));
  CHECK(decoded.uptimeS == 0.0);
  CHECK(decoded.stages.size() == wire::kMaxStages);
  CHECK(decoded.stages[0].fps == 0.0);
  CHECK(decoded.stages[1].busyPct == 0.0);
  CHECK(decoded.stages[1].lastProgressAgeS == 0.0);
  CHECK(decoded.distanceMm == 0.0);
  CHECK(decoded.diameterMm == 0.0);
  CHECK(decoded.ovalityPct == 0.0);  // of no diameter
  CHECK(decoded.nominalDiameterMm == 0.0);
  CHECK_FALSE(decoded.laserPlane.known);
  CHECK(decoded.health.size() <= wire::kMaxTextBytes);
  CHECK_THAT(decoded.health, Catch::StartsWith("stall\xEF\xBF\xBD[31m hhh"));
  CHECK(decoded.source == "bad \xEF\xBF\xBD utf-8");
  // What is within the limits is untouched.
  CHECK(decoded.stages[0].processed == status.stages[0].processed);
  CHECK(decoded.marks == status.marks);
}

TEST_CASE("a mark outside the limits is refused, and a huge label costs nothing to refuse") {
  const wire::PositionMark mark{.sequence = 2,
                                .timeNs = 1'000'000,
                                .distanceMm = 120.5,
                                .label = "manhole 3",
                                .sessionId = 7};
  const auto refusalOf = [](const wire::Mark& message) {
    return refusal([&] { wire::decodeMark(message.SerializeAsString()); });
  };
  wire::Mark good;
  REQUIRE(good.ParseFromString(wire::encodeMark(mark)));
  REQUIRE(refusalOf(good).empty());
  const std::vector<std::pair<std::function<void(wire::Mark&)>, std::string>> cases = {
      {[](wire::Mark& m) { m.set_label(std::string(100'000, 'x')); },
       "label: the MARK label has 100000 bytes, more than any label of 64 characters can have "
       "(256)"},
      {[](wire::Mark& m) { m.set_label(std::string(65, 'x')); }, "has 65 characters, too long"},
      {[](wire::Mark& m) { m.set_label(""); }, "MARK needs a label"},
      {[](wire::Mark& m) { m.set_label("a\x1b[2J"); }, "control character (code 27)"},
      {[](wire::Mark& m) { m.set_distance_mm(kNaN); },
       "distance_mm = nan is outside [-1e+08, 1e+08] mm"},
      {[](wire::Mark& m) { m.set_sequence(1ull << 50); }, "sequence = 1125899906842624"},
      {[](wire::Mark& m) { m.set_time_ns(-7); }, "time_ns = -7 is negative"},
  };
  for (const auto& [change, expected] : cases) {
    INFO(expected);
    wire::Mark message = good;
    change(message);
    const std::string why = refusalOf(message);
    CHECK_THAT(why, Catch::Contains(expected));
    CHECK_THAT(why, Catch::StartsWith("mark (sequence"));
    CHECK(why.size() < 1000);  // the label itself is never quoted
  }
  // The daemon validates labels before it marks; an unvalidated one is a programming error.
  wire::PositionMark bad = mark;
  bad.label = std::string(300, 'y');
  CHECK_THROWS_WITH(wire::encodeMark(bad), Catch::Contains("cannot be sent"));
}

TEST_CASE("an over-long MARK label is refused with its size, before its characters are read") {
  const std::string huge(100'000, 'x');
  CHECK_THAT(wire::validateControlRequest({wire::Command::Mark, huge}).value_or(""),
             Catch::Contains("the MARK label has 100000 bytes, more than any label of 64 "
                             "characters can have (256)"));
  // 64 characters of four bytes each are fine; one byte more is not.
  std::string emoji;
  for (std::size_t i = 0; i < wire::kMaxLabelLength; ++i) emoji += "\xF0\x9F\x9A\xA7";
  CHECK_FALSE(wire::validateControlRequest({wire::Command::Mark, emoji}).has_value());
  CHECK_THAT(wire::validateControlRequest({wire::Command::Mark, emoji + "x"}).value_or(""),
             Catch::Contains("257 bytes"));
  // The daemon's decoder does not carry such a label further, and says why.
  CHECK_THAT(refusal([&] {
               wire::decodeControlRequest(wire::encodeControlRequest({wire::Command::Mark, huge}));
             }),
             Catch::Contains("control request: label has 100000 bytes, more than the limit of "
                             "256"));
}

TEST_CASE("a control reply outside the limits is refused, and ours always decode") {
  const auto refusalOf = [](const wire::ControlResponse& message) {
    return refusal([&] { wire::decodeControlReply(message.SerializeAsString()); });
  };
  wire::ControlResponse message;
  REQUIRE(message.ParseFromString(
      wire::encodeControlReply({true, "marked 'manhole 3'", sampleStatus(), 120.5})));
  REQUIRE(refusalOf(message).empty());
  wire::ControlResponse changed = message;
  changed.set_mark_distance_mm(kInf);
  CHECK_THAT(refusalOf(changed), Catch::Contains("mark_distance_mm = inf is outside"));
  changed = message;
  changed.set_message("ok\x1b]0;pwned\x07");
  CHECK_THAT(refusalOf(changed), Catch::Contains("message contains a control character (code 27)"));
  changed = message;
  changed.mutable_status()->set_ovality_pct(kNaN);
  CHECK_THAT(refusalOf(changed), Catch::Contains("control reply's status (sequence 12): "
                                                 "ovality_pct = nan"));

  // Our encoder makes any reply decodable: the message quotes what a client sent.
  wire::DaemonStatus hostile = sampleStatus();
  hostile.stages[0].fps = kNaN;
  const wire::ControlReply reply{false, "request refused: \x01\x02" + std::string(20'000, 'r'),
                                 hostile, kNaN};
  const wire::ControlReply decoded = wire::decodeControlReply(wire::encodeControlReply(reply));
  CHECK(decoded.message.size() <= wire::kMaxTextBytes);
  CHECK_THAT(decoded.message, Catch::StartsWith("request refused: \xEF\xBF\xBD\xEF\xBF\xBDrrr"));
  CHECK(decoded.markDistanceMm == 0.0);
  REQUIRE(decoded.status.has_value());
  CHECK(decoded.status->stages[0].fps == 0.0);
}
