#include "record/record_test_data.h"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "pipescan/record/crc32.h"
#include "pipescan/record/mcap_writer.h"

namespace pipescan::testing {

namespace {
std::uint8_t fillerByte(std::uint64_t counter, std::size_t index) {
  return static_cast<std::uint8_t>((counter * 131u + index * 7u) & 0xFFu);
}
}  // namespace

std::vector<std::uint8_t> countedPayload(std::uint64_t counter, std::size_t sizeBytes) {
  std::vector<std::uint8_t> payload(std::max<std::size_t>(sizeBytes, 12));
  for (std::size_t i = 0; i < 8; ++i) {
    payload[i] = static_cast<std::uint8_t>(counter >> (8 * i));
  }
  for (std::size_t i = 8; i + 4 < payload.size(); ++i) {
    payload[i] = fillerByte(counter, i);
  }
  const std::uint32_t crc =
      record::Crc32::of(std::span<const std::uint8_t>(payload).first(payload.size() - 4));
  for (std::size_t i = 0; i < 4; ++i) {
    payload[payload.size() - 4 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  }
  return payload;
}

std::int64_t payloadCounter(std::span<const std::uint8_t> payload) {
  if (payload.size() < 12) {
    return -1;
  }
  std::uint32_t stored = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    stored |= std::uint32_t{payload[payload.size() - 4 + i]} << (8 * i);
  }
  if (record::Crc32::of(payload.first(payload.size() - 4)) != stored) {
    return -1;
  }
  std::uint64_t counter = 0;
  for (std::size_t i = 0; i < 8; ++i) {
    counter |= std::uint64_t{payload[i]} << (8 * i);
  }
  for (std::size_t i = 8; i + 4 < payload.size(); ++i) {
    if (payload[i] != fillerByte(counter, i)) {
      return -1;
    }
  }
  return static_cast<std::int64_t>(counter);
}

std::vector<std::uint8_t> readFileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error("cannot read " + path.string());
  }
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeFileBytes(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    throw std::runtime_error("cannot write " + path.string());
  }
}

std::vector<std::uint8_t> fakeSchemaData(const std::string& name) {
  std::vector<std::uint8_t> data(name.begin(), name.end());
  data.insert(data.end(), {0x00, 0x01, 0x02, 0xFF});
  return data;
}

std::uint64_t RecordingLayout::messages() const {
  std::uint64_t total = 0;
  for (const ChunkLayout& chunk : chunks) {
    total += chunk.messages;
  }
  return total;
}

const ChunkLayout* RecordingLayout::chunkAt(std::uint64_t offset) const {
  for (const ChunkLayout& chunk : chunks) {
    if (offset >= chunk.begin && offset < chunk.end) {
      return &chunk;
    }
  }
  return nullptr;
}

const char* countedTopic(std::uint64_t counter) {
  return counter % 2 == 0 ? "/scan/ring" : "/scan/frames";
}

RecordingLayout writeCountedRecording(const std::filesystem::path& path, int chunks, int perChunk,
                                      std::size_t payloadSpread, bool close) {
  constexpr std::uint64_t kChunkHeadBytes = 9 + 40;  // record prefix + fixed fields
  record::McapWriterOptions options;
  options.chunkBytes = 4ull << 20;  // more than any test writes: chunks close on flush() only
  options.chunkMaxAgeNs = 0;
  options.syncEveryChunk = false;
  RecordingLayout layout;
  const auto writing = std::filesystem::path(path.string() + ".writing");
  {
    record::McapWriter writer(options);
    const auto check = [&](bool ok, const char* what) {
      if (!ok) {
        throw std::runtime_error(std::string("writeCountedRecording: ") + what + ": " +
                                 writer.error());
      }
    };
    check(writer.open(writing), "open");
    const std::uint16_t schema =
        writer.addSchema("pipescan.RingScan", "protobuf", fakeSchemaData("ring"));
    const std::uint16_t ring = writer.addChannel(schema, countedTopic(0), "protobuf");
    const std::uint16_t frames = writer.addChannel(schema, countedTopic(1), "protobuf");
    check(schema == 1 && ring == 1 && frames == 2, "ids");
    layout.dataStart = writer.fileBytes();
    std::uint64_t counter = 0;
    for (int chunk = 0; chunk < chunks; ++chunk) {
      ChunkLayout entry;
      entry.begin = writer.fileBytes();
      entry.firstCounter = counter;
      for (int i = 0; i < perChunk; ++i, ++counter) {
        const std::size_t bytes = 40 + (counter * 37) % (payloadSpread + 1);
        check(writer.write(counter % 2 == 0 ? ring : frames, static_cast<std::uint32_t>(counter),
                           1'000'000'000 + counter * 1000, 2'000'000'000 + counter,
                           countedPayload(counter, bytes)),
              "write");
      }
      entry.end = entry.begin + writer.pendingBytes();
      check(writer.pendingBytes() > kChunkHeadBytes, "chunk size");
      check(writer.flush(), "flush");
      entry.indexEnd = writer.fileBytes();
      entry.messages = static_cast<std::uint64_t>(perChunk);
      layout.chunks.push_back(entry);
    }
    layout.dataEnd = writer.fileBytes();
    if (close) {
      check(writer.close(), "close");
    } else {
      // A copy of what is in the file now: the writer's destructor would close the original.
      const auto bytes = readFileBytes(writing);
      writeFileBytes(path, bytes);
    }
  }
  if (close) {
    std::filesystem::rename(writing, path);
  } else {
    std::filesystem::remove(writing);
  }
  layout.fileBytes = std::filesystem::file_size(path);
  return layout;
}

}  // namespace pipescan::testing
