#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace pipescan::testing {

/// A test payload that proves itself intact: an 8-byte counter, filler bytes derived from the
/// counter, and a CRC32 of both at the end. `sizeBytes` >= 12.
std::vector<std::uint8_t> countedPayload(std::uint64_t counter, std::size_t sizeBytes);

/// The counter of a payload made by countedPayload, or -1 when the payload is damaged (wrong
/// CRC, wrong filler or too short).
std::int64_t payloadCounter(std::span<const std::uint8_t> payload);

/// The whole file as bytes.
std::vector<std::uint8_t> readFileBytes(const std::filesystem::path& path);
/// Writes `bytes` as the whole file.
void writeFileBytes(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);

/// Stand-in schema bytes (a real daemon passes a serialized FileDescriptorSet).
std::vector<std::uint8_t> fakeSchemaData(const std::string& name);

/// Where one chunk of a file written by writeCountedRecording lies and what it holds.
struct ChunkLayout {
  std::uint64_t begin = 0;     ///< offset of the Chunk record
  std::uint64_t end = 0;       ///< one past the Chunk record
  std::uint64_t indexEnd = 0;  ///< one past its MessageIndex records (the next chunk's begin)
  std::uint64_t firstCounter = 0;
  std::uint64_t messages = 0;
};

/// The layout of a file written by writeCountedRecording, from the writer's byte counts.
struct RecordingLayout {
  std::uint64_t dataStart =
      0;                      ///< the first chunk's offset (magic, Header, Schema, Channels before)
  std::uint64_t dataEnd = 0;  ///< offset of the DataEnd record; the file's size when not closed
  std::uint64_t fileBytes = 0;
  std::vector<ChunkLayout> chunks;
  std::uint64_t messages() const;
  /// The chunk holding file offset `offset`, or nullptr (outside every Chunk record).
  const ChunkLayout* chunkAt(std::uint64_t offset) const;
};

/// Writes `chunks` chunks (explicit flushes) of `perChunk` counted messages: message n has
/// sequence n, log time 1e9 + 1000 n, publish time 2e9 + n, payload countedPayload(n, size) with
/// size 40 + (n * 37) % (payloadSpread + 1), on channel "/scan/ring" (even n) or "/scan/frames"
/// (odd n), both on schema "pipescan.RingScan". `close`: closed properly (DataEnd, summary,
/// Footer); else the file ends after the last chunk's indexes, as after a crash. Throws
/// std::runtime_error when the writer fails or its byte counts do not match the layout.
RecordingLayout writeCountedRecording(const std::filesystem::path& path, int chunks, int perChunk,
                                      std::size_t payloadSpread, bool close);

/// The topic writeCountedRecording gives message `counter`.
const char* countedTopic(std::uint64_t counter);

}  // namespace pipescan::testing
