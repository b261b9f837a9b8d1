#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pipescan/record/crc32.h"

namespace pipescan::record {

/// One message as McapReader yields it. The views stay valid until the next call of next(),
/// seek() or resume().
struct McapMessage {
  std::string_view topic;
  std::string_view schemaName;       ///< empty when the channel has no schema
  std::string_view messageEncoding;  ///< e.g. "protobuf"
  std::uint16_t channelId = 0;
  std::uint32_t sequence = 0;
  std::uint64_t logTimeNs = 0;
  std::uint64_t publishTimeNs = 0;
  std::span<const std::uint8_t> payload;
  /// File offset (bytes) of the top-level record that held the message: its Chunk record, or
  /// the Message record itself when it is outside any chunk. McapReader::seek() takes it.
  std::uint64_t recordOffset = 0;
  /// The message's 0-based ordinal among the Message records of its chunk (0 outside chunks).
  /// It counts every Message record of the chunk, also one that is not yielded because its
  /// channel is unknown, so it is the same for every reader of the file.
  std::uint32_t indexInRecord = 0;
};

/// What McapReader found in the file: what it read, what it lost and why. Counts cover each
/// record once, however often seek() brings the reader back over it.
struct McapReadReport {
  /// True when the file ended with DataEnd, a Footer and the closing magic, nothing was lost and
  /// no byte was found damaged. False for a file cut short (power loss, still being written),
  /// damaged (even when a damaged record header could be repaired) or not read to its end yet.
  bool complete = false;
  /// Reading ended at the end of a file that was not closed: a record that runs past the end,
  /// no DataEnd/Footer after the last complete record, or damaged bytes with no intact chunk
  /// after them (a torn last write). resume() continues from there when the file grows.
  bool cutShort = false;
  std::uint64_t fileBytes = 0;
  /// When cutShort: bytes from the start of the first unusable record to the end of the file.
  /// 0 otherwise.
  std::uint64_t unusableTailBytes = 0;
  std::uint64_t chunksRecovered = 0;
  std::uint64_t messagesRecovered = 0;

  /// Damaged stretches of the data section that were skipped: each runs from a record that
  /// failed its checks (CRC mismatch, impossible length, an opcode that has no place there) to
  /// the next intact record, and was followed by an intact chunk, DataEnd or Footer (damage at
  /// the very end of a file that was not closed counts as cut short instead).
  std::uint64_t damagedRegions = 0;
  /// Bytes in the damaged regions.
  std::uint64_t bytesSkipped = 0;
  /// Chunks that were in the damaged regions, and messages lost: in those chunks, and in intact
  /// chunks on channels that no readable Channel record defines. From the summary's Statistics
  /// when the summary is intact (then exact), else from the damaged chunks' headers, their
  /// records and their MessageIndex records.
  std::uint64_t chunksLost = 0;
  std::uint64_t messagesLost = 0;
  /// False when some lost chunk's message count could not be established (no intact summary,
  /// and its records and its indexes did not agree or were unreadable): then messagesLost counts
  /// the messages known to be lost, a lower bound.
  bool messagesLostExact = true;
  /// Record headers that were damaged and repaired from their redundant fields (a chunk's
  /// opcode, one of its three length fields, its stored CRC32, the Header's opcode or length):
  /// the records' content verified, nothing was lost.
  std::uint64_t recordsRepaired = 0;

  /// Empty when complete (and before reading ended), else what happened in words, naming the
  /// file and the byte offsets, e.g. "scan.mcap: truncated at byte 123456 inside a chunk record
  /// that starts at byte 120000; 4812 messages before it are intact", or "scan.mcap: 1 damaged
  /// region, 5033 bytes skipped (bytes 90112-95145: the chunk record at byte 90112 is corrupt
  /// (CRC32 stored 0x1A2B3C4D, computed 0x5E6F7A8B)); lost 1 chunk with 25 messages; 4787
  /// messages recovered".
  std::string problem;

  /// Reading stopped at an I/O error, or because the file shrank: what follows was not read.
  bool readFailed = false;

