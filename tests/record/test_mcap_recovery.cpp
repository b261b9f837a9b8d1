// McapReader on damaged files: it skips what is damaged, finds the next intact record, yields
// every message of every chunk that was not hit and never one from a chunk that failed, and
// reports what was lost. Expectations come from where the damage was put, not from the reader.

#include <algorithm>
#include <cstdio>
#include <random>
#include <set>

#include <catch2/catch.hpp>

#include "pipescan/record/mcap_reader.h"
#include "record/record_test_data.h"
#include "support/temp_dir.h"

using pipescan::record::McapMessage;
using pipescan::record::McapReader;
using pipescan::record::McapReadReport;
using pipescan::testing::ChunkLayout;
using pipescan::testing::countedTopic;
using pipescan::testing::payloadCounter;
using pipescan::testing::readFileBytes;
using pipescan::testing::RecordingLayout;
using pipescan::testing::TempDir;
using pipescan::testing::writeCountedRecording;
using pipescan::testing::writeFileBytes;

namespace {

constexpr std::uint64_t kChunkHeadBytes = 9 + 40;
// Offsets of a chunk header's fields from the chunk record's start (spec "Chunk").
constexpr std::uint64_t kLengthField = 1;
constexpr std::uint64_t kUncompressedField = 25;
constexpr std::uint64_t kCrcField = 33;
constexpr std::uint64_t kRecordsLengthField = 41;

struct Read {
  std::vector<std::int64_t> counters;  // -1: a damaged payload was yielded
  std::vector<std::uint64_t> recordOffsets;
  std::vector<std::uint32_t> indexes;
  bool fieldsMatch = true;  // every message's topic, sequence and times fit its counter
  McapReadReport report;
};

void take(const McapMessage& message, Read& read) {
  const std::int64_t counter = payloadCounter(message.payload);
  read.counters.push_back(counter);
  read.recordOffsets.push_back(message.recordOffset);
  read.indexes.push_back(message.indexInRecord);
  const auto n = static_cast<std::uint64_t>(counter);
  if (counter < 0 || message.sequence != n || message.logTimeNs != 1'000'000'000 + n * 1000 ||
      message.publishTimeNs != 2'000'000'000 + n || message.topic != countedTopic(n) ||
      message.schemaName != "pipescan.RingScan") {
    read.fieldsMatch = false;
  }
}

Read readAll(const std::filesystem::path& path) {
  Read read;
  McapReader reader(path);
  McapMessage message;
  while (reader.next(message)) {
    take(message, read);
  }
  read.report = reader.report();
  return read;
}

void flipBit(std::vector<std::uint8_t>& bytes, std::uint64_t offset, int bit) {
  bytes.at(offset) = static_cast<std::uint8_t>(bytes.at(offset) ^ (1u << bit));
}

void setLe64(std::vector<std::uint8_t>& bytes, std::uint64_t offset, std::uint64_t value) {
  for (int i = 0; i < 8; ++i) {
    bytes.at(offset + i) = static_cast<std::uint8_t>(value >> (8 * i));
  }
}

// Counters yielded, as a set, and whether they came in file order without repeats.
bool inOrderWithoutRepeats(const std::vector<std::int64_t>& counters) {
  for (std::size_t i = 1; i < counters.size(); ++i) {
    if (counters[i] <= counters[i - 1]) {
      return false;
    }
  }
  return true;
}

bool yieldedAll(const Read& read, const ChunkLayout& chunk) {
  std::size_t found = 0;
  for (const std::int64_t counter : read.counters) {
    const auto n = static_cast<std::uint64_t>(counter);
    found += counter >= 0 && n >= chunk.firstCounter && n < chunk.firstCounter + chunk.messages;
  }
  return found == chunk.messages;
}

bool yieldedAny(const Read& read, const ChunkLayout& chunk) {
  return std::any_of(read.counters.begin(), read.counters.end(), [&](std::int64_t counter) {
    const auto n = static_cast<std::uint64_t>(counter);
    return counter >= 0 && n >= chunk.firstCounter && n < chunk.firstCounter + chunk.messages;
  });
}

// Checks every property the reader promises for a damaged file, from the layout and the damaged
// offsets; returns the share of messages recovered.
double checkDamagedRead(const RecordingLayout& layout, const std::vector<std::uint64_t>& damaged,
                        const Read& read) {
  const std::uint64_t total = layout.messages();
  INFO(read.report.problem);
  CHECK(read.fieldsMatch);  // never a damaged payload, never a wrong topic or time
  CHECK(inOrderWithoutRepeats(read.counters));
  CHECK(read.report.messagesRecovered == read.counters.size());

  // Definitions (before the first chunk) and the summary can stand in for each other.
  const bool definitionsHit = std::any_of(damaged.begin(), damaged.end(),
                                          [&](std::uint64_t at) { return at < layout.dataStart; });
  const bool tailHit = std::any_of(damaged.begin(), damaged.end(),
                                   [&](std::uint64_t at) { return at >= layout.dataEnd; });
  std::uint64_t chunksRecovered = 0;
  std::uint64_t lostChunkBytes = 0;
  for (const ChunkLayout& chunk : layout.chunks) {
    int inRecords = 0;
    int inHeader = 0;
    for (const std::uint64_t at : damaged) {
      inRecords += at >= chunk.begin + kChunkHeadBytes && at < chunk.end;
      inHeader += at >= chunk.begin && at < chunk.begin + kChunkHeadBytes;
    }
    INFO("chunk at byte " << chunk.begin << ": " << inRecords << " hits in its records, "
                          << inHeader << " in its header");
    const bool any = yieldedAny(read, chunk);
    if (inRecords > 0) {
      CHECK_FALSE(any);  // its CRC failed: none of its messages
    } else if (inHeader <= 1 && !(definitionsHit && tailHit)) {
      CHECK(yieldedAll(read, chunk));  // intact, or its one damaged header field repaired
    } else {
      CHECK((!any || yieldedAll(read, chunk)));  // a chunk is taken whole or not at all
    }
    chunksRecovered += any ? 1 : 0;
    lostChunkBytes += any ? 0 : chunk.end - chunk.begin;
  }
  CHECK(read.report.chunksRecovered == chunksRecovered);
  const std::uint64_t lost = total - read.counters.size();
  CHECK(read.report.lostData() == (lost > 0 || read.report.chunksLost > 0));
  if (!tailHit) {
    // The summary is intact: its statistics make the counts exact.
    CHECK(read.report.messagesLostExact);
    CHECK(read.report.messagesLost == lost);
    CHECK(read.report.chunksLost == layout.chunks.size() - chunksRecovered);
  } else {
    CHECK(read.report.messagesLost <= lost);
    if (read.report.messagesLostExact) {
      CHECK(read.report.messagesLost == lost);
    }
  }
  if (!damaged.empty()) {
    CHECK_FALSE(read.report.complete);
    CHECK_THAT(read.report.problem, Catch::Contains(".mcap: "));
  }
  if (!read.report.cutShort && lost > 0) {
    CHECK(read.report.damagedRegions >= 1);
    CHECK(read.report.bytesSkipped >= lostChunkBytes);
  }
  CHECK(read.report.damagedRegions <= damaged.size());
  return static_cast<double>(read.counters.size()) / static_cast<double>(total);
}

}  // namespace

