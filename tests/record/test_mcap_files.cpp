// McapWriter and McapReader against the MCAP spec (https://mcap.dev/spec) and each other:
// layout of the bytes, chunk closing rules, CRCs, and reading files cut short or damaged.

#include <algorithm>
#include <cstring>

#include <catch2/catch.hpp>

#include "pipescan/common/input_error.h"
#include "pipescan/record/crc32.h"
#include "pipescan/record/mcap_reader.h"
#include "pipescan/record/mcap_writer.h"
#include "record/record_test_data.h"
#include "support/temp_dir.h"

using pipescan::InputError;
using pipescan::record::Crc32;
using pipescan::record::McapMessage;
using pipescan::record::McapReader;
using pipescan::record::McapReadReport;
using pipescan::record::McapWriter;
using pipescan::record::McapWriterOptions;
using pipescan::testing::countedPayload;
using pipescan::testing::fakeSchemaData;
using pipescan::testing::payloadCounter;
using pipescan::testing::readFileBytes;
using pipescan::testing::TempDir;
using pipescan::testing::writeFileBytes;

namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
constexpr std::size_t kChunkHeadBytes = 9 + 40;  // record prefix + fixed fields, no compression

struct ReadMessage {
  std::string topic;
  std::string schemaName;
  std::uint32_t sequence = 0;
  std::uint64_t logTimeNs = 0;
  std::uint64_t publishTimeNs = 0;
  std::int64_t counter = -1;  // -1: payload damaged
};

struct ReadBack {
  std::vector<ReadMessage> messages;
  McapReadReport report;
};

ReadBack readAll(const std::filesystem::path& path) {
  ReadBack result;
  McapReader reader(path);
  McapMessage message;
  while (reader.next(message)) {
    result.messages.push_back({std::string(message.topic), std::string(message.schemaName),
                               message.sequence, message.logTimeNs, message.publishTimeNs,
                               payloadCounter(message.payload)});
  }
  result.report = reader.report();
  return result;
}

std::uint64_t le64(const std::vector<std::uint8_t>& bytes, std::size_t at) {
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < 8; ++i) {
    value |= std::uint64_t{bytes.at(at + i)} << (8 * i);
  }
  return value;
}

std::uint32_t le32(const std::vector<std::uint8_t>& bytes, std::size_t at) {
  return static_cast<std::uint32_t>(le64(bytes, at) & 0xFFFFFFFFu);
}

McapWriterOptions testOptions(std::uint64_t chunkBytes = 1024 * 1024) {
  McapWriterOptions options;
  options.chunkBytes = chunkBytes;
  options.chunkMaxAgeNs = 0;
  options.syncEveryChunk = false;
  return options;
}

// Where each chunk written by writeChunkedFile starts and ends, and what it holds.
struct ChunkLayout {
  std::uint64_t begin = 0;
  std::uint64_t end = 0;  // one past the chunk record (its MessageIndex records follow)
  std::size_t messagesBefore = 0;
  std::size_t messages = 0;
};