  /// True when messages or chunks were lost, or reading failed (not for a file merely cut short
  /// at its end, nor for a repaired header).
  bool lostData() const { return chunksLost > 0 || messagesLost > 0 || readFailed; }
};

/// Reads an MCAP file (https://mcap.dev/spec) sequentially from its start, without needing its
/// summary, so it works on a file cut short by a power loss or still being written. Messages
/// come in file order; every chunk's CRC is verified and its records checked before any of its
/// messages is yielded, so a message is never taken from a chunk that failed.
///
/// Recovery: a damaged record is skipped and reading goes on. A chunk whose opcode, one of its
/// three redundant length fields (record length, uncompressed size, records length) or its
/// stored CRC (a one-bit difference) is damaged is repaired and read when its records verify. A
/// chunk whose CRC fails is skipped by its length when its length fields agree. Otherwise the
/// reader resynchronises: it scans forward byte by byte for the next chunk whose header is
/// consistent and whose CRC verifies (or the DataEnd, or the Footer with the closing magic), and
/// goes on there; lengths are bounded by the file size and read only once consistent, so a
/// damaged length neither allocates much nor skips intact chunks. MessageIndex records met after
/// or inside a damaged chunk count its messages. Only the end of the file ends reading early:
/// a record that runs past it, or damage with no intact chunk after it, is reported as cut short.
/// The report says what was lost; with an intact summary (Footer and summary CRC verified when
/// the file is opened) its Statistics make the counts exact, and its Schema and Channel records
/// stand in for damaged ones in the data section. Limit: MCAP gives top-level Schema and Channel
/// records no CRC of their own, so one damaged such that it still parses (a letter of a topic)
/// goes unnoticed when the summary is damaged too (the DataEnd CRC then only tells that
/// something outside the chunks was).
///
/// Scope: Schema and Channel records are taken from the data section (inside or outside chunks)
/// and from an intact summary; compressed chunks are skipped and counted as lost (pipescan never
/// writes them); opcodes the spec does not define (also private ones, 0x80 and above) count as
/// damage, and so do Message records outside chunks in a file of profile "pipescan" or once a
/// chunk was read (they have no CRC; chunked writers write none). Reads one record at a time into a
/// reused buffer (memory ~ one chunk). Never throws once constructed: damaged content and I/O
/// errors end up in report().
///
/// Threads: thread-compatible (one thread at a time; no shared state, so readers of one file in
/// different threads are independent). The file may grow while it is read (follow mode, see
/// resume()): another thread or process may append to it, as McapWriter does, but must not
/// change bytes already written; a record seen half-written reads as the cut end until it is
/// complete.
class McapReader {
 public:
  /// Opens `path`, checks the magic and the Header and, when the file ends with an intact
  /// Footer and summary, reads the summary's Schema, Channel and Statistics records. Throws
  /// InputError naming the file when it cannot be opened or is not an MCAP file. A file shorter
  /// than the magic and header whose bytes are a beginning of them is accepted and reported as
  /// cut short (nothing to read yet).
  explicit McapReader(const std::filesystem::path& path);
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  /// Fills `message` with the next message and returns true; returns false at the end of what
  /// can be read (then report() is final until seek() or resume()).
  bool next(McapMessage& message);

  /// Continues reading at `recordOffset`, the McapMessage::recordOffset of a message this reader
  /// (or another reader of the same file) yielded: next() then yields that record's messages
  /// from its first (indexInRecord 0), then goes on in file order. Channels and schemas already
  /// learned stay known; seeking beyond what this reader has read first walks the records in
  /// between to learn their Schema and Channel records (chunks are skipped by their length, not
  /// read, and are not counted in the report). Also works after next() returned false. Returns
  /// false, and leaves the reader where it was, when `recordOffset` is at or past the end of the
  /// readable data or no intact Chunk or Message record starts there (only a chunk whose CRC
  /// verifies but whose records do not parse, a writer's bug, also drops the rest of the chunk
  /// being yielded). Reading a record again does not count it again in the report.
  bool seek(std::uint64_t recordOffset);

  /// Follow mode, for a file still being written (tail -f): when reading ended because the file
  /// was cut short (report().cutShort), checks the file's size again and, when it grew, clears
  /// the end so that next() continues with the first incomplete record. Returns true when it
  /// did (call next() again), false when the file did not grow or reading ended otherwise (a
  /// closed file, an I/O error). A follower loops: next() until false, then resume() (waiting
  /// between calls that return false) until report().cutShort is false.
  bool resume();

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
  // A chunk's header as read, with the records' length its redundant fields agree on.
  struct ChunkHeader {
    std::uint64_t recordsBytes = 0;  // for a compressed chunk: its record length minus 40
    std::uint32_t storedCrc = 0;
    bool repaired = false;    // the opcode, a length or the compression field disagreed
    bool compressed = false;  // consistent, but compressed (not read: skipped as lost)
    bool truncated = false;   // it runs past the end of the file
    std::string repair;       // what was repaired, in words
  };
  enum class ChunkCheck { Ok, Lost, LostUncounted };
  // A damaged stretch being skipped; counted once an intact record after it confirms it.
  struct Region {
    std::uint64_t begin = 0;
    std::uint64_t end = 0;
    std::uint64_t chunks = 0;
    std::uint64_t walkedMessages = 0;   // Message records counted in its damaged chunks
    bool walked = true;                 // every damaged chunk's records could be counted
    std::uint64_t indexedMessages = 0;  // entries of MessageIndex records after or in it
    bool truncated = false;             // its first record runs past the end of the file
    bool counted = true;                // first read (not again after a seek back)
    std::string why;
  };
  enum class End { None, Closed, CutShort, Failed };

  // File access (positional, so seek() and the scans need no file position).
  bool readAt(std::uint64_t offset, std::span<std::uint8_t> out);
  bool crcOfRange(std::uint64_t offset, std::uint64_t bytes, Crc32& crc);
  bool readContent(std::uint64_t offset, std::uint64_t length, std::uint64_t limit);
  std::uint64_t fileBytes() const { return report_.fileBytes; }