TEST_CASE("20 random bit flips lose only the chunks they hit, and the loss is reported",
          "[record]") {
  TempDir dir("pipescan-record");
  const auto clean = dir / "clean.mcap";
  // 120 chunks of 25 messages of 40..340 bytes: about 5.3 kB a chunk, 640 kB in all.
  const RecordingLayout layout = writeCountedRecording(clean, 120, 25, 300, true);
  const auto original = readFileBytes(clean);
  REQUIRE(readAll(clean).report.complete);

  std::vector<double> shares;
  std::vector<double> stopAtFirstShares;
  for (const std::uint32_t seed : {1u, 2u, 3u, 5u, 8u, 13u, 21u, 34u, 55u, 89u, 144u, 233u}) {
    std::mt19937_64 random(seed);
    std::uniform_int_distribution<std::uint64_t> position(0, original.size() - 1);
    std::uniform_int_distribution<int> bit(0, 7);
    auto bytes = original;
    std::vector<std::uint64_t> damaged;
    while (damaged.size() < 20) {
      const std::uint64_t at = position(random);
      if (std::find(damaged.begin(), damaged.end(), at) == damaged.end()) {
        damaged.push_back(at);
        flipBit(bytes, at, bit(random));
      }
    }
    const auto path = dir / ("flipped-" + std::to_string(seed) + ".mcap");
    writeFileBytes(path, bytes);
    INFO("seed " << seed);
    const Read read = readAll(path);
    const double share = checkDamagedRead(layout, damaged, read);
    shares.push_back(share);
    // Each flip hits at most one chunk (unless it broke both the definitions and the summary).
    const bool definitionsAndSummaryHit =
        std::any_of(damaged.begin(), damaged.end(),
                    [&](std::uint64_t at) { return at < layout.dataStart; }) &&
        std::any_of(damaged.begin(), damaged.end(),
                    [&](std::uint64_t at) { return at >= layout.dataEnd; });
    if (!definitionsAndSummaryHit) {
      CHECK(read.counters.size() >= layout.messages() - 20 * 25);
    }
    // What stopping at the first damaged chunk (the reader before) would have kept.
    const std::uint64_t first = *std::min_element(damaged.begin(), damaged.end());
    std::uint64_t before = 0;
    for (const ChunkLayout& chunk : layout.chunks) {
      before += chunk.indexEnd <= first ? chunk.messages : 0;
    }
    stopAtFirstShares.push_back(static_cast<double>(before) /
                                static_cast<double>(layout.messages()));
    std::printf(
        "20 bit flips, seed %3u: %5.1f %% of %llu messages recovered (%llu chunks lost, "
        "%llu damaged regions), stopping at the first damage would keep %5.1f %%\n",
        seed, 100.0 * share, static_cast<unsigned long long>(layout.messages()),
        static_cast<unsigned long long>(read.report.chunksLost),
        static_cast<unsigned long long>(read.report.damagedRegions),
        100.0 * stopAtFirstShares.back());
  }
  std::sort(shares.begin(), shares.end());
  std::sort(stopAtFirstShares.begin(), stopAtFirstShares.end());
  const auto median = [](const std::vector<double>& values) {
    return (values[values.size() / 2] + values[(values.size() - 1) / 2]) / 2.0;
  };
  std::printf(
      "20 bit flips in 120 chunks, %zu seeds: recovered median %.1f %% (range %.1f-%.1f "
      "%%); stopping at the first damage: median %.1f %%\n",
      shares.size(), 100.0 * median(shares), 100.0 * shares.front(), 100.0 * shares.back(),
      100.0 * median(stopAtFirstShares));
}