// A file of `chunks` chunks of `perChunk` messages alternating between two topics, chunked by
// explicit flushes; returns the layout derived from the writer's byte counts.
std::vector<ChunkLayout> writeChunkedFile(const std::filesystem::path& path, int chunks,
                                          int perChunk, std::size_t payloadBytes) {
  McapWriter writer(testOptions());
  REQUIRE(writer.open(path));
  const std::uint16_t schema =
      writer.addSchema("pipescan.RingScan", "protobuf", fakeSchemaData("ring"));
  const std::uint16_t ring = writer.addChannel(schema, "/scan/ring", "protobuf");
  const std::uint16_t frames = writer.addChannel(schema, "/scan/frames", "protobuf");
  REQUIRE((schema == 1 && ring == 1 && frames == 2));
  std::vector<ChunkLayout> layout;
  std::uint64_t counter = 0;
  for (int chunk = 0; chunk < chunks; ++chunk) {
    ChunkLayout entry;
    entry.begin = writer.fileBytes();
    entry.messagesBefore = counter;
    std::uint64_t recordsBytes = 0;
    std::uint64_t onRing = 0;
    for (int i = 0; i < perChunk; ++i, ++counter) {
      const bool isRing = i % 2 == 0;
      onRing += isRing ? 1 : 0;
      REQUIRE(writer.write(isRing ? ring : frames, static_cast<std::uint32_t>(counter),
                           1'000'000'000 + counter * 1000, 2'000'000'000 + counter,
                           countedPayload(counter, payloadBytes)));
      recordsBytes += 9 + 22 + payloadBytes;
    }
    REQUIRE(writer.pendingBytes() == kChunkHeadBytes + recordsBytes);
    REQUIRE(writer.flush());
    entry.end = entry.begin + kChunkHeadBytes + recordsBytes;
    entry.messages = static_cast<std::size_t>(perChunk);
    // One MessageIndex record per channel: prefix, channel id, array length, 16 bytes a message.
    const std::uint64_t onFrames = static_cast<std::uint64_t>(perChunk) - onRing;
    const std::uint64_t indexBytes =
        (onRing > 0 ? 15 + 16 * onRing : 0) + (onFrames > 0 ? 15 + 16 * onFrames : 0);
    REQUIRE(writer.fileBytes() == entry.end + indexBytes);
    layout.push_back(entry);
  }
  REQUIRE(writer.close());
  return layout;
}

}  // namespace

TEST_CASE("CRC32 matches the zlib/IEEE check values", "[record]") {
  const std::string text = "123456789";
  const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(text.data()),
                                            text.size());
  CHECK(Crc32::of(bytes) == 0xCBF43926u);
  CHECK(Crc32::of({}) == 0u);
  // Fed in pieces of every split (exercises the 8-byte path and the tail), the same value.
  std::vector<std::uint8_t> longer(1000);
  for (std::size_t i = 0; i < longer.size(); ++i) {
    longer[i] = static_cast<std::uint8_t>(i * 37 + 11);
  }
  std::uint32_t bitwise = 0xFFFFFFFFu;
  for (const std::uint8_t byte : longer) {
    bitwise ^= byte;
    for (int bit = 0; bit < 8; ++bit) {
      bitwise = (bitwise & 1u) != 0 ? (bitwise >> 1) ^ 0xEDB88320u : bitwise >> 1;
    }
  }
  for (std::size_t split : {0u, 1u, 7u, 8u, 9u, 500u, 999u}) {
    Crc32 crc;
    crc.update(std::span<const std::uint8_t>(longer).first(split));
    crc.update(std::span<const std::uint8_t>(longer).subspan(split));
    CHECK(crc.value() == ~bitwise);
  }
}

