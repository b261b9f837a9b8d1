// McapReader's positions: every message says which top-level record held it, seek() goes back
// (or forward) to such a record and reads on from there, and resume() follows a file that is
// still being written.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <random>
#include <thread>

#include <catch2/catch.hpp>

#include "pipescan/record/crc32.h"
#include "pipescan/record/mcap_reader.h"
#include "pipescan/record/mcap_writer.h"
#include "record/record_test_data.h"
#include "support/temp_dir.h"

using pipescan::record::Crc32;
using pipescan::record::McapMessage;
using pipescan::record::McapReader;
using pipescan::record::McapWriter;
using pipescan::record::McapWriterOptions;
using pipescan::testing::ChunkLayout;
using pipescan::testing::countedPayload;
using pipescan::testing::countedTopic;
using pipescan::testing::payloadCounter;
using pipescan::testing::readFileBytes;
using pipescan::testing::RecordingLayout;
using pipescan::testing::TempDir;
using pipescan::testing::writeCountedRecording;
using pipescan::testing::writeFileBytes;

namespace {

struct Seen {
  std::int64_t counter = -1;
  std::string topic;
  std::uint64_t recordOffset = 0;
  std::uint32_t indexInRecord = 0;
  bool operator==(const Seen&) const = default;
};

Seen seen(const McapMessage& message) {
  return {payloadCounter(message.payload), std::string(message.topic), message.recordOffset,
          message.indexInRecord};
}

std::vector<Seen> readRest(McapReader& reader) {
  std::vector<Seen> result;
  McapMessage message;
  while (reader.next(message)) {
    result.push_back(seen(message));
  }
  return result;
}

// Appends a record (opcode, uint64 length, content) to `bytes`.
void appendRecord(std::vector<std::uint8_t>& bytes, std::uint8_t opcode,
                  const std::vector<std::uint8_t>& content) {
  bytes.push_back(opcode);
  for (int i = 0; i < 8; ++i) {
    bytes.push_back(static_cast<std::uint8_t>(content.size() >> (8 * i)));
  }
  bytes.insert(bytes.end(), content.begin(), content.end());
}

void appendLe(std::vector<std::uint8_t>& bytes, std::uint64_t value, int count) {
  for (int i = 0; i < count; ++i) {
    bytes.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
  }
}

void appendString(std::vector<std::uint8_t>& bytes, const std::string& text) {
  appendLe(bytes, text.size(), 4);
  bytes.insert(bytes.end(), text.begin(), text.end());
}

}  // namespace

TEST_CASE("messages carry their chunk's offset and ordinal, and seek() reads them again",
          "[record]") {
  TempDir dir("pipescan-record");
  const auto path = dir / "seek.mcap";
  const RecordingLayout layout = writeCountedRecording(path, 10, 7, 150, true);

  McapReader reader(path);
  const std::vector<Seen> all = readRest(reader);
  REQUIRE(all.size() == layout.messages());
  REQUIRE(reader.report().complete);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const ChunkLayout& chunk = layout.chunks[i / 7];
    CHECK(all[i].counter == static_cast<std::int64_t>(i));
    CHECK(all[i].recordOffset == chunk.begin);
    CHECK(all[i].indexInRecord == i % 7);
  }
  const auto report = reader.report();

  // Back to the fourth chunk after the end: the same messages from its first, to the end.
  REQUIRE(reader.seek(layout.chunks[3].begin));
  const std::vector<Seen> again = readRest(reader);
  CHECK(again == std::vector<Seen>(all.begin() + 21, all.end()));
  // Reading records again does not count them again.
  CHECK(reader.report().messagesRecovered == report.messagesRecovered);
  CHECK(reader.report().chunksRecovered == report.chunksRecovered);
  CHECK(reader.report().complete);
  CHECK(reader.report().problem.empty());

  // Refused: not a record start, the file's start, past the end. The reader stays where it was.
  REQUIRE(reader.seek(layout.chunks[1].begin));
  McapMessage message;
  REQUIRE(reader.next(message));
  CHECK(seen(message) == all[7]);
  CHECK_FALSE(reader.seek(layout.chunks[5].begin + 1));
  CHECK_FALSE(reader.seek(layout.chunks[5].end));  // a MessageIndex record, not a chunk
  CHECK_FALSE(reader.seek(0));
  CHECK_FALSE(reader.seek(layout.fileBytes));
  CHECK_FALSE(reader.seek(layout.fileBytes + 1000));
  REQUIRE(reader.next(message));
  CHECK(seen(message) == all[8]);

  // A fresh reader seeks forward at once, to an offset another reader reported.
  McapReader fresh(path);
  REQUIRE(fresh.seek(layout.chunks[8].begin));
  CHECK(readRest(fresh) == std::vector<Seen>(all.begin() + 56, all.end()));
}