TEST_CASE("one flipped bit in a chunk's length field is repaired from the other two", "[record]") {
  TempDir dir("pipescan-record");
  const auto path = dir / "length.mcap";
  const RecordingLayout layout = writeCountedRecording(path, 8, 10, 200, true);
  const auto original = readFileBytes(path);
  const ChunkLayout& third = layout.chunks[2];

  struct Case {
    const char* name;
    std::uint64_t field;
    int bit;
  };
  // Bit 62 makes the record length exabytes, bit 20 a plausible megabyte in a 40 kB file.
  for (const Case& hit : {Case{"record length, bit 62", kLengthField, 62},
                          Case{"record length, bit 20", kLengthField, 20},
                          Case{"record length, bit 3", kLengthField, 3},
                          Case{"uncompressed size, bit 40", kUncompressedField, 40},
                          Case{"records length, bit 9", kRecordsLengthField, 9},
                          Case{"stored CRC32, bit 17", kCrcField, 17}}) {
    INFO(hit.name);
    auto bytes = original;
    flipBit(bytes, third.begin + hit.field + static_cast<std::uint64_t>(hit.bit / 8), hit.bit % 8);
    writeFileBytes(path, bytes);
    const Read read = readAll(path);
    INFO(read.report.problem);
    CHECK(read.counters.size() == layout.messages());
    CHECK(read.fieldsMatch);
    CHECK(read.report.recordsRepaired == 1);
    CHECK(read.report.damagedRegions == 0);
    CHECK_FALSE(read.report.lostData());
    CHECK_FALSE(read.report.complete);  // damaged, though nothing was lost
    CHECK_THAT(read.report.problem, Catch::Contains("repaired 1 damaged record header") &&
                                        Catch::Contains("byte " + std::to_string(third.begin)));
  }
}

TEST_CASE("a chunk whose length fields all disagree is skipped by a scan, not the rest of the file",
          "[record]") {
  TempDir dir("pipescan-record");
  for (const bool closed : {true, false}) {
    INFO((closed ? "closed file" : "file not closed (no summary)"));
    const auto path = dir / (closed ? "closed.mcap" : "open.mcap");
    const RecordingLayout layout = writeCountedRecording(path, 8, 10, 200, closed);
    auto bytes = readFileBytes(path);
    const ChunkLayout& third = layout.chunks[2];
    // The record length now claims nearly the whole rest of the file, the other two disagree.
    setLe64(bytes, third.begin + kLengthField, bytes.size() - third.begin - 20);
    flipBit(bytes, third.begin + kUncompressedField + 1, 2);
    flipBit(bytes, third.begin + kRecordsLengthField + 1, 5);
    writeFileBytes(path, bytes);

    const Read read = readAll(path);
    INFO(read.report.problem);
    CHECK(read.fieldsMatch);
    CHECK(read.counters.size() == layout.messages() - third.messages);
    CHECK_FALSE(yieldedAny(read, third));
    for (const ChunkLayout& chunk : layout.chunks) {
      if (chunk.begin != third.begin) {
        CHECK(yieldedAll(read, chunk));
      }
    }
    CHECK(read.report.damagedRegions == 1);
    CHECK(read.report.chunksLost == 1);
    CHECK(read.report.bytesSkipped == third.indexEnd - third.begin);
    CHECK(read.report.messagesLost == third.messages);
    // Without a summary the count comes from the chunk's MessageIndex records alone.
    CHECK(read.report.messagesLostExact == closed);
    CHECK(read.report.lostData());
    CHECK(read.report.cutShort == !closed);
    CHECK_THAT(read.report.problem, Catch::Contains("1 damaged region") &&
                                        Catch::Contains("bytes " + std::to_string(third.begin) +
                                                        "-" + std::to_string(third.indexEnd)) &&
                                        Catch::Contains("length fields that disagree"));
  }
}