  void readMagicAndHeader();
  void readHeader();
  bool loadTail();
  bool step(McapMessage& message);
  bool readChunk(std::uint64_t at, bool chunkOpcode, const std::string& otherwise);
  bool chunkHeaderAt(std::uint64_t at, ChunkHeader& header, std::string& why);
  ChunkCheck checkChunkAt(std::uint64_t at, const ChunkHeader& header, bool learn, std::string& why,
                          std::uint64_t& messages, std::uint64_t& unknown, bool& crcRepaired);
  bool walkChunkRecords(std::span<const std::uint8_t> records, bool learn, std::uint64_t& messages,
                        std::uint64_t& unknown);
  void damagedAt(std::uint64_t at, const std::string& why, bool truncated, std::uint64_t chunks);
  std::uint64_t scan(std::uint64_t from, Region& region);
  bool strongRecordAt(std::uint64_t at, const std::uint8_t* head, std::size_t headBytes);
  bool weakRecordAt(std::uint64_t at, const std::uint8_t* head, std::size_t headBytes,
                    Region& region, std::uint64_t& end);
  bool closingAt(std::uint64_t footer);
  bool parseDefinition(std::uint8_t opcode, std::span<const std::uint8_t> content, bool apply);
  std::int64_t messageIndexEntries(std::span<const std::uint8_t> content, bool strict) const;
  bool fillMessage(std::span<const std::uint8_t> content, McapMessage& message) const;
  bool channelKnown(std::uint16_t id) const;
  bool unchunkedMessagesAllowed() const;
  bool nextInChunk(McapMessage& message);
  void learnDefinitions(std::uint64_t from, std::uint64_t to);
  void addRegion(Region region);
  void confirmRegions();
  void dataEnd(std::uint64_t at, std::uint32_t storedCrc, std::uint32_t computedCrc);
  void walkSummary(std::uint64_t from, std::uint64_t dataEndAt);
  void footerAt(std::uint64_t at, bool summaryNoted);
  void endClosed();
  void endCutShort(std::uint64_t at, std::string what);
  void endFailed(const std::string& what);
  void note(std::string what);
  void repaired(std::uint64_t at, const std::string& what);
  void updateProblem();
  std::string recordName(std::uint8_t opcode) const;

  std::filesystem::path path_;
  int fd_ = -1;
  std::string profile_;
  McapReadReport report_;
  End end_ = End::None;
  bool headerRead_ = false;
  bool closedOnce_ = false;  // DataEnd/Footer reached once: the end's checks are done
  bool chunkSeen_ = false;   // a chunked file: a Message record outside chunks is damage
  std::string ioError_;      // the first read that failed, in words

  std::uint64_t offset_ = 0;      // file offset of the next top-level record
  std::uint64_t dataStart_ = 0;   // the first record after the Header
  std::uint64_t highWater_ = 0;   // the report counts records that start at or after this
  std::uint64_t tailOffset_ = 0;  // when cut short: where resume() continues
  bool seekedForward_ = false;    // some records were skipped by seek(): no exact totals
  Crc32 dataCrc_;                 // of every byte read in order, for the DataEnd check
  bool dataCrcValid_ = true;      // false once anything was skipped or read out of order

  // The summary, when the file ends with an intact Footer and summary (CRC verified).
  bool tailTrusted_ = false;
  bool tailHasDataEnd_ = false;
  std::uint64_t tailDataEnd_ = 0;  // offset of the DataEnd record
  std::uint64_t tailFooter_ = 0;   // offset of the Footer record
  bool tailHasStatistics_ = false;
  std::uint64_t tailMessages_ = 0;
  std::uint64_t tailChunks_ = 0;

  std::vector<std::uint8_t> record_;      // the record being read (a chunk: its records)
  std::vector<std::uint8_t> block_;       // scan and CRC blocks
  std::vector<std::string> schemaNames_;  // by id
  std::vector<bool> schemaKnown_;
  std::vector<Channel> channels_;  // by id
  std::vector<bool> channelKnown_;

  // The chunk being yielded: its records (within record_) and the position in them.
  std::span<const std::uint8_t> chunkRecords_;
  std::size_t chunkPosition_ = 0;
  std::uint64_t chunkOffset_ = 0;  // also of a top-level Message record seek() went to
  std::uint32_t chunkOrdinal_ = 0;
  bool inChunk_ = false;
  bool pendingMessage_ = false;  // record_ holds a top-level Message record to yield

  std::vector<Region> pending_;  // damaged regions not yet confirmed by an intact record
  std::uint64_t unknownChannelMessages_ = 0;
  std::uint64_t regionMessagesLost_ = 0;
  std::uint64_t regionChunksLost_ = 0;
  bool regionCountsExact_ = true;
  std::vector<std::string> regionNotes_;  // the first few regions, in words
  std::string firstRepair_;
  std::vector<std::string> notes_;  // other damage (summary, footer, data CRC, I/O)
  std::string tailNote_;            // why reading was cut short
};

}  // namespace pipescan::record