TEST_CASE("a fresh reader seeking into a file without summary learns the channels on the way",
          "[record]") {
  TempDir dir("pipescan-record");
  const auto path = dir / "crashed.mcap";
  const RecordingLayout layout = writeCountedRecording(path, 6, 5, 80, false);
  McapReader reader(path);
  REQUIRE(reader.seek(layout.chunks[4].begin));
  const std::vector<Seen> rest = readRest(reader);
  REQUIRE(rest.size() == 10);
  for (std::size_t i = 0; i < rest.size(); ++i) {
    CHECK(rest[i].counter == static_cast<std::int64_t>(20 + i));
    CHECK(rest[i].topic == countedTopic(20 + i));
  }
  CHECK(reader.report().cutShort);
}

TEST_CASE("seek() on a damaged file yields the same intact messages again", "[record]") {
  TempDir dir("pipescan-record");
  const auto path = dir / "damaged.mcap";
  const RecordingLayout layout = writeCountedRecording(path, 8, 6, 100, true);
  auto bytes = readFileBytes(path);
  bytes[layout.chunks[2].begin + 60] ^= 0x01;
  bytes[layout.chunks[5].begin + 1] ^= 0x08;  // a length field: repaired
  writeFileBytes(path, bytes);

  McapReader reader(path);
  const std::vector<Seen> all = readRest(reader);
  const auto report = reader.report();
  REQUIRE(all.size() == layout.messages() - 6);
  CHECK(report.recordsRepaired == 1);
  CHECK(report.damagedRegions == 1);
  for (const std::size_t chunk : {1u, 3u, 5u}) {
    INFO("chunk " << chunk);
    REQUIRE(reader.seek(layout.chunks[chunk].begin));
    const auto first = std::find_if(all.begin(), all.end(), [&](const Seen& s) {
      return s.recordOffset == layout.chunks[chunk].begin;
    });
    CHECK(readRest(reader) == std::vector<Seen>(first, all.end()));
  }
  CHECK_FALSE(reader.seek(layout.chunks[2].begin));  // the damaged chunk itself
  CHECK(reader.report().damagedRegions == report.damagedRegions);
  CHECK(reader.report().recordsRepaired == report.recordsRepaired);
  CHECK(reader.report().messagesLost == report.messagesLost);
  CHECK(reader.report().problem == report.problem);
}

