// RingEncoder / decodeRing: bit-exact round trips, version rules, rejection of inconsistent
// payloads, and no allocation per encode in steady state.
#include <catch2/catch.hpp>

#include <vector>

#include "allocation_counter.h"
#include "pipescan/wire/protocol.h"
#include "pipescan/wire/ring_codec.h"
#include "pipescan/wire/wire_error.h"
#include "pipescan/wire/wire_limits.h"
#include "wire/pipescan.pb.h"
#include "wire_test_data.h"

namespace wire = pipescan::wire;
using pipescan::profile::PointMethod;
using pipescan::profile::RingScan;
using wire::test::syntheticRing;
using wire::test::SyntheticRingOptions;

namespace {

// Every bit of the 48 a sequence may use (docs/wire.md "Limits").
const wire::RingMeta kMeta{.sequence = 0xBA9876543210ull,
                           .publishTimeNs = 1234567890123,
                           .sessionId = 0x0123456789ABCDEFull};

RingScan roundTrip(const RingScan& ring, wire::RingMeta* metaOut = nullptr) {
  wire::RingEncoder encoder;
  const std::string payload = encoder.encode(ring, kMeta);
  RingScan decoded;
  decoded.points.assign(7, pipescan::profile::RingPoint{.valid = true});  // Must be replaced.
  wire::RingMeta meta;
  wire::decodeRing(payload, decoded, meta);
  if (metaOut != nullptr) *metaOut = meta;
  return decoded;
}

// A valid payload as the generated message, for tests that tamper with it.
wire::RingScan messageOf(const RingScan& ring) {
  wire::RingEncoder encoder;
  wire::RingScan message;
  REQUIRE(message.ParseFromString(encoder.encode(ring, kMeta)));
  return message;
}

void decode(const std::string& payload) {
  RingScan ring;
  wire::RingMeta meta;
  wire::decodeRing(payload, ring, meta);
}

}  // namespace

TEST_CASE("a ring survives encode and decode bit-exactly, colour or not") {
  const bool colour = GENERATE(true, false);
  const RingScan ring = syntheticRing({.rayCount = 3000, .invalidShare = 0.15, .colour = colour});
  wire::RingMeta meta;
  const RingScan decoded = roundTrip(ring, &meta);
  CHECK(wire::test::ringDifference(ring, decoded).empty());
  CHECK(meta.sequence == kMeta.sequence);
  CHECK(meta.publishTimeNs == kMeta.publishTimeNs);
  CHECK(meta.sessionId == kMeta.sessionId);

  // The data really exercises what the round trip claims.
  int methods[3] = {0, 0, 0};
  int coloured = 0;
  int invalid = 0;
  for (const auto& point : ring.points) {
    if (!point.valid) {
      ++invalid;
      continue;
    }
    ++methods[static_cast<int>(point.method)];
    coloured += point.hasColour ? 1 : 0;
  }
  CHECK(methods[0] > 0);
  CHECK(methods[1] > 0);
  CHECK(methods[2] > 0);
  CHECK(invalid > 300);
  CHECK((coloured > 0) == colour);
}

TEST_CASE("only valid points go on the wire, with their slots") {
  RingScan ring = syntheticRing({.rayCount = 1000, .invalidShare = 0.5});
  const wire::RingScan message = messageOf(ring);
  int valid = 0;
  std::vector<std::uint32_t> slots;
  for (std::size_t i = 0; i < ring.points.size(); ++i) {
    if (!ring.points[i].valid) continue;
    ++valid;
    slots.push_back(static_cast<std::uint32_t>(i));
  }
  CHECK(message.ray_count() == 1000);
  REQUIRE(message.ray_index_size() == valid);
  CHECK(std::vector<std::uint32_t>(message.ray_index().begin(), message.ray_index().end()) ==
        slots);
  CHECK(message.version().major() == wire::kVersionMajor);
  CHECK(message.version().minor() == wire::kVersionMinor);
}

TEST_CASE("a colour of a point without colour is not invented, and an uncoloured ring omits it") {
  RingScan ring = syntheticRing({.rayCount = 1000, .colour = false});
  CHECK(messageOf(ring).colour_size() == 0);
  // One coloured point puts the array on the wire for every point, alpha telling which.
  for (auto& point : ring.points) {
    if (!point.valid) continue;
    point.hasColour = true;
    point.red = 10;
    break;
  }
  const wire::RingScan message = messageOf(ring);
  CHECK(message.colour_size() == message.ray_index_size());
  CHECK(message.colour(0) == 0xFF0A0000u);
  CHECK(wire::test::ringDifference(ring, roundTrip(ring)).empty());
}

