// End to end: `pipescan process RECORDING.mcap` on a damaged recording writes OUT from every
// intact ring, says what was lost and exits 4; on one merely cut short at its end it exits 0.

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <catch2/catch.hpp>

#include "daemon/child_process.h"
#include "pipescan/record/mcap_writer.h"
#include "pipescan/wire/ring_codec.h"
#include "pipescan/wire/schema.h"
#include "record/record_test_data.h"
#include "support/temp_dir.h"

using namespace std::chrono_literals;
using pipescan::testing::builtProgram;
using pipescan::testing::ChildProcess;
using pipescan::testing::readFileBytes;
using pipescan::testing::TempDir;
using pipescan::testing::writeFileBytes;

namespace {

constexpr int kRingsPerChunk = 10;
constexpr int kChunks = 6;

// A round pipe of 300 mm seen at `distanceMm`: every ray valid.
pipescan::profile::RingScan roundRing(int index) {
  pipescan::profile::RingScan ring;
  ring.frameIndex = index;
  ring.timestampNs = 1'000'000'000LL + index * 33'000'000LL;
  ring.distanceMm = 5.0 * index;
  ring.valid = true;
  ring.centerMm = {0.0, 0.0, 400.0};
  ring.diameterMm = ring.minDiameterMm = ring.maxDiameterMm = 300.0;
  ring.coveragePct = 100.0;
  ring.points.resize(360);
  for (int i = 0; i < 360; ++i) {
    const double clockDeg = i;
    const double angle = clockDeg * std::numbers::pi / 180.0;
    auto& point = ring.points[static_cast<std::size_t>(i)];
    point.positionMm = {static_cast<float>(150.0 * std::sin(angle)),
                        static_cast<float>(-150.0 * std::cos(angle)), 400.0f};
    point.clockDeg = static_cast<float>(clockDeg);
    point.radiusMm = 150.0f;
    point.sigmaMm = 0.1f;
    point.quality = 1.0f;
    point.valid = true;
  }
  return ring;
}

// A recording as pipescand writes it (ring channel, protobuf schema), one chunk per 10 rings;
// returns where each chunk record begins and ends.
std::vector<std::pair<std::uint64_t, std::uint64_t>> writeRings(const std::filesystem::path& path) {
  pipescan::record::McapWriterOptions options;
  options.chunkBytes = 16ull << 20;  // chunks close on flush() only
  options.chunkMaxAgeNs = 0;
  options.syncEveryChunk = false;
  pipescan::record::McapWriter writer(options);
  REQUIRE(writer.open(path));
  const std::string schema = pipescan::wire::schemaFileDescriptorSet();
  const std::uint16_t schemaId = writer.addSchema(
      "pipescan.wire.RingScan", "protobuf",
      std::span(reinterpret_cast<const std::uint8_t*>(schema.data()), schema.size()));
  const std::uint16_t channel = writer.addChannel(schemaId, "ring", "protobuf");
  pipescan::wire::RingEncoder encoder;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> chunks;
  int index = 0;
  for (int chunk = 0; chunk < kChunks; ++chunk) {
    const std::uint64_t begin = writer.fileBytes();
    for (int i = 0; i < kRingsPerChunk; ++i, ++index) {
      pipescan::wire::RingMeta meta;
      meta.sequence = static_cast<std::uint64_t>(index);
      meta.sessionId = 77;
      const std::string& payload = encoder.encode(roundRing(index), meta);
      const auto t = static_cast<std::uint64_t>(1'765'000'000'000'000'000LL + index * 33'000'000LL);
      REQUIRE(writer.write(
          channel, static_cast<std::uint32_t>(index), t, t,
          std::span(reinterpret_cast<const std::uint8_t*>(payload.data()), payload.size())));
    }
    const std::uint64_t end = begin + writer.pendingBytes();
    REQUIRE(writer.flush());
    chunks.emplace_back(begin, end);
  }
  REQUIRE(writer.close());
  return chunks;
}

std::size_t lineCount(const std::filesystem::path& path) {
  std::ifstream file(path);
  std::size_t lines = 0;
  for (std::string line; std::getline(file, line);) {
    ++lines;
  }
  return lines;
}

}  // namespace

TEST_CASE("pipescan process on a damaged recording writes OUT from what is intact and exits 4",
          "[record]") {
  TempDir dir("pipescan-process-damaged");
  const auto recording = dir / "damaged.mcap";
  const auto chunks = writeRings(recording);
  auto bytes = readFileBytes(recording);
  const auto [begin, end] = chunks[2];
  bytes[(begin + end) / 2] ^= 0x20;  // inside the third chunk's rings
  writeFileBytes(recording, bytes);

  ChildProcess process(builtProgram("src/app/pipescan"),
                       {"process", recording.string(), "--out", (dir / "OUT").string()}, {},
                       dir / "process.log");
  const auto exit = process.wait(60s);
  INFO(process.log());
  CHECK(exit == 4);
  CHECK(process.log().find("lost 1 chunk with 10 messages") != std::string::npos);
  CHECK(process.log().find("byte " + std::to_string(begin)) != std::string::npos);
  // The profile has every ring but the lost chunk's, and a header.
  CHECK(lineCount(dir / "OUT" / "profiles.csv") == 1 + (kChunks - 1) * kRingsPerChunk);
  CHECK(std::filesystem::exists(dir / "OUT" / "summary.json"));
}

TEST_CASE("pipescan process on a recording cut short at its end exits 0 and says so", "[record]") {
  TempDir dir("pipescan-process-cut");
  const auto recording = dir / "cut.mcap";
  const auto chunks = writeRings(recording);
  const auto bytes = readFileBytes(recording);
  const auto [begin, end] = chunks[3];
  writeFileBytes(recording, std::span(bytes).first((begin + end) / 2));  // a power loss

  ChildProcess process(builtProgram("src/app/pipescan"),
                       {"process", recording.string(), "--out", (dir / "OUT").string()}, {},
                       dir / "process.log");
  const auto exit = process.wait(60s);
  INFO(process.log());
  CHECK(exit == 0);
  CHECK(process.log().find("cut short") != std::string::npos);
  CHECK(lineCount(dir / "OUT" / "profiles.csv") == 1 + 3 * kRingsPerChunk);
}