TEST_CASE("messages outside chunks report their own record's offset", "[record]") {
  // An un-chunked file as other writers make them (pipescan's writer always chunks).
  std::vector<std::uint8_t> bytes = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  std::vector<std::uint8_t> content;
  appendString(content, "test");
  appendString(content, "hand-made");
  appendRecord(bytes, 0x01, content);
  content.clear();
  appendLe(content, 3, 2);  // channel 3, no schema, topic "/t", encoding "raw", no metadata
  appendLe(content, 0, 2);
  appendString(content, "/t");
  appendString(content, "raw");
  appendLe(content, 0, 4);
  appendRecord(bytes, 0x04, content);
  std::vector<std::uint64_t> offsets;
  for (std::uint64_t n = 0; n < 4; ++n) {
    offsets.push_back(bytes.size());
    content.clear();
    appendLe(content, 3, 2);
    appendLe(content, n, 4);
    appendLe(content, 100 + n, 8);
    appendLe(content, 200 + n, 8);
    const auto payload = countedPayload(n, 30);
    content.insert(content.end(), payload.begin(), payload.end());
    appendRecord(bytes, 0x05, content);
  }
  content.clear();
  appendLe(content, Crc32::of(bytes), 4);
  appendRecord(bytes, 0x0F, content);
  content.clear();
  appendLe(content, 0, 8 + 8 + 4);  // no summary
  appendRecord(bytes, 0x02, content);
  bytes.insert(bytes.end(), {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'});
  TempDir dir("pipescan-record");
  const auto path = dir / "unchunked.mcap";
  writeFileBytes(path, bytes);

  McapReader reader(path);
  const std::vector<Seen> all = readRest(reader);
  INFO(reader.report().problem);
  REQUIRE(all.size() == 4);
  CHECK(reader.report().complete);
  for (std::size_t i = 0; i < all.size(); ++i) {
    CHECK(all[i].counter == static_cast<std::int64_t>(i));
    CHECK(all[i].topic == "/t");
    CHECK(all[i].recordOffset == offsets[i]);
    CHECK(all[i].indexInRecord == 0);
  }
  REQUIRE(reader.seek(offsets[2]));
  CHECK(readRest(reader) == std::vector<Seen>(all.begin() + 2, all.end()));
}

TEST_CASE("follow mode: a file grown in steps is read as it grows, each message once", "[record]") {
  TempDir dir("pipescan-record");
  const auto whole = dir / "whole.mcap";
  const RecordingLayout layout = writeCountedRecording(whole, 12, 9, 250, true);
  const auto bytes = readFileBytes(whole);

  // Step sizes that cut the magic, the header, chunk headers, records and the summary.
  for (const std::uint32_t seed : {1u, 2u, 3u}) {
    INFO("seed " << seed);
    std::mt19937 random(seed);
    std::uniform_int_distribution<std::size_t> step(1, seed == 1 ? 60 : 3000);
    const auto path = dir / ("growing-" + std::to_string(seed) + ".mcap");
    std::size_t written = std::min<std::size_t>(5, bytes.size());
    writeFileBytes(path, std::span(bytes).first(written));
    McapReader reader(path);
    std::vector<std::int64_t> counters;
    McapMessage message;
    int resumes = 0;
    for (;;) {
      while (reader.next(message)) {
        counters.push_back(payloadCounter(message.payload));
      }
      if (!reader.report().cutShort) {
        break;
      }
      CHECK_FALSE(reader.resume());  // nothing new yet
      REQUIRE(written < bytes.size());
      written = std::min(bytes.size(), written + step(random));
      writeFileBytes(path, std::span(bytes).first(written));
      INFO("grown to " << written << " bytes: " << reader.report().problem);
      REQUIRE(reader.resume());
      ++resumes;
    }
    INFO(reader.report().problem);
    CHECK(resumes > 10);
    CHECK(written == bytes.size());
    CHECK(reader.report().complete);
    CHECK(reader.report().damagedRegions == 0);
    CHECK(reader.report().messagesRecovered == layout.messages());
    REQUIRE(counters.size() == layout.messages());
    for (std::size_t i = 0; i < counters.size(); ++i) {
      REQUIRE(counters[i] == static_cast<std::int64_t>(i));
    }
    CHECK_FALSE(reader.resume());  // closed: nothing to follow
  }
}

TEST_CASE("follow mode keeps up with a writer thread that flushes whole chunks", "[record]") {
  TempDir dir("pipescan-record");
  const auto path = dir / "live.mcap";
  constexpr std::uint64_t kMessages = 3000;
  McapWriterOptions options;
  options.chunkBytes = 8 * 1024;
  options.chunkMaxAgeNs = 0;
  options.syncEveryChunk = false;
  McapWriter writer(options);
  REQUIRE(writer.open(path));
  const std::uint16_t channel = writer.addChannel(0, "/live", "raw");
  REQUIRE(channel == 1);
  std::atomic<bool> writerOk{true};
  // The writer thread: messages with a pause now and then, a flush every 40, then close().
  std::thread writing([&] {
    for (std::uint64_t n = 0; n < kMessages; ++n) {
      writerOk = writerOk && writer.write(channel, static_cast<std::uint32_t>(n), n, n,
                                          countedPayload(n, 20 + (n * 13) % 400));
      if (n % 40 == 39) {
        writerOk = writerOk && writer.flush();
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
    }
    writerOk = writerOk && writer.close();
  });
  // The follower (this thread).
  McapReader reader(path);
  std::vector<std::int64_t> counters;
  McapMessage message;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int waits = 0;
  for (;;) {
    while (reader.next(message)) {
      counters.push_back(payloadCounter(message.payload));
    }
    if (!reader.report().cutShort || std::chrono::steady_clock::now() > deadline) {
      break;
    }
    if (!reader.resume()) {
      ++waits;
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  }
  writing.join();
  INFO(reader.report().problem);
  CHECK(writerOk);
  CHECK(waits > 0);
  CHECK(reader.report().complete);
  REQUIRE(counters.size() == kMessages);
  for (std::size_t i = 0; i < counters.size(); ++i) {
    REQUIRE(counters[i] == static_cast<std::int64_t>(i));
  }
}
