// TetherSink, the daemon's RingSink, against a live ZeroMQ subscriber on an ipc endpoint and a
// real Recorder: what a station receives and what the recording holds.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipescan/common/monotonic_clock.h"
#include "pipescan/pipeline/tether_sink.h"
#include "pipescan/record/mcap_reader.h"
#include "pipescan/record/recorder.h"
#include "pipescan/tether/publisher.h"
#include "pipescan/tether/subscriber.h"
#include "pipescan/wire/daemon_status.h"
#include "pipescan/wire/position_mark.h"
#include "pipescan/wire/protocol.h"
#include "pipescan/wire/ring_codec.h"
#include "support/temp_dir.h"

using namespace pipescan;
using namespace std::chrono_literals;

namespace {

record::RecorderOptions recorderOptions(const std::filesystem::path& directory) {
  record::RecorderOptions options;
  options.directory = directory;
  options.rotateBytes = 0;
  options.minFreeBytes = 0;
  options.resumeMarginBytes = 0;
  options.freeSpace = [](const std::filesystem::path&) { return std::uint64_t{1} << 40; };
  return options;
}

profile::RingScan makeRing(std::int64_t frameIndex, double distanceMm) {
  profile::RingScan ring;
  ring.frameIndex = frameIndex;
  ring.distanceMm = distanceMm;
  ring.valid = true;
  ring.diameterMm = 300.0;
  ring.points.assign(8, profile::RingPoint{});
  for (std::size_t i = 0; i < ring.points.size(); ++i) {
    profile::RingPoint& point = ring.points[i];
    point.valid = true;
    point.clockDeg = static_cast<float>(45 * i);
    point.radiusMm = 150.0f;
    point.positionMm = {150.0f, 0.0f, static_cast<float>(distanceMm)};
  }
  return ring;
}

pipeline::RingTiming timingOf(std::uint64_t sequence) {
  return {sequence, monotonicNs(), monotonicNs()};
}

// A subscriber that sees what a station sees, from the first status it receives on.
struct Station {
  explicit Station(const std::string& endpoint) : subscriber(endpoint) {}

  // Ticks `sink` until a status arrives: ZeroMQ connects a subscriber asynchronously and drops
  // what is published before, so nothing else is published until this returns true.
  bool join(pipeline::TetherSink& sink) {
    const auto giveUp = std::chrono::steady_clock::now() + 10s;
    while (std::chrono::steady_clock::now() < giveUp) {
      sink.tick();
      tether::TetherMessage message;
      if (subscriber.receive(message, 20ms) && message.topic == wire::kStatusTopic) return true;
    }
    return false;
  }

  // The next message on `topic`, skipping others, ticking `sink` meanwhile as its publish
  // thread would (the status goes out once per status period); nullopt after 5 s.
  std::optional<std::string> next(std::string_view topic, pipeline::TetherSink& sink) {
    const auto giveUp = std::chrono::steady_clock::now() + 5s;
    tether::TetherMessage message;
    while (std::chrono::steady_clock::now() < giveUp) {
      if (subscriber.receive(message, 20ms) && message.topic == topic) {
        return std::string(message.payloadView());
      }
      sink.tick();
    }
    return std::nullopt;
  }

  tether::Subscriber subscriber;
};

}  // namespace