TEST_CASE("a complete file has magic, header, DataEnd CRC, summary, footer CRC and magic",
          "[record]") {
  TempDir dir("pipescan-record");
  const auto path = dir / "complete.mcap";
  const auto layout = writeChunkedFile(path, 3, 4, 40);
  const auto bytes = readFileBytes(path);

  REQUIRE(bytes.size() > 16);
  CHECK(std::equal(kMagic, kMagic + 8, bytes.begin()));
  CHECK(std::equal(kMagic, kMagic + 8, bytes.end() - 8));
  // Header: opcode 1, then profile "pipescan".
  CHECK(bytes[8] == 0x01);
  CHECK(le32(bytes, 17) == 8);
  CHECK(std::string(bytes.begin() + 21, bytes.begin() + 29) == "pipescan");
  // Footer: the last record before the magic, 20 bytes of content.
  const std::size_t footer = bytes.size() - 8 - 29;
  REQUIRE(bytes[footer] == 0x02);
  REQUIRE(le64(bytes, footer + 1) == 20);
  const std::uint64_t summaryStart = le64(bytes, footer + 9);
  const std::uint64_t summaryOffsetStart = le64(bytes, footer + 17);
  const std::uint32_t summaryCrc = le32(bytes, footer + 25);
  REQUIRE(summaryStart > layout.back().end);
  REQUIRE(summaryOffsetStart > summaryStart);
  CHECK(bytes[summaryStart] == 0x03);        // the Schema group comes first
  CHECK(bytes[summaryOffsetStart] == 0x0E);  // then Summary Offset records
  CHECK(Crc32::of(std::span<const std::uint8_t>(bytes).subspan(
            summaryStart, footer + 25 - summaryStart)) == summaryCrc);
  // DataEnd (13 bytes) right before the summary, with the CRC of everything before it.
  const std::size_t dataEnd = summaryStart - 13;
  REQUIRE(bytes[dataEnd] == 0x0F);
  CHECK(le32(bytes, dataEnd + 9) == Crc32::of(std::span<const std::uint8_t>(bytes).first(dataEnd)));
  // Each chunk: opcode 6, no compression, its CRC over its records.
  for (const ChunkLayout& chunk : layout) {
    REQUIRE(bytes[chunk.begin] == 0x06);
    CHECK(le64(bytes, chunk.begin + 1) == chunk.end - chunk.begin - 9);
    CHECK(le32(bytes, chunk.begin + 37) == 0);  // compression ""
    const std::uint64_t recordsBytes = le64(bytes, chunk.begin + 41);
    CHECK(recordsBytes == chunk.end - chunk.begin - kChunkHeadBytes);
    CHECK(le32(bytes, chunk.begin + 33) == Crc32::of(std::span<const std::uint8_t>(bytes).subspan(
                                               chunk.begin + kChunkHeadBytes, recordsBytes)));
    CHECK(bytes[chunk.end] == 0x07);  // a MessageIndex follows
  }

  const ReadBack back = readAll(path);
  CHECK(back.report.complete);
  CHECK(back.report.problem.empty());
  CHECK(back.report.unusableTailBytes == 0);
  CHECK(back.report.chunksRecovered == 3);
  REQUIRE(back.messages.size() == 12);
  for (std::size_t i = 0; i < back.messages.size(); ++i) {
    const ReadMessage& message = back.messages[i];
    CHECK(message.counter == static_cast<std::int64_t>(i));
    CHECK(message.sequence == i);
    CHECK(message.topic == (i % 2 == 0 ? "/scan/ring" : "/scan/frames"));
    CHECK(message.schemaName == "pipescan.RingScan");
    CHECK(message.logTimeNs == 1'000'000'000 + i * 1000);
    CHECK(message.publishTimeNs == 2'000'000'000 + i);
  }
}

TEST_CASE("a chunk closes at chunkBytes, at chunkMaxAgeNs of log time and on flush", "[record]") {
  TempDir dir("pipescan-record");
  SECTION("size") {
    McapWriter writer(testOptions(1000));
    REQUIRE(writer.open(dir / "size.mcap"));
    const std::uint16_t channel = writer.addChannel(0, "/a", "protobuf");
    // 100-byte payloads make 131-byte Message records: the 8th brings the records to 1048.
    for (int i = 0; i < 7; ++i) {
      REQUIRE(writer.write(channel, 0, static_cast<std::uint64_t>(i), 0, countedPayload(i, 100)));
    }
    CHECK(writer.chunkCount() == 0);
    const std::uint64_t before = writer.fileBytes();
    REQUIRE(writer.write(channel, 0, 7, 0, countedPayload(7, 100)));
    CHECK(writer.chunkCount() == 1);
    CHECK(writer.pendingBytes() == 0);
    CHECK(writer.fileBytes() > before + 8 * 131);
  }
  SECTION("age") {
    McapWriterOptions options = testOptions();
    options.chunkMaxAgeNs = 200'000'000;
    McapWriter writer(options);
    REQUIRE(writer.open(dir / "age.mcap"));
    const std::uint16_t channel = writer.addChannel(0, "/a", "protobuf");
    for (std::uint64_t t : {1'000'000'000ull, 1'100'000'000ull, 1'199'999'999ull}) {
      REQUIRE(writer.write(channel, 0, t, t, countedPayload(t, 20)));
    }
    CHECK(writer.chunkCount() == 0);
    REQUIRE(writer.write(channel, 0, 1'200'000'000, 0, countedPayload(1, 20)));
    CHECK(writer.chunkCount() == 1);
  }
  SECTION("flush") {
    McapWriter writer(testOptions());
    REQUIRE(writer.open(dir / "flush.mcap"));
    const std::uint16_t channel = writer.addChannel(0, "/a", "protobuf");
    REQUIRE(writer.flush());  // nothing open: no empty chunk
    CHECK(writer.chunkCount() == 0);
    REQUIRE(writer.write(channel, 0, 5, 5, countedPayload(1, 20)));
    REQUIRE(writer.flush());
    CHECK(writer.chunkCount() == 1);
    CHECK(writer.pendingBytes() == 0);
    // Everything flushed is already in the file, before close.
    CHECK(std::filesystem::file_size(dir / "flush.mcap") == writer.fileBytes());
  }
}

TEST_CASE("the writer refuses what would make a bad file and says why", "[record]") {
  TempDir dir("pipescan-record");
  McapWriter writer(testOptions());
  CHECK_FALSE(writer.write(1, 0, 0, 0, countedPayload(0, 20)));  // nothing open
  REQUIRE(writer.open(dir / "a.mcap"));
  CHECK(writer.addChannel(3, "/a", "protobuf") == 0);  // unknown schema
  CHECK_THAT(writer.error(), Catch::Contains("schema id 3"));
  CHECK_FALSE(writer.write(9, 0, 0, 0, countedPayload(0, 20)));
  CHECK_THAT(writer.error(), Catch::Contains("channel id 9"));
  REQUIRE(writer.close());

  McapWriter again(testOptions());
  CHECK_FALSE(again.open(dir / "a.mcap"));  // never overwrites a recording
  CHECK_THAT(again.error(), Catch::Contains("a.mcap") && Catch::Contains("File exists"));
  CHECK_FALSE(again.open(dir / "missing-dir" / "b.mcap"));
  CHECK_THAT(again.error(), Catch::Contains("missing-dir"));
}

TEST_CASE("the reader rejects files that are not MCAP, naming them", "[record]") {
  TempDir dir("pipescan-record");
  const std::string text = "index,t_ns\n0,0\n";
  writeFileBytes(dir / "frames.csv",
                 std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  CHECK_THROWS_WITH(McapReader(dir / "frames.csv"),
                    Catch::Contains("frames.csv") && Catch::Contains("not an MCAP file"));
  CHECK_THROWS_AS(McapReader(dir / "nothing.mcap"), InputError);
  CHECK_THROWS_WITH(McapReader(dir / "nothing.mcap"), Catch::Contains("nothing.mcap"));
  // Magic right, but no Header first.
  std::vector<std::uint8_t> noHeader(kMagic, kMagic + 8);
  noHeader.insert(noHeader.end(), {0x05, 0, 0, 0, 0, 0, 0, 0, 0});
  writeFileBytes(dir / "no-header.mcap", noHeader);
  CHECK_THROWS_WITH(McapReader(dir / "no-header.mcap"),
                    Catch::Contains("no-header.mcap") && Catch::Contains("Header"));
}

TEST_CASE("a file cut at any byte reads back exactly the chunks before the cut", "[record]") {
  TempDir dir("pipescan-record");
  const auto full = dir / "full.mcap";
  const auto layout = writeChunkedFile(full, 5, 3, 24);
  const auto bytes = readFileBytes(full);
  const auto cutPath = dir / "cut.mcap";
  writeFileBytes(cutPath, bytes);

  // Every cut from the last byte down to an empty file (cutting a copy shorter and shorter).
  for (std::uint64_t cut = bytes.size() - 1;; --cut) {
    std::filesystem::resize_file(cutPath, cut);
    std::size_t expected = 0;
    std::uint64_t chunks = 0;
    for (const ChunkLayout& chunk : layout) {
      if (chunk.end <= cut) {
        expected = chunk.messagesBefore + chunk.messages;
        ++chunks;
      }
    }
    INFO("cut at byte " << cut << " of " << bytes.size());
    const ReadBack back = readAll(cutPath);
    CHECK_FALSE(back.report.complete);
    CHECK_FALSE(back.report.problem.empty());
    CHECK(back.report.fileBytes == cut);
    CHECK(back.report.unusableTailBytes <= cut);
    CHECK(back.report.chunksRecovered == chunks);
    REQUIRE(back.messages.size() == expected);
    CHECK(back.report.messagesRecovered == expected);
    for (std::size_t i = 0; i < back.messages.size(); ++i) {
      REQUIRE(back.messages[i].counter == static_cast<std::int64_t>(i));
    }
    if (cut == 0) {
      break;
    }
  }

  // The wording for a cut inside the third chunk.
  const ChunkLayout& third = layout[2];
  const std::uint64_t cut = third.begin + 30;
  writeFileBytes(cutPath, std::span(bytes).first(cut));
  const ReadBack back = readAll(cutPath);
  CHECK(back.report.unusableTailBytes == cut - third.begin);
  CHECK(back.report.problem ==
        cutPath.string() + ": truncated at byte " + std::to_string(cut) +
            " inside a chunk record that starts at byte " + std::to_string(third.begin) + "; " +
            std::to_string(third.messagesBefore) + " messages before it are intact");
}

TEST_CASE("a corrupted chunk is skipped, the chunks before and after it intact", "[record]") {
  TempDir dir("pipescan-record");
  const auto path = dir / "damaged.mcap";
  const auto layout = writeChunkedFile(path, 4, 5, 32);
  auto bytes = readFileBytes(path);
  const ChunkLayout& second = layout[1];
  bytes[second.begin + kChunkHeadBytes + 40] ^= 0x10;  // one bit inside a payload
  writeFileBytes(path, bytes);

  const ReadBack back = readAll(path);
  CHECK_FALSE(back.report.complete);
  CHECK_FALSE(back.report.cutShort);
  CHECK(back.report.chunksRecovered == 3);
  REQUIRE(back.messages.size() == 15);
  for (std::size_t i = 0; i < back.messages.size(); ++i) {
    CHECK(back.messages[i].counter == static_cast<std::int64_t>(i < 5 ? i : i + 5));
  }
  CHECK(back.report.unusableTailBytes == 0);
  CHECK(back.report.damagedRegions == 1);
  CHECK(back.report.bytesSkipped == second.end - second.begin);
  CHECK(back.report.chunksLost == 1);
  CHECK(back.report.messagesLost == 5);
  CHECK(back.report.messagesLostExact);
  CHECK_THAT(back.report.problem, Catch::Contains("damaged.mcap") && Catch::Contains("CRC32") &&
                                      Catch::Contains("byte " + std::to_string(second.begin)) &&
                                      Catch::Contains("15 messages recovered"));
}

TEST_CASE("a file closed after flushes but before close() reads back fully, as truncated",
          "[record]") {
  TempDir dir("pipescan-record");
  const auto path = dir / "open.mcap";
  {
    McapWriter writer(testOptions(512));
    REQUIRE(writer.open(path));
    const std::uint16_t channel = writer.addChannel(0, "/a", "");
    for (std::uint64_t i = 0; i < 50; ++i) {
      REQUIRE(writer.write(channel, 0, i, i, countedPayload(i, 60)));
    }
    REQUIRE(writer.flush());
    // Read while the writer still holds the file open (what the station does with a live file).
    const ReadBack live = readAll(path);
    CHECK_FALSE(live.report.complete);
    CHECK(live.report.unusableTailBytes == 0);
    CHECK(live.messages.size() == 50);
    CHECK(live.messages.front().schemaName.empty());
    CHECK_THAT(live.report.problem, Catch::Contains("without DataEnd and Footer"));
  }
  CHECK(readAll(path).report.complete);  // the destructor closed it properly
}
