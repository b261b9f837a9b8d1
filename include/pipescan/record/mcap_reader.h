#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pipescan/record/crc32.h"

namespace pipescan::record {

/// One message as McapReader yields it. The views stay valid until the next call of next().
struct McapMessage {
  std::string_view topic;
  std::string_view schemaName;       ///< empty when the channel has no schema
  std::string_view messageEncoding;  ///< e.g. "protobuf"
  std::uint16_t channelId = 0;
  std::uint32_t sequence = 0;
  std::uint64_t logTimeNs = 0;
  std::uint64_t publishTimeNs = 0;
  std::span<const std::uint8_t> payload;
};

/// What McapReader found once it has read as far as it could.
struct McapReadReport {
  /// True when the file ended with DataEnd, a Footer and the closing magic and every chunk's CRC
  /// matched. False for a file cut short (power loss, still being written) or corrupt.
  bool complete = false;
  std::uint64_t fileBytes = 0;
  /// Bytes from the start of the first unusable record to the end of the file (0 if complete).
  std::uint64_t unusableTailBytes = 0;
  std::uint64_t chunksRecovered = 0;
  std::uint64_t messagesRecovered = 0;
  /// Empty when complete, else the first problem in words, e.g. "scan.mcap: truncated at byte
  /// 123456 inside a chunk record; 4812 messages before it are intact".
  std::string problem;
};

/// Reads an MCAP file sequentially from its start, without needing its summary, so it works on
/// a file cut short by a power loss: every chunk's CRC is verified before any of its messages is
/// yielded, messages come in file order, and reading stops at the first truncated or corrupt
/// record (the report says where and what). Schema and Channel records are taken from the data
/// section (inside or outside chunks); compressed chunks are reported as a problem (pipescan
/// never writes them). Reads one record at a time with a reused buffer (memory ~ one chunk).
/// Bound to one thread (thread-compatible).
class McapReader {
 public:
  /// Opens `path` and checks the magic and the Header. Throws InputError naming the file when it
  /// cannot be opened or is not an MCAP file. A file shorter than the magic and header whose bytes
  /// are a beginning of them is accepted and reported as truncated (nothing to read).
  explicit McapReader(const std::filesystem::path& path);
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  /// Fills `message` with the next message and returns true; returns false at the end of what
  /// can be read (then report() is final). Never throws for damaged content.
  bool next(McapMessage& message);

  /// The state so far; final once next() returned false.
  const McapReadReport& report() const { return report_; }
  /// The Header's profile ("pipescan" for our files).
  const std::string& profile() const { return profile_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  struct Channel {
    std::uint16_t schemaId = 0;
    std::string topic;
    std::string messageEncoding;
  };

  enum class Fetch { Ok, End, Truncated };
  Fetch readRecord(std::uint8_t& opcode);
  bool parseDefinition(std::uint8_t opcode, std::span<const std::uint8_t> content);
  bool nextInChunk(McapMessage& message);
  bool fillMessage(std::span<const std::uint8_t> content, McapMessage& message);
  bool startChunk();
  bool readSummaryAndFooter();
  void stop(std::uint64_t at, const std::string& what);
  std::string recordName(std::uint8_t opcode) const;

  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::string profile_;
  McapReadReport report_;
  bool done_ = false;
  Crc32 dataCrc_;  // of every byte read so far, for the DataEnd check

  std::uint64_t offset_ = 0;        // file offset of the next top-level record
  std::uint64_t recordOffset_ = 0;  // file offset of the record in record_
  std::vector<std::uint8_t> record_;
  std::vector<std::string> schemaNames_;  // by id; "" when unknown
  std::vector<Channel> channels_;         // by id
  std::vector<bool> channelKnown_;

  // The chunk being yielded: its records (within record_) and the position in them.
  std::span<const std::uint8_t> chunkRecords_;
  std::size_t chunkPosition_ = 0;
  bool inChunk_ = false;
};

}  // namespace pipescan::record