TEST_CASE("empty and invalid rings round-trip") {
  SECTION("no slots at all") {
    RingScan ring;
    ring.frameIndex = 42;
    const RingScan decoded = roundTrip(ring);
    CHECK(decoded.points.empty());
    CHECK(wire::test::ringDifference(ring, decoded).empty());
  }
  SECTION("slots but no valid point (laser off)") {
    RingScan ring = syntheticRing({.rayCount = 2000, .invalidShare = 1.0});
    ring.valid = false;
    const wire::RingScan message = messageOf(ring);
    CHECK(message.ray_count() == 2000);
    CHECK(message.ray_index_size() == 0);
    const RingScan decoded = roundTrip(ring);
    CHECK(decoded.points.size() == 2000);
    CHECK(wire::test::ringDifference(ring, decoded).empty());
  }
}

TEST_CASE("the encoder reuses its buffer and reflects the latest ring") {
  wire::RingEncoder encoder;
  const RingScan big = syntheticRing({.rayCount = 3000, .seed = 3});
  const RingScan small = syntheticRing({.rayCount = 1000, .invalidShare = 0.9, .seed = 4});
  const std::string& first = encoder.encode(big, kMeta);
  const std::string& second = encoder.encode(small, kMeta);
  CHECK(&first == &second);
  RingScan decoded;
  wire::RingMeta meta;
  wire::decodeRing(second, decoded, meta);
  CHECK(wire::test::ringDifference(small, decoded).empty());
}

TEST_CASE("a ring of another major version is refused with what to do") {
  wire::RingScan message = messageOf(syntheticRing({.rayCount = 1000}));
  message.mutable_version()->set_major(2);
  message.mutable_version()->set_minor(3);
  CHECK_THROWS_MATCHES(
      decode(message.SerializeAsString()), wire::WireError,
      Catch::Matchers::Message("ring scan of wire version 2.x; this build decodes 1.x: update "
                               "pipescan"));
  message.mutable_version()->set_major(0);
  CHECK_THROWS_WITH(decode(message.SerializeAsString()),
                    Catch::Contains("version 0.x") && Catch::Contains("update the sender"));
  message.clear_version();
  CHECK_THROWS_WITH(decode(message.SerializeAsString()), Catch::Contains("no version field"));
}

TEST_CASE("a ring of a newer minor version with unknown fields decodes") {
  const RingScan ring = syntheticRing({.rayCount = 1000, .seed = 9});
  wire::RingScan message = messageOf(ring);
  message.mutable_version()->set_minor(7);
  std::string payload = message.SerializeAsString();
  // Fields a 1.7 sender might add: a sub-message, a varint, and a field inside Version
  // (protobuf merges the repeated Version occurrence into the first).
  wire::test::appendLengthDelimited(payload, 1000, "per-point intensity, say");
  wire::test::appendVarintField(payload, 57, 123456789);
  std::string versionExtra;
  wire::test::appendVarintField(versionExtra, 3, 5);  // Version.patch, unknown to 1.0.
  wire::test::appendLengthDelimited(payload, 1, versionExtra);

  RingScan decoded;
  wire::RingMeta meta;
  REQUIRE_NOTHROW(wire::decodeRing(payload, decoded, meta));
  CHECK(wire::test::ringDifference(ring, decoded).empty());
  CHECK(meta.sessionId == kMeta.sessionId);
}

TEST_CASE("inconsistent rings are refused with the reason") {
  const RingScan ring = syntheticRing({.rayCount = 1000, .invalidShare = 0.2, .seed = 5});
  wire::RingScan message = messageOf(ring);
  const auto refuses = [&](const std::string& expected) {
    CHECK_THROWS_MATCHES(decode(message.SerializeAsString()), wire::WireError,
                         Catch::Matchers::Predicate<std::exception>(
                             [&](const std::exception& error) {
                               return std::string(error.what()).find(expected) != std::string::npos;
                             },
                             "message contains \"" + expected + "\""));
  };
  SECTION("an array longer than ray_index") {
    message.add_y_mm(1.0f);
    refuses("y_mm has " + std::to_string(message.ray_index_size() + 1) +
            " entries but ray_index has " + std::to_string(message.ray_index_size()));
  }
  SECTION("a method string shorter than ray_index") {
    message.mutable_method()->pop_back();
    refuses("method has");
  }
  SECTION("a colour array of the wrong length") {
    message.add_colour(0xFF000000u);
    refuses("colour has");
  }
  SECTION("a slot beyond ray_count") {
    message.set_ray_index(message.ray_index_size() - 1, 1000);
    refuses("is out of range for ray_count 1000");
  }
  SECTION("slots out of order") {
    const std::uint32_t first = message.ray_index(0);
    message.set_ray_index(0, message.ray_index(1));
    message.set_ray_index(1, first);
    refuses("does not increase strictly");
  }
  SECTION("a repeated slot") {
    message.set_ray_index(1, message.ray_index(0));
    refuses("does not increase strictly");
  }
  SECTION("an unknown method byte") {
    (*message.mutable_method())[3] = '\x03';
    refuses("method[3] = 3 is not a known method");
  }
  SECTION("more rays than the limit") {
    message.set_ray_count(wire::kMaxRayCount + 1);
    refuses("ray_count 12001 is above the limit of 12000 rays");
  }
  SECTION("a reason run with an unknown reason") {
    message.set_reason_runs(0, (message.reason_runs(0) & ~0xFu) | 0xAu);
    refuses("has reason 10");
  }
  SECTION("a reason run of no slot") {
    message.add_reason_runs(1u);
    refuses("length 0");
  }
  SECTION("reason runs that do not cover ray_count") {
    const int last = message.reason_runs_size() - 1;
    message.set_reason_runs(last, message.reason_runs(last) + (1u << wire::kReasonRunShift));
    refuses("reason_runs cover 1001 slots, not ray_count 1000");
  }
  SECTION("a listed slot whose reason says it has no point") {
    // The first run is of the first slot; make it (and only it) "water".
    message.clear_reason_runs();
    message.add_reason_runs((1u << wire::kReasonRunShift) | (message.ray_index(0) == 0 ? 5u : 0u));
    message.add_reason_runs((999u << wire::kReasonRunShift) | 0u);
    refuses("slot ");
  }
  SECTION("a wall share that is not a percentage") {
    message.set_wall_share_pct(2, -1.0f);
    refuses("wall_share_pct[2] = -1");
  }
  SECTION("wall shares that do not sum to 100") {
    message.set_wall_share_pct(0, message.wall_share_pct(0) - 2.0f);
    refuses("wall_share_pct sums to");
  }
  SECTION("fewer wall shares than reasons") {
    message.mutable_wall_share_pct()->RemoveLast();
    refuses("wall_share_pct has 9 entries");
  }
  SECTION("points but ray_count 0") {
    message.set_ray_count(0);
    refuses("ray_count is 0 but");
  }
  SECTION("bytes that are no protobuf message") {
    CHECK_THROWS_WITH(decode(std::string("\xff\xff\xff\xff\x0f", 5)),
                      Catch::Contains("is not a valid protobuf pipescan.wire.RingScan"));
    const std::string truncated = message.SerializeAsString().substr(0, 100);
    CHECK_THROWS_AS(decode(truncated), wire::WireError);
  }
}

