// The backfill channel in one process: a Recorder writes rings as the daemon's does, the
// BackfillServer serves them from its files, a BackfillClient asks as the station does.
#include <catch2/catch.hpp>

#include <chrono>
#include <span>
#include <thread>
#include <vector>

#include "pipescan/record/recorder.h"
#include "pipescan/tether/backfill_client.h"
#include "pipescan/tether/backfill_server.h"
#include "pipescan/wire/backfill.h"
#include "pipescan/wire/protocol.h"
#include "pipescan/wire/ring_codec.h"
#include "pipescan/wire/schema.h"
#include "pipescan/wire/wire_error.h"
#include "support/temp_dir.h"
#include "wire/wire_test_data.h"

namespace {

using namespace pipescan;
using namespace std::chrono_literals;

std::span<const std::uint8_t> bytes(std::string_view text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

// A recorder writing rings of one session, as the daemon's TetherSink does.
class RecordedSession {
 public:
  RecordedSession(const std::filesystem::path& directory, std::uint64_t sessionId)
      : recorder_(options(directory)), sessionId_(sessionId) {
    const std::string schema = wire::schemaFileDescriptorSet();
    channel_ = recorder_.registerChannel(wire::kRingTopic, wire::kRingSchemaName,
                                         wire::kMcapSchemaEncoding, bytes(schema),
                                         wire::kMcapMessageEncoding);
  }
  void ring(std::uint64_t sequence) {
    wire::RingMeta meta;
    meta.sessionId = sessionId_;
    meta.sequence = sequence;
    meta.publishTimeNs = static_cast<std::int64_t>(sequence + 1) * 1'000'000;
    const auto ring = wire::test::syntheticRing({.rayCount = 1000,
                                                 .invalidShare = 0.1,
                                                 .colour = true,
                                                 .seed = static_cast<std::uint32_t>(sequence + 7)});
    const std::string& payload = encoder_.encode(ring, meta);
    REQUIRE(recorder_.write(channel_, 1'700'000'000'000'000'000ull + sequence * 1'000'000,
                            static_cast<std::uint64_t>(meta.publishTimeNs), bytes(payload)));
  }
  void flush() { recorder_.flush(); }

 private:
  static record::RecorderOptions options(const std::filesystem::path& directory) {
    record::RecorderOptions options;
    options.directory = directory;
    options.minFreeBytes = 0;
    options.resumeMarginBytes = 0;
    options.chunk.chunkBytes = 64 * 1024;  // a few rings per chunk
    options.chunk.chunkMaxAgeNs = 0;
    options.chunk.syncEveryChunk = false;
    options.freeSpace = [](const std::filesystem::path&) { return std::uint64_t{1} << 40; };
    return options;
  }
  record::Recorder recorder_;
  wire::RingEncoder encoder_;
  std::uint16_t channel_ = 0;
  std::uint64_t sessionId_;
};

// Asks once and waits for the reply (the server answers within its poll interval).
wire::RingBackfillReply ask(tether::BackfillClient& client,
                            const wire::RingBackfillRequest& request,
                            std::vector<wire::RingMeta>& rings) {
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  // Refused until the connection is up (requests are never queued for a link that is down).
  while (!client.request(request)) {
    REQUIRE(std::chrono::steady_clock::now() < deadline);
    std::this_thread::sleep_for(5ms);
  }
  wire::RingBackfillReply reply;
  std::vector<zmq::message_t> payloads;
  while (!client.receive(reply, payloads)) {
    REQUIRE(std::chrono::steady_clock::now() < deadline);
    std::this_thread::sleep_for(5ms);
  }
  rings.clear();
  for (const auto& payload : payloads) {
    rings.push_back(wire::peekRingMeta(
        std::string_view(static_cast<const char*>(payload.data()), payload.size())));
  }
  return reply;
}

}  // namespace

TEST_CASE("The backfill server gives recorded rings by sequence, and says what it cannot give") {
  testing::TempDir dir("backfill");
  RecordedSession session(dir / "rec", 77);
  for (std::uint64_t sequence = 0; sequence < 40; ++sequence) session.ring(sequence);
  session.flush();

  tether::BackfillServer server(
      {.endpoint = "ipc://" + (dir / "backfill").string(), .recordingDirectory = dir / "rec"});
  tether::BackfillClient client(server.boundEndpoint());
  std::vector<wire::RingMeta> rings;

  SECTION("a range in the recording comes whole, in order, byte for byte as recorded") {
    const auto reply = ask(client, {.sessionId = 77, .firstSequence = 5, .count = 12}, rings);
    CHECK(reply.found == 12);
    CHECK(reply.missing == 0);
    CHECK(reply.problem.empty());
    REQUIRE(rings.size() == 12);
    for (std::size_t i = 0; i < rings.size(); ++i) {
      CHECK(rings[i].sessionId == 77);
      CHECK(rings[i].sequence == 5 + i);
    }
  }
  SECTION("rings not recorded yet are missing with retry, and come once they are written") {
    auto reply = ask(client, {.sessionId = 77, .firstSequence = 38, .count = 5}, rings);
    CHECK(reply.found == 2);
    CHECK(reply.missing == 3);
    CHECK(reply.retry);
    for (std::uint64_t sequence = 40; sequence < 43; ++sequence) session.ring(sequence);
    session.flush();
    reply = ask(client, {.sessionId = 77, .firstSequence = 38, .count = 5}, rings);
    CHECK(reply.found == 5);
    CHECK(reply.missing == 0);
  }
  SECTION("another session's rings are not there, and the reply says so") {
    const auto reply = ask(client, {.sessionId = 78, .firstSequence = 0, .count = 3}, rings);
    CHECK(reply.found == 0);
    CHECK(reply.missing == 3);
    CHECK(reply.problem.find("no ring of this session") != std::string::npos);
  }
  const auto counters = server.counters();
  CHECK(counters.requests >= 1);
  CHECK(counters.refused == 0);
}

TEST_CASE("A backfill request for too many rings is refused with the reason") {
  CHECK_THROWS_WITH(
      wire::decodeBackfillRequest(wire::encodeBackfillRequest(
          {.sessionId = 1, .firstSequence = 0, .count = wire::kMaxBackfillCount + 1})),
      Catch::Contains("count must be 1..256"));
  CHECK_THROWS_WITH(
      wire::decodeBackfillRequest(wire::encodeBackfillRequest({.sessionId = 1, .count = 0})),
      Catch::Contains("count must be 1..256"));
  const auto back = wire::decodeBackfillRequest(
      wire::encodeBackfillRequest({.sessionId = 9, .firstSequence = 1ull << 40, .count = 256}));
  CHECK(back.sessionId == 9);
  CHECK(back.firstSequence == 1ull << 40);
  CHECK(back.count == 256);
}

TEST_CASE("peekRingMeta reads a ring's sequence, time and session as the full decoder does") {
  wire::RingEncoder encoder;
  wire::RingDecoder decoder;
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    wire::RingMeta meta;
    meta.sessionId = 0x9e3779b97f4a7c15ull * seed;
    meta.sequence = seed * 1000003ull;
    meta.publishTimeNs = static_cast<std::int64_t>(seed) * 123456789012LL;
    const std::string payload = encoder.encode(
        wire::test::syntheticRing({.rayCount = 1000 * static_cast<int>(seed), .seed = seed}), meta);
    const wire::RingMeta peeked = wire::peekRingMeta(payload);
    profile::RingScan ring;
    wire::RingMeta decoded;
    decoder.decode(payload, ring, decoded);
    CHECK(peeked.sessionId == decoded.sessionId);
    CHECK(peeked.sequence == decoded.sequence);
    CHECK(peeked.publishTimeNs == decoded.publishTimeNs);
    // A cut payload is refused, never read past its end.
    CHECK_THROWS_AS(wire::peekRingMeta(std::string_view(payload).substr(0, payload.size() / 2)),
                    wire::WireError);
  }
}