TEST_CASE("a chunk with a corrupt record is skipped whole and counted from its records and index",
          "[record]") {
  TempDir dir("pipescan-record");
  for (const bool closed : {true, false}) {
    INFO((closed ? "closed file" : "file not closed (no summary)"));
    const auto path = dir / (closed ? "closed.mcap" : "open.mcap");
    const RecordingLayout layout = writeCountedRecording(path, 6, 12, 100, closed);
    auto bytes = readFileBytes(path);
    const ChunkLayout& second = layout.chunks[1];
    flipBit(bytes, second.begin + kChunkHeadBytes + 40, 4);  // one bit inside a payload
    writeFileBytes(path, bytes);

    const Read read = readAll(path);
    INFO(read.report.problem);
    CHECK(read.fieldsMatch);
    CHECK(read.counters.size() == layout.messages() - second.messages);
    CHECK_FALSE(yieldedAny(read, second));
    CHECK(read.report.chunksRecovered == layout.chunks.size() - 1);
    CHECK(read.report.chunksLost == 1);
    CHECK(read.report.messagesLost == second.messages);
    CHECK(read.report.messagesLostExact);  // records and index agree, or the summary says so
    CHECK(read.report.damagedRegions == 1);
    CHECK(read.report.bytesSkipped == second.end - second.begin);
    CHECK_FALSE(read.report.complete);
    CHECK_THAT(read.report.problem, Catch::Contains("open.mcap") || Catch::Contains("closed.mcap"));
    CHECK_THAT(read.report.problem,
               Catch::Contains("the chunk record at byte " + std::to_string(second.begin) +
                               " is corrupt (CRC32 stored") &&
                   Catch::Contains("lost 1 chunk with 12 messages") &&
                   Catch::Contains(std::to_string(read.counters.size()) + " messages recovered"));
  }
}

TEST_CASE("a flipped opcode: a chunk is recognised by its fields, other records are skipped",
          "[record]") {
  TempDir dir("pipescan-record");
  const auto path = dir / "opcode.mcap";
  const RecordingLayout layout = writeCountedRecording(path, 6, 10, 100, true);
  const auto original = readFileBytes(path);
  const ChunkLayout& fourth = layout.chunks[3];

  // Every single-bit flip of the chunk's opcode 0x06 (0x07 MessageIndex, 0x04 Channel, 0x02
  // Footer, 0x0E SummaryOffset, and opcodes outside the spec's).
  for (int bit = 0; bit < 8; ++bit) {
    INFO("chunk opcode bit " << bit);
    auto bytes = original;
    flipBit(bytes, fourth.begin, bit);
    writeFileBytes(path, bytes);
    const Read read = readAll(path);
    INFO(read.report.problem);
    CHECK(read.counters.size() == layout.messages());
    CHECK(read.fieldsMatch);
    CHECK(read.report.recordsRepaired == 1);
    CHECK_FALSE(read.report.lostData());
    CHECK_THAT(read.report.problem, Catch::Contains("its opcode"));
  }
  // The first MessageIndex after the chunk: 0x07 becomes 0x05 (a Message outside any chunk, which
  // must not be yielded), 0x06 (a chunk whose fields make no sense), 0x0F (DataEnd) and others.
  for (int bit = 0; bit < 8; ++bit) {
    INFO("MessageIndex opcode bit " << bit);
    auto bytes = original;
    flipBit(bytes, fourth.end, bit);
    writeFileBytes(path, bytes);
    const Read read = readAll(path);
    INFO(read.report.problem);
    CHECK(read.counters.size() == layout.messages());
    CHECK(read.fieldsMatch);
    CHECK(read.report.damagedRegions == 1);
    CHECK(read.report.bytesSkipped == fourth.indexEnd - fourth.end);
    CHECK(read.report.chunksLost == 0);
    CHECK(read.report.messagesLost == 0);
    CHECK_FALSE(read.report.lostData());
    CHECK_FALSE(read.report.complete);
  }
}