TEST_CASE("every slot's missing-wall reason and the ring's shares go through the wire, in runs") {
  const RingScan ring = syntheticRing({.rayCount = 3000, .invalidShare = 0.3, .seed = 8});
  const wire::RingScan message = messageOf(ring);
  // Runs: far fewer entries than slots (the synthetic reasons change every 7 slots at most).
  CHECK(message.reason_runs_size() < 3000 / 2);
  REQUIRE(message.wall_share_pct_size() == static_cast<int>(pipescan::profile::kWallReasonCount));
  double sum = 0.0;
  for (const float share : message.wall_share_pct()) sum += static_cast<double>(share);
  CHECK(sum == Approx(100.0).margin(1e-3));
  CHECK(message.wall_share_pct(0) == Approx(ring.coveragePct).margin(2.0));
  RingScan decoded;
  wire::RingMeta meta;
  wire::decodeRing(message.SerializeAsString(), decoded, meta);
  CHECK(wire::test::ringDifference(ring, decoded).empty());

  // A sender before 1.4: no reasons, no shares; slots without points are "not known".
  wire::RingScan old = message;
  old.clear_reason_runs();
  old.clear_wall_share_pct();
  wire::decodeRing(old.SerializeAsString(), decoded, meta);
  for (const auto& point : decoded.points) {
    CHECK(point.reason == (point.valid ? pipescan::profile::WallReason::Measured
                                       : pipescan::profile::WallReason::Outlier));
  }
  CHECK(decoded.wallSharePct[0] == 0.0f);
}

TEST_CASE("the encoder refuses more rays than the wire allows") {
  RingScan ring;
  ring.points.resize(wire::kMaxRayCount + 1);
  wire::RingEncoder encoder;
  CHECK_THROWS_WITH(encoder.encode(ring, kMeta), Catch::Contains("configure at most"));
}

TEST_CASE("encoding allocates nothing per ring in steady state") {
  // Rings as the scan core produces them: varying valid slots, colour on and off.
  std::vector<RingScan> rings;
  for (std::uint32_t seed = 1; seed <= 6; ++seed) {
    rings.push_back(syntheticRing(
        {.rayCount = 3000, .invalidShare = 0.05 * seed, .colour = seed % 2 == 0, .seed = seed}));
  }
  wire::RingEncoder encoder;
  const std::uint64_t beforeFirst = wire::test::allocationCount();
  for (const RingScan& ring : rings) encoder.encode(ring, kMeta);  // Grows to the largest ring.
  CHECK(wire::test::allocationCount() > beforeFirst);              // The counter does count.

  std::size_t bytes = 0;
  const std::uint64_t before = wire::test::allocationCount();
  for (int repeat = 0; repeat < 20; ++repeat) {
    for (const RingScan& ring : rings) {
      wire::RingMeta meta = kMeta;
      meta.sequence = static_cast<std::uint64_t>(repeat);
      bytes += encoder.encode(ring, meta).size();
    }
  }
  const std::uint64_t after = wire::test::allocationCount();
  CHECK(after - before == 0);
  CHECK(bytes > 0);
}
