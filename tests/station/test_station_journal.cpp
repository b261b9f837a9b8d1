#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pipescan/wire/backfill.h"
#include "pipescan/wire/daemon_status.h"
#include "pipescan/wire/position_mark.h"
#include "pipescan/wire/protocol.h"
#include "pipescan/wire/ring_codec.h"
#include "station_journal.h"
#include "support/temp_dir.h"
#include "wire/wire_test_data.h"

namespace {

using namespace pipescan;

// What a replay fed, in order: "ring S:N", "status S@T", "mark S@T" (S the session).
struct Fed {
  std::vector<std::string> items;
  void add(std::string_view topic, std::string_view payload) {
    if (topic == wire::kRingTopic) {
      const auto meta = wire::peekRingMeta(payload);
      items.push_back("ring " + std::to_string(meta.sessionId) + ":" +
                      std::to_string(meta.sequence));
    } else if (topic == wire::kStatusTopic) {
      const auto status = wire::decodeStatus(payload);
      items.push_back("status " + std::to_string(status.sessionId) + "@" +
                      std::to_string(status.timeNs));
    } else {
      const auto mark = wire::decodeMark(payload);
      items.push_back("mark " + std::to_string(mark.sessionId) + "@" + std::to_string(mark.timeNs));
    }
  }
};

class JournalScript {
 public:
  explicit JournalScript(const std::filesystem::path& path) : journal_(path) {}
  // A ring of `session` with `sequence`, published at 1000 * (sequence + 1) ns.
  void ring(std::uint64_t session, std::uint64_t sequence) {
    wire::RingMeta meta;
    meta.sessionId = session;
    meta.sequence = sequence;
    meta.publishTimeNs = static_cast<std::int64_t>(1000 * (sequence + 1));
    const auto ring = wire::test::syntheticRing({.rayCount = 1000,
                                                 .invalidShare = 0.1,
                                                 .colour = false,
                                                 .seed = static_cast<std::uint32_t>(sequence + 1)});
    REQUIRE(journal_.write(wire::kRingTopic, encoder_.encode(ring, meta), meta.publishTimeNs));
  }
  void status(std::uint64_t session, std::int64_t timeNs) {
    wire::DaemonStatus status;
    status.sessionId = session;
    status.timeNs = timeNs;
    status.state = "scanning";
    status.health = "ok";
    REQUIRE(journal_.write(wire::kStatusTopic, wire::encodeStatus(status), timeNs));
  }
  void mark(std::uint64_t session, std::int64_t timeNs) {
    wire::PositionMark mark;
    mark.sessionId = session;
    mark.timeNs = timeNs;
    mark.label = "joint";
    REQUIRE(journal_.write(wire::kMarkTopic, wire::encodeMark(mark), timeNs));
  }
  void flush() { REQUIRE(journal_.flush()); }
  void close() { REQUIRE(journal_.close()); }

 private:
  app::JournalWriter journal_;
  wire::RingEncoder encoder_;
};

Fed replay(const std::filesystem::path& path, app::JournalRebuild& result) {
  Fed fed;
  std::int64_t lastDone = 0;
  result = app::replayJournalInOrder(
      path, [&](std::string_view topic, std::string_view payload) { fed.add(topic, payload); },
      [&](std::int64_t done, std::int64_t total) {
        CHECK(done > lastDone);
        CHECK(done <= total);
        lastDone = done;
      });
  return fed;
}

}  // namespace

TEST_CASE("The journal replays backfilled rings where the daemon published them, each once") {
  testing::TempDir dir("journal-order");
  const auto path = dir / "journal.mcap";
  {
    JournalScript script(path);
    script.status(5, 500);  // before ring 0
    script.ring(5, 0);
    script.ring(5, 1);
    script.status(5, 2500);  // after ring 1
    script.ring(5, 4);       // 2 and 3 lost on the way ...
    script.mark(5, 5500);
    script.flush();  // ... and backfilled in a later chunk:
    script.ring(5, 3);
    script.ring(5, 2);
    script.ring(5, 4);  // received twice
    script.ring(9, 1);  // the daemon restarted; its ring 0 came later by backfill
    script.status(9, 1500);
    script.ring(9, 0);
    script.close();
  }
  app::JournalRebuild result;
  const Fed fed = replay(path, result);
  const std::vector<std::string> expected = {
      "status 5@500", "ring 5:0",    "ring 5:1", "status 5@2500", "ring 5:2", "ring 5:3",
      "ring 5:4",     "mark 5@5500", "ring 9:0", "status 9@1500", "ring 9:1"};
  CHECK(fed.items == expected);
  CHECK(result.rings == 7);
  CHECK(result.duplicates == 1);
  CHECK(result.journalComplete);
}

TEST_CASE("A journal cut short by a crash replays every chunk written through before it") {
  testing::TempDir dir("journal-crash");
  const auto path = dir / "journal.mcap";
  {
    JournalScript script(path);
    for (std::uint64_t sequence = 0; sequence < 6; ++sequence) script.ring(3, sequence);
    script.flush();
    script.ring(3, 7);
    script.ring(3, 6);
    script.flush();
    script.ring(3, 8);  // in the open chunk when the station dies
    // The journal is left as a kill -9 leaves it: copied before close() writes the end.
    std::filesystem::copy_file(path, dir / "crashed.mcap");
  }
  app::JournalRebuild result;
  const Fed fed = replay(dir / "crashed.mcap", result);
  std::vector<std::string> expected;
  for (int sequence = 0; sequence < 8; ++sequence) {
    expected.push_back("ring 3:" + std::to_string(sequence));
  }
  CHECK(fed.items == expected);
  CHECK_FALSE(result.journalComplete);
}