TEST_CASE("TetherSink publishes rings, status and marks to the tether and records them") {
  testing::TempDir dir("pipescan-sink");
  const std::string endpoint = "ipc://" + (dir / "tether.ipc").string();
  tether::Publisher publisher(endpoint, 1000);
  record::Recorder recorder(recorderOptions(dir / "recording"));
  pipeline::TetherSink sink(&publisher, &recorder,
                            {.statusHz = 50.0, .sessionId = 77, .startNs = monotonicNs()});
  Station station(endpoint);
  REQUIRE(station.join(sink));

  sink.publishRing(makeRing(10, 1000.0), timingOf(0), nullptr);
  sink.publishRing(makeRing(11, 1005.0), timingOf(1), nullptr);
  CHECK(sink.queueMark("weld") == 1005.0);  // at the distance of the last ring
  sink.tick();

  wire::RingDecoder decoder;
  profile::RingScan ring;
  wire::RingMeta meta;
  for (std::int64_t k = 0; k < 2; ++k) {
    const auto payload = station.next(wire::kRingTopic, sink);
    REQUIRE(payload);
    decoder.decode(*payload, ring, meta);
    CHECK(ring.frameIndex == 10 + k);
    CHECK(meta.sequence == static_cast<std::uint64_t>(k));
    CHECK(meta.sessionId == 77);
  }
  const auto mark = station.next(wire::kMarkTopic, sink);
  REQUIRE(mark);
  CHECK(wire::decodeMark(*mark).label == "weld");
  CHECK(wire::decodeMark(*mark).distanceMm == 1005.0);
  const auto status = station.next(wire::kStatusTopic, sink);
  REQUIRE(status);
  const wire::DaemonStatus decoded = wire::decodeStatus(*status);
  CHECK(decoded.ringsPublished == 2);
  CHECK(decoded.sessionId == 77);
  CHECK(decoded.health == "ok");

  sink.finish();
  CHECK(sink.finished());
  std::vector<std::string> topics;
  std::vector<std::int64_t> frameIndices;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "recording")) {
    record::McapReader reader(entry.path());
    record::McapMessage message;
    while (reader.next(message)) {
      topics.emplace_back(message.topic);
      if (message.topic == wire::kRingTopic) {
        decoder.decode(
            {reinterpret_cast<const char*>(message.payload.data()), message.payload.size()}, ring,
            meta);
        frameIndices.push_back(ring.frameIndex);
      }
    }
    CHECK(reader.report().complete);
  }
  CHECK(frameIndices == std::vector<std::int64_t>{10, 11});
  auto count = [&](std::string_view topic) {
    return std::count(topics.begin(), topics.end(), topic);
  };
  CHECK(count(wire::kMarkTopic) == 1);
  CHECK(count(wire::kStatusTopic) >= 2);  // the ticks' and finish()'s
}

TEST_CASE("TetherSink's latest status shows a new state and a new mark at once") {
  pipeline::TetherSink sink(nullptr, nullptr, {.statusHz = 1.0, .sessionId = 1, .startNs = 0});
  sink.tick();  // builds the first status
  CHECK(sink.latestStatus().state == "scanning");
  sink.setState("paused");  // what a control reply to STOP carries, before any new status
  CHECK(sink.latestStatus().state == "paused");
  sink.queueMark("joint");
  CHECK(sink.latestStatus().marks == 1);
}

TEST_CASE("A ring the wire cannot carry is counted and dropped, and publishing goes on") {
  testing::TempDir dir("pipescan-sink");
  const std::string endpoint = "ipc://" + (dir / "tether.ipc").string();
  tether::Publisher publisher(endpoint, 1000);
  pipeline::TetherSink sink(&publisher, nullptr,
                            {.statusHz = 50.0, .sessionId = 5, .startNs = monotonicNs()});
  Station station(endpoint);
  REQUIRE(station.join(sink));

  // 1000 km along the pipe: a broken odometry, outside docs/wire.md's distance limit.
  REQUIRE_NOTHROW(sink.publishRing(makeRing(3, 1e9), timingOf(0), nullptr));
  CHECK(sink.ringsNotEncoded() == 1);
  sink.publishRing(makeRing(4, 20.0), timingOf(1), nullptr);
  const auto payload = station.next(wire::kRingTopic, sink);
  REQUIRE(payload);
  profile::RingScan ring;
  wire::RingMeta meta;
  wire::decodeRing(*payload, ring, meta);
  CHECK(ring.frameIndex == 4);  // the next ring, first on the wire
  CHECK(meta.sequence == 0);    // the dropped ring took no sequence number
  sink.tick();
  const auto status = station.next(wire::kStatusTopic, sink);
  REQUIRE(status);
  CHECK_THAT(wire::decodeStatus(*status).health,
             Catch::Contains("1 rings could not be encoded and were dropped"));
}
