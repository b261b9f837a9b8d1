#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pipescan/record/crc32.h"

namespace pipescan::record {

/// How a McapWriter groups messages into chunks and how hard it pushes them to the disk.
struct McapWriterOptions {
  /// A chunk is closed (written) once its records reach this many bytes. Must be > 0.
  std::uint64_t chunkBytes = 256 * 1024;
  /// ... or once its messages span this much log time (ns), whichever comes first. 0: no limit.
  std::uint64_t chunkMaxAgeNs = 200'000'000;
  /// fdatasync() after every chunk, so a power loss (not only a crash of the process) loses at
  /// most the open chunk. Without it a closed chunk survives a crash of the process (it is in the
  /// kernel after one write()) but may be lost with the power.
  bool syncEveryChunk = true;
  /// Header record fields (spec "Header"): profile and writing library.
  std::string profile = "pipescan";
  std::string library = "pipescan record";
};

/// Writes one MCAP file (https://mcap.dev/spec): magic and Header, then Schema and Channel records
/// as they are added, then messages grouped in uncompressed Chunk records, each chunk followed by
/// one MessageIndex record per channel in it. A chunk is closed when it reaches
/// `chunkBytes`, `chunkMaxAgeNs` of log time, on flush() and on close(); a closed chunk and its
/// indexes go to the file in one write() (and an fdatasync when `syncEveryChunk`), so a crash
/// loses at most the open chunk. close() writes DataEnd (with the data section's CRC32), the
/// summary section (Schema, Channel, Statistics and ChunkIndex groups), SummaryOffset records, the
/// Footer (with the summary CRC32) and the closing magic, so indexed readers need not scan.
///
/// Errors never throw: a failing call returns false (or 0 for ids) and error() says what failed
/// in words; after a write error the writer stays failed and every later call returns false.
/// No heap allocation per message once the chunk buffer and the per-channel indexes have grown
/// to their working size. Bound to one thread (thread-compatible).
class McapWriter {
 public:
  /// Records the options; opens nothing (cannot fail).
  explicit McapWriter(McapWriterOptions options = {});
  /// Closes the file as close() does (errors are lost: call close() to see them).
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Creates `path` (which must not exist: O_EXCL, so a file is never overwritten) and writes
  /// the magic and the Header. Closes a file that is still open first. False with error() on
  /// failure, e.g. "cannot create /data/x.mcap: Permission denied".
  [[nodiscard]] bool open(const std::filesystem::path& path);

  /// Adds a Schema record (spec "Schema"): `encoding` e.g. "protobuf", `data` e.g. a serialized
  /// FileDescriptorSet. Returns its id (1, 2, ...), or 0 when no file is open or on error.
  /// Written to the data section at once; ids are per file.
  std::uint16_t addSchema(std::string_view name, std::string_view encoding,
                          std::span<const std::uint8_t> data);

  /// Adds a Channel record on `schemaId` (0: no schema; else an id from addSchema) for `topic`
  /// with `messageEncoding` (e.g. "protobuf"). Returns its id (1, 2, ...), or 0 on error.
  std::uint16_t addChannel(std::uint16_t schemaId, std::string_view topic,
                           std::string_view messageEncoding);

  /// Appends one Message record to the open chunk, closing the chunk afterwards when it is full
  /// or old enough. Times are ns since the Unix epoch (MCAP Timestamp); `sequence` is the
  /// publisher's counter (0 if none). False when no file is open, the channel is unknown or a
  /// write failed.
  [[nodiscard]] bool write(std::uint16_t channelId, std::uint32_t sequence, std::uint64_t logTimeNs,
                           std::uint64_t publishTimeNs, std::span<const std::uint8_t> payload);

  /// Closes the open chunk (if it holds anything) and writes it through. False on write error.
  [[nodiscard]] bool flush();

  /// Flushes, writes DataEnd, the summary, the Footer and the magic, and closes the file.
  /// A no-op returning true when no file is open; false (and the file closed) on write error.
  [[nodiscard]] bool close();

  bool isOpen() const { return fd_ >= 0; }
  /// The file being written, or the last one written (empty before the first open()).
  const std::filesystem::path& path() const { return path_; }
  /// Bytes in the file so far (the open chunk not counted).
  std::uint64_t fileBytes() const { return fileBytes_; }
  /// Bytes held in the open chunk, not yet in the file.
  std::uint64_t pendingBytes() const;
  /// Messages accepted into this file (including the open chunk's).
  std::uint64_t messageCount() const { return messageCount_; }
  /// Chunks written to this file.
  std::uint64_t chunkCount() const { return chunkIndexes_.size(); }
  /// Log time (ns) of the file's first message; 0 before the first message.
  std::uint64_t firstLogTimeNs() const { return messageStartNs_; }
  /// An upper bound of the bytes close() will still add (open chunk, DataEnd, summary, footer):
  /// what a disk-space guard must keep free.
  std::uint64_t closingBytesBound() const;
  /// What went wrong last, in words (empty when nothing did).
  const std::string& error() const { return error_; }
  const McapWriterOptions& options() const { return options_; }

 private:
  struct Schema {
    std::string name;
    std::string encoding;
    std::vector<std::uint8_t> data;
  };
  struct Channel {
    std::uint16_t schemaId = 0;
    std::string topic;
    std::string messageEncoding;
    std::uint64_t messageCount = 0;
    /// (log time, offset in the chunk's records) of this channel's messages in the open chunk.
    std::vector<std::pair<std::uint64_t, std::uint64_t>> chunkEntries;
  };
  struct ChunkIndex {
    std::uint64_t startNs = 0;
    std::uint64_t endNs = 0;
    std::uint64_t offset = 0;
    std::uint64_t length = 0;
    std::uint64_t recordsBytes = 0;
    std::uint64_t messageIndexLength = 0;
    std::vector<std::pair<std::uint16_t, std::uint64_t>> messageIndexOffsets;
  };

  bool writeChunk();
  bool writeAll(std::span<const std::uint8_t> bytes);
  bool fail(std::string message);
  void appendSchemaRecord(std::vector<std::uint8_t>& out, std::uint16_t id) const;
  void appendChannelRecord(std::vector<std::uint8_t>& out, std::uint16_t id) const;
  void resetFileState();

  McapWriterOptions options_;
  std::filesystem::path path_;
  int fd_ = -1;
  bool failed_ = false;
  std::string error_;

  std::uint64_t fileBytes_ = 0;
  Crc32 fileCrc_;  // of every byte written; its value before DataEnd is the data section CRC
  std::vector<Schema> schemas_;    // id = index + 1
  std::vector<Channel> channels_;  // id = index + 1
  std::vector<ChunkIndex> chunkIndexes_;
  std::uint64_t messageCount_ = 0;
  std::uint64_t messageStartNs_ = 0;
  std::uint64_t messageEndNs_ = 0;

  // The open chunk: its record prefix and fixed fields are reserved at the front and filled in
  // when it is closed, its MessageIndex records are appended behind, and the whole buffer goes to
  // the file in one write(). The buffer keeps its capacity from chunk to chunk.
  std::vector<std::uint8_t> chunk_;
  std::uint64_t chunkMessages_ = 0;
  std::uint64_t chunkStartNs_ = 0;
  std::uint64_t chunkEndNs_ = 0;
  std::vector<std::uint16_t> chunkChannels_;  // channels with messages in the open chunk
};

}  // namespace pipescan::record