TEST_CASE("garbage between records is skipped exactly and loses nothing", "[record]") {
  TempDir dir("pipescan-record");
  for (const bool closed : {true, false}) {
    INFO((closed ? "closed file" : "file not closed"));
    const auto path = dir / (closed ? "closed.mcap" : "open.mcap");
    const RecordingLayout layout = writeCountedRecording(path, 6, 10, 100, closed);
    const auto original = readFileBytes(path);
    std::mt19937 random(7);
    std::vector<std::uint8_t> garbage(1000);
    for (auto& byte : garbage) {
      byte = static_cast<std::uint8_t>(random());
    }
    // Inserted after the third chunk's indexes, before the fourth chunk.
    const std::uint64_t at = layout.chunks[2].indexEnd;
    std::vector<std::uint8_t> bytes(original.begin(), original.begin() + static_cast<long>(at));
    bytes.insert(bytes.end(), garbage.begin(), garbage.end());
    bytes.insert(bytes.end(), original.begin() + static_cast<long>(at), original.end());
    writeFileBytes(path, bytes);

    const Read read = readAll(path);
    INFO(read.report.problem);
    CHECK(read.counters.size() == layout.messages());
    CHECK(read.fieldsMatch);
    CHECK(read.report.damagedRegions == 1);
    CHECK(read.report.bytesSkipped == garbage.size());
    CHECK(read.report.chunksLost == 0);
    CHECK(read.report.messagesLost == 0);
    CHECK(read.report.messagesLostExact);
    CHECK_FALSE(read.report.lostData());
    CHECK_FALSE(read.report.complete);
    CHECK(read.report.cutShort == !closed);
    CHECK_THAT(read.report.problem,
               Catch::Contains("bytes " + std::to_string(at) + "-" + std::to_string(at + 1000)));
  }
}

TEST_CASE("damage at the end of a file that was not closed is reported as cut short", "[record]") {
  TempDir dir("pipescan-record");
  const auto path = dir / "torn.mcap";
  const RecordingLayout layout = writeCountedRecording(path, 5, 10, 100, false);
  SECTION("the last chunk's CRC fails (a torn last write)") {
    auto bytes = readFileBytes(path);
    flipBit(bytes, layout.chunks.back().begin + kChunkHeadBytes + 100, 0);
    writeFileBytes(path, bytes);
  }
  SECTION("the file ends with zeros (blocks allocated, data not written, at a power loss)") {
    auto bytes = readFileBytes(path);
    std::fill(bytes.begin() + static_cast<long>(layout.chunks.back().begin + 200), bytes.end(), 0);
    writeFileBytes(path, bytes);
  }
  const Read read = readAll(path);
  INFO(read.report.problem);
  CHECK(read.counters.size() == layout.messages() - layout.chunks.back().messages);
  CHECK(read.report.cutShort);
  CHECK(read.report.damagedRegions == 0);
  CHECK_FALSE(read.report.lostData());
  CHECK(read.report.unusableTailBytes == layout.fileBytes - layout.chunks.back().begin);
  CHECK_THAT(read.report.problem,
             Catch::Contains("from byte " + std::to_string(layout.chunks.back().begin)) &&
                 Catch::Contains("40 messages before it are intact"));
}

TEST_CASE("a damaged Channel record is stood in for by the summary's", "[record]") {
  TempDir dir("pipescan-record");
  const auto path = dir / "channel.mcap";
  const RecordingLayout layout = writeCountedRecording(path, 4, 10, 100, true);
  auto bytes = readFileBytes(path);
  // The second Channel record ("/scan/frames") is the last record before the first chunk; break
  // its topic's length so that it does not parse.
  const std::uint64_t channelAt = layout.dataStart - (9 + 2 + 2 + 4 + 12 + 4 + 8 + 4);
  REQUIRE(bytes[channelAt] == 0x04);
  flipBit(bytes, channelAt + 9 + 4 + 2, 6);
  writeFileBytes(path, bytes);
  const Read read = readAll(path);
  INFO(read.report.problem);
  CHECK(read.counters.size() == layout.messages());
  CHECK(read.fieldsMatch);
  CHECK(read.report.damagedRegions == 1);
  CHECK_FALSE(read.report.lostData());
}
