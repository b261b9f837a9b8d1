#include "pipescan/record/mcap_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>

#include "pipescan/common/input_error.h"
#include "pipescan/record/crc32.h"
#include "record/mcap_format.h"

namespace pipescan::record {
namespace {

using mcap::ByteReader;
using mcap::Op;

constexpr std::uint64_t kPrefixBytes = mcap::kRecordPrefixBytes;
constexpr std::uint64_t kChunkHeadBytes = kPrefixBytes + mcap::kChunkFixedBytes;   // 49
constexpr std::uint64_t kDataEndRecordBytes = kPrefixBytes + 4;                    // 13
constexpr std::uint64_t kFooterRecordBytes = kPrefixBytes + mcap::kFooterBytes;    // 29
constexpr std::uint64_t kClosingBytes = kFooterRecordBytes + mcap::kMagic.size();  // 37
// Records read whole to be parsed; a longer one is implausible (pipescan's are far smaller).
constexpr std::uint64_t kMaxDefinitionBytes = 64ull << 20;
constexpr std::uint64_t kMaxIndexBytes = 64ull << 20;
constexpr std::uint64_t kMaxMessageBytes = 1ull << 30;
constexpr std::uint64_t kMaxStatisticsBytes = 1ull << 20;
constexpr std::uint64_t kMaxHeaderStringBytes = 4096;
constexpr std::size_t kBlockBytes = 64 * 1024;
constexpr std::size_t kRegionNotes = 3;

std::uint64_t le64(const std::uint8_t* bytes) {
  std::uint64_t value = 0;
  for (int i = 0; i < 8; ++i) {
    value |= std::uint64_t{bytes[i]} << (8 * i);
  }
  return value;
}

std::uint32_t le32(const std::uint8_t* bytes) {
  std::uint32_t value = 0;
  for (int i = 0; i < 4; ++i) {
    value |= std::uint32_t{bytes[i]} << (8 * i);
  }
  return value;
}

std::string hex32(std::uint32_t value) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08X", value);
  return text;
}

std::string plural(std::uint64_t count, const char* noun) {
  return std::to_string(count) + " " + noun + (count == 1 ? "" : "s");
}

bool isSummaryOpcode(std::uint8_t opcode) {
  switch (static_cast<Op>(opcode)) {
    case Op::Schema:
    case Op::Channel:
    case Op::ChunkIndex:
    case Op::AttachmentIndex:
    case Op::Statistics:
    case Op::MetadataIndex:
    case Op::SummaryOffset:
    case Op::Footer:
      return true;
    default:
      return false;
  }
}

// A string pair map (spec "Map<string, string>") that fills `bytes` exactly.
bool isStringMap(std::span<const std::uint8_t> bytes) {
  ByteReader reader(bytes);
  while (reader.remaining() > 0 && !reader.failed()) {
    reader.string();
    reader.string();
  }
  return !reader.failed();
}

}  // namespace

McapReader::McapReader(const std::filesystem::path& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  struct stat status {};
  if (fd_ < 0 || ::fstat(fd_, &status) != 0 || !S_ISREG(status.st_mode)) {
    const std::string why =
        fd_ >= 0 && !S_ISREG(status.st_mode) ? "it is not a regular file" : std::strerror(errno);
    if (fd_ >= 0) {
      ::close(fd_);
      fd_ = -1;
    }
    throw InputError("cannot open " + path.string() + ": " + why +
                     "; give the path of an .mcap file written by pipescan");
  }
  report_.fileBytes = static_cast<std::uint64_t>(status.st_size);
  try {
    readMagicAndHeader();
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
  if (headerRead_) {
    (void)loadTail();
  }
  if (!ioError_.empty()) {
    endFailed("reading stopped: " + ioError_);
  }
}

void McapReader::readMagicAndHeader() {
  std::array<std::uint8_t, mcap::kMagic.size()> magic{};
  const auto got = static_cast<std::size_t>(std::min<std::uint64_t>(magic.size(), fileBytes()));
  if (!readAt(0, std::span(magic).first(got))) {
    endFailed("reading stopped: " + ioError_);
    return;
  }
  int wrongBits = 0;
  for (std::size_t i = 0; i < got; ++i) {
    wrongBits += std::popcount(static_cast<unsigned>(magic[i] ^ mcap::kMagic[i]));
  }
  // One or two flipped bits in an otherwise intact file are damage, not another format: the
  // Header must then follow (readHeader() throws when it does not).
  if (wrongBits > 2 || (wrongBits > 0 && got < magic.size())) {
    throw InputError(path_.string() +
                     " is not an MCAP file: it does not begin with the MCAP magic bytes "
                     "89 4D 43 41 50 30 0D 0A; give an .mcap file written by pipescan");
  }
  if (got < magic.size()) {
    endCutShort(0, "truncated at byte " + std::to_string(got) + " inside the leading magic");
    return;
  }
  dataCrc_ = Crc32{};
  dataCrc_.update(magic);
  offset_ = magic.size();
  readHeader();
  if (!headerRead_) {
    return;
  }
  if (wrongBits > 0) {
    repaired(0, "the leading magic (" + plural(static_cast<std::uint64_t>(wrongBits), "bit") +
                    " flipped)");
    dataCrcValid_ = false;
  }
  highWater_ = offset_;
  dataStart_ = offset_;
}

McapReader::~McapReader() {
  if (fd_ >= 0) {
    ::close(fd_);
  }
}

bool McapReader::readAt(std::uint64_t offset, std::span<std::uint8_t> out) {
  std::size_t done = 0;
  while (done < out.size()) {
    const ssize_t got =
        ::pread(fd_, out.data() + done, out.size() - done, static_cast<off_t>(offset + done));
    if (got < 0 && errno == EINTR) {
      continue;
    }
    if (got <= 0) {
      if (ioError_.empty() && offset + out.size() <= fileBytes()) {
        ioError_ = got < 0 ? std::string("cannot read it: ") + std::strerror(errno)
                           : "it shrank to fewer than " + std::to_string(offset + out.size()) +
                                 " bytes while it was read";
      }
      return false;
    }
    done += static_cast<std::size_t>(got);
  }
  return true;
}

bool McapReader::crcOfRange(std::uint64_t offset, std::uint64_t bytes, Crc32& crc) {
  block_.resize(kBlockBytes);
  while (bytes > 0) {
    const std::size_t part = static_cast<std::size_t>(std::min<std::uint64_t>(bytes, kBlockBytes));
    if (!readAt(offset, std::span(block_).first(part))) {
      return false;
    }
    crc.update(std::span<const std::uint8_t>(block_).first(part));
    offset += part;
    bytes -= part;
  }
  return true;
}

bool McapReader::readContent(std::uint64_t offset, std::uint64_t length, std::uint64_t limit) {
  if (length > limit || offset > fileBytes() || length > fileBytes() - offset) {
    return false;
  }
  record_.resize(static_cast<std::size_t>(length));
  return readAt(offset, record_);
}

std::string McapReader::recordName(std::uint8_t opcode) const {
  switch (static_cast<Op>(opcode)) {
    case Op::Header:
      return "a Header record";
    case Op::Footer:
      return "the Footer record";
    case Op::Schema:
      return "a Schema record";
    case Op::Channel:
      return "a Channel record";
    case Op::Message:
      return "a Message record";
    case Op::Chunk:
      return "a chunk record";
    case Op::MessageIndex:
      return "a MessageIndex record";
    case Op::DataEnd:
      return "the DataEnd record";
    default:
      return "a record of opcode " + std::to_string(opcode);
  }
}

void McapReader::readHeader() {
  const std::uint64_t at = offset_;
  const auto truncated = [&] {
    endCutShort(at,
                "truncated at byte " + std::to_string(fileBytes()) + " inside the Header record");
  };
  if (fileBytes() - at < kPrefixBytes) {
    truncated();
    return;
  }
  std::array<std::uint8_t, kPrefixBytes> prefix{};
  if (!readAt(at, prefix)) {
    return;
  }
  const bool headerOpcode = prefix[0] == static_cast<std::uint8_t>(Op::Header);
  const std::uint64_t length = le64(&prefix[1]);
  const std::uint64_t available = fileBytes() - at - kPrefixBytes;
  const auto notAHeader = [&] {
    return InputError(path_.string() + " is not a valid MCAP file: its first record has opcode " +
                      std::to_string(prefix[0]) +
                      ", not a Header (1); give an .mcap file written by pipescan");
  };
  // The Header's content is two strings (profile, library): their own lengths tell the record's
  // length when its opcode or its length field is damaged.
  if (!readContent(at + kPrefixBytes,
                   std::min<std::uint64_t>(available, 8 + 2 * kMaxHeaderStringBytes),
                   kMaxDefinitionBytes)) {
    return;
  }
  ByteReader header(record_);
  const std::string_view profile = header.string();
  header.string();
  const std::uint64_t parsed = header.position();
  const bool parses = !header.failed();
  if (parses && (headerOpcode || parsed == length)) {
    profile_ = profile;
    if (!headerOpcode || parsed != length) {
      repaired(at, headerOpcode ? "the Header record's length field"
                                : "the Header record's opcode (" + std::to_string(prefix[0]) +
                                      " instead of 1)");
      dataCrcValid_ = false;
    }
    dataCrc_.update(prefix);
    dataCrc_.update(std::span<const std::uint8_t>(record_).first(static_cast<std::size_t>(parsed)));
    offset_ = at + kPrefixBytes + parsed;
  } else if (headerOpcode && length > available) {
    truncated();
    return;
  } else if (headerOpcode) {
    // A Header whose strings are damaged: its length still leads to the next record.
    note("the Header record at byte " + std::to_string(at) +
         " is damaged (its profile is unknown)");
    offset_ = at + kPrefixBytes + length;
    dataCrcValid_ = false;
  } else {
    throw notAHeader();
  }
  headerRead_ = true;
}

bool McapReader::loadTail() {
  tailTrusted_ = false;
  if (fileBytes() < dataStart_ + kClosingBytes) {
    return false;
  }
  const std::uint64_t footer = fileBytes() - kClosingBytes;
  std::array<std::uint8_t, kClosingBytes> closing{};
  if (!closingAt(footer) || !readAt(footer, closing)) {
    return false;
  }
  const std::uint64_t summaryStart = le64(&closing[9]);
  const std::uint32_t summaryCrc = le32(&closing[25]);
  const std::uint64_t summaryEnd = footer;  // the Summary Offset section included
  if (summaryStart != 0 && (summaryStart < dataStart_ || summaryStart > footer)) {
    return false;
  }
  const std::uint64_t dataEndAt = (summaryStart == 0 ? footer : summaryStart) - kDataEndRecordBytes;
  std::array<std::uint8_t, kDataEndRecordBytes> dataEndRecord{};
  const bool hasDataEnd = dataEndAt >= dataStart_ && readAt(dataEndAt, dataEndRecord) &&
                          dataEndRecord[0] == static_cast<std::uint8_t>(Op::DataEnd) &&
                          le64(&dataEndRecord[1]) == 4;
  bool statistics = false;
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  if (summaryStart != 0) {
    if (summaryCrc != 0) {
      Crc32 crc;
      if (!crcOfRange(summaryStart, footer + 25 - summaryStart, crc) || crc.value() != summaryCrc) {
        return false;
      }
    }
    // Definitions and statistics, record by record (memory: the largest Schema record).
    for (std::uint64_t at = summaryStart; at < summaryEnd;) {
      std::array<std::uint8_t, kPrefixBytes> prefix{};
      if (summaryEnd - at < kPrefixBytes || !readAt(at, prefix)) {
        return false;
      }
      const std::uint8_t opcode = prefix[0];
      const std::uint64_t length = le64(&prefix[1]);
      if (length > summaryEnd - at - kPrefixBytes || !isSummaryOpcode(opcode) ||
          opcode == static_cast<std::uint8_t>(Op::Footer)) {
        return false;
      }
      if (opcode == static_cast<std::uint8_t>(Op::Schema) ||
          opcode == static_cast<std::uint8_t>(Op::Channel)) {
        if (!readContent(at + kPrefixBytes, length, kMaxDefinitionBytes) ||
            !parseDefinition(opcode, record_, true)) {
          return false;
        }
      } else if (opcode == static_cast<std::uint8_t>(Op::Statistics)) {
        if (!readContent(at + kPrefixBytes, length, kMaxStatisticsBytes)) {
          return false;
        }
        ByteReader reader(record_);
        messages = reader.u64();
        reader.u16();  // schemas
        reader.u32();  // channels
        reader.u32();  // attachments
        reader.u32();  // metadata
        chunks = reader.u32();
        statistics = !reader.failed();
      }
      at += kPrefixBytes + length;
    }
  } else if (!hasDataEnd) {
    return false;  // neither a summary nor a DataEnd: nothing here to trust
  }
  tailTrusted_ = true;
  tailHasDataEnd_ = hasDataEnd;
  tailDataEnd_ = dataEndAt;
  tailFooter_ = footer;
  tailHasStatistics_ = statistics;
  tailMessages_ = messages;
  tailChunks_ = chunks;
  return true;
}

bool McapReader::closingAt(std::uint64_t footer) {
  std::array<std::uint8_t, kClosingBytes> closing{};
  return footer + kClosingBytes == fileBytes() && readAt(footer, closing) &&
         closing[0] == static_cast<std::uint8_t>(Op::Footer) &&
         le64(&closing[1]) == mcap::kFooterBytes &&
         std::equal(mcap::kMagic.begin(), mcap::kMagic.end(), closing.begin() + kFooterRecordBytes);
}

bool McapReader::parseDefinition(std::uint8_t opcode, std::span<const std::uint8_t> content,
                                 bool apply) {
  ByteReader reader(content);
  const std::uint16_t id = reader.u16();
  if (opcode == static_cast<std::uint8_t>(Op::Schema)) {
    const std::string_view name = reader.string();
    reader.string();             // encoding
    reader.bytes(reader.u32());  // data
    if (reader.failed() || reader.remaining() != 0 || id == 0) {
      return false;
    }
    if (apply) {
      if (schemaNames_.size() <= id) {
        schemaNames_.resize(id + 1u);
        schemaKnown_.resize(id + 1u, false);
      }
      if (!schemaKnown_[id]) {  // the first definition stands (the summary's, when intact)
        schemaNames_[id] = name;
        schemaKnown_[id] = true;
      }
    }
    return true;
  }
  Channel channel;
  channel.schemaId = reader.u16();
  channel.topic = reader.string();
  channel.messageEncoding = reader.string();
  const auto metadata = reader.bytes(reader.u32());
  if (reader.failed() || reader.remaining() != 0 || !isStringMap(metadata)) {
    return false;
  }
  if (apply) {
    if (channels_.size() <= id) {
      channels_.resize(id + 1u);
      channelKnown_.resize(id + 1u, false);
    }
    if (!channelKnown_[id]) {
      channels_[id] = std::move(channel);
      channelKnown_[id] = true;
    }
  }
  return true;
}

std::int64_t McapReader::messageIndexEntries(std::span<const std::uint8_t> content,
                                             bool strict) const {
  ByteReader reader(content);
  reader.u16();  // channel id
  const std::uint32_t arrayBytes = reader.u32();
  if (reader.failed() || arrayBytes != reader.remaining() || arrayBytes % 16 != 0) {
    return -1;
  }
  const std::int64_t entries = arrayBytes / 16;
  if (strict) {
    // Found by a scan, not by following lengths: insist on what our writer writes, entries in
    // file order.
    std::uint64_t last = 0;
    for (std::int64_t i = 0; i < entries; ++i) {
      reader.u64();
      const std::uint64_t offset = reader.u64();
      if (i > 0 && offset <= last) {
        return -1;
      }
      last = offset;
    }
    if (entries == 0) {
      return -1;
    }
  }
  return entries;
}

bool McapReader::unchunkedMessagesAllowed() const {
  return profile_ != "pipescan" && !chunkSeen_;
}

bool McapReader::channelKnown(std::uint16_t id) const {
  return id < channelKnown_.size() && channelKnown_[id];
}

bool McapReader::fillMessage(std::span<const std::uint8_t> content, McapMessage& message) const {
  ByteReader reader(content);
  message.channelId = reader.u16();
  message.sequence = reader.u32();
  message.logTimeNs = reader.u64();
  message.publishTimeNs = reader.u64();
  message.payload = reader.rest();
  if (reader.failed() || !channelKnown(message.channelId)) {
    return false;
  }
  const Channel& channel = channels_[message.channelId];
  message.topic = channel.topic;
  message.messageEncoding = channel.messageEncoding;
  message.schemaName = channel.schemaId < schemaNames_.size()
                           ? std::string_view(schemaNames_[channel.schemaId])
                           : std::string_view();
  return true;
}

bool McapReader::walkChunkRecords(std::span<const std::uint8_t> records, bool learn,
                                  std::uint64_t& messages, std::uint64_t& unknown) {
  messages = 0;
  unknown = 0;
  // First the structure (and, for an accepted chunk, its definitions in order) ...
  for (std::size_t position = 0; position < records.size();) {
    ByteReader reader(records.subspan(position));
    const std::uint8_t opcode = reader.u8();
    const auto content = reader.bytes(reader.u64());
    if (reader.failed()) {
      return false;
    }
    position += kPrefixBytes + content.size();
    if (opcode == static_cast<std::uint8_t>(Op::Schema) ||
        opcode == static_cast<std::uint8_t>(Op::Channel)) {
      if (!parseDefinition(opcode, content, learn)) {
        return false;
      }
    } else if (opcode == static_cast<std::uint8_t>(Op::Message)) {
      if (content.size() < mcap::kMessageFixedBytes) {
        return false;
      }
      ++messages;
    }
  }
  // ... then which messages are on channels that nothing defines (nextInChunk skips the same).
  if (learn) {
    for (std::size_t position = 0; position < records.size();) {
      ByteReader reader(records.subspan(position));
      const std::uint8_t opcode = reader.u8();
      const auto content = reader.bytes(reader.u64());
      position += kPrefixBytes + content.size();
      if (opcode == static_cast<std::uint8_t>(Op::Message) &&
          !channelKnown(ByteReader(content).u16())) {
        ++unknown;
      }
    }
  }
  return true;
}

bool McapReader::chunkHeaderAt(std::uint64_t at, ChunkHeader& header, std::string& why) {
  header = {};
  if (at > fileBytes() || fileBytes() - at < kChunkHeadBytes) {
    why = "truncated at byte " + std::to_string(fileBytes()) + " inside a chunk record that " +
          "starts at byte " + std::to_string(at);
    header.truncated = true;
    return false;
  }
  std::array<std::uint8_t, kChunkHeadBytes> head{};
  if (!readAt(at, head)) {
    why = "cannot read the chunk record at byte " + std::to_string(at);
    return false;
  }
  const bool opcodeOk = head[0] == static_cast<std::uint8_t>(Op::Chunk);
  const std::uint64_t length = le64(&head[1]);
  const std::uint64_t uncompressed = le64(&head[25]);
  header.storedCrc = le32(&head[33]);
  const std::uint32_t compression = le32(&head[37]);
  const std::uint64_t records = le64(&head[41]);
  const std::uint64_t fixed = mcap::kChunkFixedBytes;
  const bool lengthFits = length >= fixed;
  const bool allAgree = uncompressed == records && lengthFits && length - fixed == records;
  const std::string where = "the chunk record at byte " + std::to_string(at);

  if (compression != 0) {
    // A compressed chunk has the compression name before its records length.
    std::array<std::uint8_t, 8> compressedField{};
    if (opcodeOk && lengthFits && compression <= 64 &&
        fileBytes() - at >= kChunkHeadBytes + compression &&
        readAt(at + kChunkHeadBytes - 8 + compression, compressedField) &&
        length - fixed == compression + le64(compressedField.data())) {
      // Consistent: its extent is known, its content is not readable here.
      header.compressed = true;
      header.recordsBytes = length - fixed;
      if (length > fileBytes() - at - kPrefixBytes) {
        why = "truncated at byte " + std::to_string(fileBytes()) +
              " inside a chunk record that starts at byte " + std::to_string(at);
        header.truncated = true;
        return false;
      }
      std::string name(compression, '\0');
      (void)readAt(at + kChunkHeadBytes - 8,
                   std::span(reinterpret_cast<std::uint8_t*>(name.data()), name.size()));
      why = where + " is compressed with '" + name +
            "', which this reader does not read (pipescan writes none)";
      return true;
    }
    if (!allAgree) {
      why = where + " has an impossible compression field";
      return false;
    }
    header.repaired = true;
    header.repair = "its compression field";
  }
  if (allAgree) {
    header.recordsBytes = records;
    if (!opcodeOk) {
      if (records == 0) {
        why = "not a chunk";
        return false;
      }
      header.repaired = true;
      header.repair = "its opcode (" + std::to_string(head[0]) + " instead of 6)";
    }
  } else if (opcodeOk && uncompressed == records) {
    header.recordsBytes = records;
    header.repaired = true;
    header.repair = "its record length field";
  } else if (opcodeOk && lengthFits && length - fixed == records) {
    header.recordsBytes = records;
    header.repaired = true;
    header.repair = "its uncompressed size field";
  } else if (opcodeOk && lengthFits && length - fixed == uncompressed) {
    header.recordsBytes = uncompressed;
    header.repaired = true;
    header.repair = "its records length field";
  } else {
    why = where + " has length fields that disagree (record " + std::to_string(length) +
          ", uncompressed " + std::to_string(uncompressed) + ", records " +
          std::to_string(records) + " bytes)";
    return false;
  }
  if (header.recordsBytes > fileBytes() - at - kChunkHeadBytes) {
    why = "truncated at byte " + std::to_string(fileBytes()) + " inside " + recordName(head[0]) +
          " that starts at byte " + std::to_string(at);
    header.truncated = true;
    return false;
  }
  return true;
}

McapReader::ChunkCheck McapReader::checkChunkAt(std::uint64_t at, const ChunkHeader& header,
                                                bool learn, std::string& why,
                                                std::uint64_t& messages, std::uint64_t& unknown,
                                                bool& crcRepaired) {
  messages = 0;
  unknown = 0;
  crcRepaired = false;
  const std::string where = "the chunk record at byte " + std::to_string(at);
  if (!readContent(at + kChunkHeadBytes, header.recordsBytes, fileBytes())) {
    why = "cannot read " + where;
    return ChunkCheck::Lost;
  }
  const std::uint32_t computed = Crc32::of(record_);
  if (header.storedCrc == 0) {
    if (header.repaired) {
      why = where + " has a damaged header (" + header.repair + ") and no CRC32 to verify it";
      return ChunkCheck::Lost;
    }
  } else if (computed != header.storedCrc) {
    // One differing bit: the stored CRC took the hit (damage in the records changes it in many
    // bits), unless the header was damaged too.
    if (std::popcount(computed ^ header.storedCrc) == 1 && !header.repaired) {
      crcRepaired = true;
    } else {
      why = where + " is corrupt (CRC32 stored " + hex32(header.storedCrc) + ", computed " +
            hex32(computed) + ")";
      std::uint64_t ignored = 0;
      if (!walkChunkRecords(record_, false, messages, ignored)) {
        messages = 0;
        return ChunkCheck::LostUncounted;
      }
      return ChunkCheck::Lost;
    }
  }
  if (!walkChunkRecords(record_, learn, messages, unknown)) {
    why = where + " is malformed (a record inside it overruns the chunk or is malformed)";
    messages = 0;
    return ChunkCheck::LostUncounted;
  }
  return ChunkCheck::Ok;
}

bool McapReader::readChunk(std::uint64_t at, bool chunkOpcode, const std::string& otherwise) {
  ChunkHeader header;
  std::string why;
  if (!chunkHeaderAt(at, header, why)) {
    if (chunkOpcode) {
      damagedAt(at, why, header.truncated, 1);
    } else {
      damagedAt(at, otherwise, otherwise.rfind("truncated", 0) == 0, 0);
    }
    return false;
  }
  const std::uint64_t end = at + kChunkHeadBytes + header.recordsBytes;
  const bool counted = at >= highWater_;
  if (header.compressed) {
    Region region;
    region.begin = at;
    region.end = end;
    region.chunks = 1;
    region.walked = false;
    region.why = why;
    addRegion(region);
    offset_ = end;
    dataCrcValid_ = false;
    return false;
  }
  std::uint64_t messages = 0;
  std::uint64_t unknown = 0;
  bool crcRepaired = false;
  const ChunkCheck check = checkChunkAt(at, header, true, why, messages, unknown, crcRepaired);
  if (check != ChunkCheck::Ok) {
    if (header.repaired) {
      // Its extent is not certain: look for the next intact record from the next byte on.
      damagedAt(at, why, false, 1);
      return false;
    }
    Region region;
    region.begin = at;
    region.end = end;
    region.chunks = 1;
    region.walkedMessages = messages;
    region.walked = check == ChunkCheck::Lost;
    region.why = why;
    addRegion(region);
    offset_ = end;
    dataCrcValid_ = false;
    return false;
  }
  if (header.repaired || crcRepaired) {
    repaired(at, "the chunk record at byte " + std::to_string(at) + ": " +
                     (crcRepaired ? std::string("its stored CRC32") : header.repair));
    dataCrcValid_ = false;
  }
  if (dataCrcValid_) {
    std::array<std::uint8_t, kChunkHeadBytes> head{};
    if (readAt(at, head)) {
      dataCrc_.update(std::span<const std::uint8_t>(head));
      dataCrc_.update(record_);
    } else {
      dataCrcValid_ = false;
    }
  }
  confirmRegions();
  if (counted) {
    ++report_.chunksRecovered;
    report_.messagesRecovered += messages - unknown;
    unknownChannelMessages_ += unknown;
    highWater_ = end;
    updateProblem();
  }
  chunkSeen_ = true;
  chunkRecords_ = record_;
  chunkPosition_ = 0;
  chunkOffset_ = at;
  chunkOrdinal_ = 0;
  inChunk_ = true;
  offset_ = end;
  return true;
}

void McapReader::damagedAt(std::uint64_t at, const std::string& why, bool truncated,
                           std::uint64_t chunks) {
  Region region;
  region.begin = at;
  region.chunks = chunks;
  region.walked = chunks == 0;
  region.truncated = truncated;
  region.why = why;
  dataCrcValid_ = false;
  region.end = scan(at + 1, region);
  addRegion(region);
  offset_ = region.end;
}

bool McapReader::strongRecordAt(std::uint64_t at, const std::uint8_t* head, std::size_t headBytes) {
  if (headBytes < kPrefixBytes) {
    return false;
  }
  const std::uint8_t opcode = head[0];
  const std::uint64_t length = le64(head + 1);
  if (opcode == static_cast<std::uint8_t>(Op::DataEnd) && length == 4 && !tailTrusted_) {
    // A DataEnd is followed by the end of the file or by a summary record or the Footer.
    const std::uint64_t next = at + kDataEndRecordBytes;
    if (next > fileBytes()) {
      return false;
    }
    if (next == fileBytes()) {
      return true;
    }
    std::array<std::uint8_t, kPrefixBytes> prefix{};
    if (fileBytes() - next < kPrefixBytes || !readAt(next, prefix)) {
      return false;
    }
    return isSummaryOpcode(prefix[0]) && le64(&prefix[1]) <= fileBytes() - next - kPrefixBytes;
  }
  return opcode == static_cast<std::uint8_t>(Op::Footer) && length == mcap::kFooterBytes &&
         closingAt(at);
}

bool McapReader::weakRecordAt(std::uint64_t at, const std::uint8_t* head, std::size_t headBytes,
                              Region& region, std::uint64_t& end) {
  if (headBytes < kPrefixBytes + 8) {
    return false;
  }
  const std::uint8_t opcode = head[0];
  const std::uint64_t length = le64(head + 1);
  if (length > fileBytes() - at - kPrefixBytes) {
    return false;
  }
  // Cheap checks of the first fields before reading the record.
  if (opcode == static_cast<std::uint8_t>(Op::MessageIndex)) {
    if (length < 6 + 16 || le32(head + 11) != length - 6) {
      return false;
    }
    if (!readContent(at + kPrefixBytes, length, kMaxIndexBytes)) {
      return false;
    }
    const std::int64_t entries = messageIndexEntries(record_, true);
    if (entries <= 0) {
      return false;
    }
    region.indexedMessages += static_cast<std::uint64_t>(entries);
  } else if (opcode == static_cast<std::uint8_t>(Op::Schema) ||
             opcode == static_cast<std::uint8_t>(Op::Channel)) {
    const std::uint64_t first = le32(head + (opcode == 3 ? 11 : 13));
    if (length < 8 || first > length - 8 || length > kMaxDefinitionBytes) {
      return false;
    }
    // Found by a scan: it only fills in ids nothing defined (parseDefinition never overwrites).
    if (!readContent(at + kPrefixBytes, length, kMaxDefinitionBytes) ||
        !parseDefinition(opcode, record_, true)) {
      return false;
    }
  } else {
    return false;
  }
  end = at + kPrefixBytes + length;
  return true;
}

std::uint64_t McapReader::scan(std::uint64_t from, Region& region) {
  // With an intact summary the data section ends at its DataEnd: nothing after it is data.
  const std::uint64_t limit =
      tailTrusted_ && tailHasDataEnd_ && from <= tailDataEnd_ ? tailDataEnd_ : fileBytes();
  block_.resize(kBlockBytes);
  std::uint64_t blockStart = 0;
  std::size_t blockBytes = 0;
  for (std::uint64_t at = from; at < limit && ioError_.empty();) {
    // Keep a chunk header's bytes from `at` in the block (or what is left of the file).
    const bool reachesEnd = blockBytes > 0 && blockStart + blockBytes == fileBytes();
    if (at < blockStart || (at + kChunkHeadBytes > blockStart + blockBytes && !reachesEnd)) {
      blockStart = at;
      blockBytes = static_cast<std::size_t>(std::min<std::uint64_t>(kBlockBytes, fileBytes() - at));
      if (!readAt(blockStart, std::span(block_).first(blockBytes))) {
        break;
      }
    }
    const std::uint8_t* head = block_.data() + (at - blockStart);
    const auto headBytes = static_cast<std::size_t>(
        std::min<std::uint64_t>(kChunkHeadBytes, blockStart + blockBytes - at));
    const std::uint8_t opcode = head[0];
    if ((opcode == static_cast<std::uint8_t>(Op::DataEnd) ||
         opcode == static_cast<std::uint8_t>(Op::Footer)) &&
        strongRecordAt(at, head, headBytes)) {
      return at;
    }
    bool chunkLike = false;
    if (headBytes == kChunkHeadBytes) {
      const std::uint64_t length = le64(head + 1);
      const std::uint64_t records = le64(head + 41);
      chunkLike =
          opcode == static_cast<std::uint8_t>(Op::Chunk) ||
          (records > 0 && le64(head + 25) == records && length == mcap::kChunkFixedBytes + records);
    }
    if (chunkLike) {
      ChunkHeader header;
      std::string why;
      if (chunkHeaderAt(at, header, why)) {
        if (header.compressed) {
          ++region.chunks;
          region.walked = false;
          at += kChunkHeadBytes + header.recordsBytes;
          continue;
        }
        std::uint64_t messages = 0;
        std::uint64_t unknown = 0;
        bool crcRepaired = false;
        const ChunkCheck check =
            checkChunkAt(at, header, false, why, messages, unknown, crcRepaired);
        if (check == ChunkCheck::Ok) {
          return at;
        }
        // A damaged chunk inside the region: count it, and skip it whole when its lengths agree.
        ++region.chunks;
        if (!header.repaired) {
          region.walkedMessages += messages;
          region.walked = region.walked && check == ChunkCheck::Lost;
          at += kChunkHeadBytes + header.recordsBytes;
          continue;
        }
        region.walked = false;
      }
    }
    std::uint64_t end = 0;
    if ((opcode == static_cast<std::uint8_t>(Op::MessageIndex) ||
         opcode == static_cast<std::uint8_t>(Op::Schema) ||
         opcode == static_cast<std::uint8_t>(Op::Channel)) &&
        weakRecordAt(at, head, headBytes, region, end)) {
      at = end;
      continue;
    }
    ++at;
  }
  return limit;
}

void McapReader::addRegion(Region region) {
  region.counted = region.begin >= highWater_;
  if (!pending_.empty() && pending_.back().end == region.begin) {
    Region& last = pending_.back();
    last.end = region.end;
    last.chunks += region.chunks;
    last.walkedMessages += region.walkedMessages;
    last.walked = last.walked && region.walked;
    last.indexedMessages += region.indexedMessages;
    return;
  }
  pending_.push_back(std::move(region));
}

void McapReader::confirmRegions() {
  for (const Region& region : pending_) {
    if (!region.counted) {
      continue;
    }
    ++report_.damagedRegions;
    report_.bytesSkipped += region.end - region.begin;
    regionChunksLost_ += region.chunks;
    std::uint64_t lost = 0;
    bool exact = true;
    if (region.chunks > 0) {
      // The records of the damaged chunks and their MessageIndex records are two independent
      // counts: when they agree the count is taken as exact.
      exact = region.walked && region.walkedMessages == region.indexedMessages;
      lost = std::max(region.walked ? region.walkedMessages : 0, region.indexedMessages);
    }
    regionMessagesLost_ += lost;
    regionCountsExact_ = regionCountsExact_ && exact;
    if (regionNotes_.size() < kRegionNotes) {
      regionNotes_.push_back("bytes " + std::to_string(region.begin) + "-" +
                             std::to_string(region.end) + ": " + region.why);
    }
    highWater_ = std::max(highWater_, region.end);
  }
  if (!pending_.empty()) {
    pending_.clear();
    updateProblem();
  }
}

void McapReader::note(std::string what) {
  if (std::find(notes_.begin(), notes_.end(), what) == notes_.end()) {
    notes_.push_back(std::move(what));
  }
  updateProblem();
}

void McapReader::repaired(std::uint64_t at, const std::string& what) {
  if (at < highWater_ && at != 0) {
    return;  // read again after a seek(): counted the first time
  }
  ++report_.recordsRepaired;
  if (firstRepair_.empty()) {
    firstRepair_ = what;
  }
  updateProblem();
}

void McapReader::updateProblem() {
  McapReadReport& r = report_;
  const bool exactTotals = closedOnce_ && tailTrusted_ && tailHasStatistics_ && !seekedForward_ &&
                           tailMessages_ >= r.messagesRecovered && tailChunks_ >= r.chunksRecovered;
  if (exactTotals) {
    r.messagesLost = tailMessages_ - r.messagesRecovered;
    r.chunksLost = tailChunks_ - r.chunksRecovered;
    r.messagesLostExact = true;
  } else {
    r.messagesLost = regionMessagesLost_ + unknownChannelMessages_;
    r.chunksLost = regionChunksLost_;
    r.messagesLostExact = regionCountsExact_;
  }
  const bool clean = r.damagedRegions == 0 && !r.lostData() && r.recordsRepaired == 0 &&
                     notes_.empty() && tailNote_.empty();
  r.complete = closedOnce_ && clean;
  if (clean) {
    r.problem.clear();
    return;
  }
  std::vector<std::string> parts;
  if (r.damagedRegions > 0) {
    std::string text = plural(r.damagedRegions, "damaged region") + ", " +
                       plural(r.bytesSkipped, "byte") + " skipped (";
    for (std::size_t i = 0; i < regionNotes_.size(); ++i) {
      text += (i > 0 ? "; " : "") + regionNotes_[i];
    }
    if (r.damagedRegions > regionNotes_.size()) {
      text += "; and " + std::to_string(r.damagedRegions - regionNotes_.size()) + " more";
    }
    parts.push_back(text + ")");
  }
  if (r.lostData()) {
    std::string text = "lost " + plural(r.chunksLost, "chunk") + " with " +
                       (r.messagesLostExact ? "" : "at least ") + plural(r.messagesLost, "message");
    if (unknownChannelMessages_ > 0) {
      text += " (" + std::to_string(unknownChannelMessages_) +
              " of them in intact records, on channels that no readable Channel record defines)";
    }
    parts.push_back(text);
  }
  if (r.recordsRepaired > 0) {
    parts.push_back("repaired " + plural(r.recordsRepaired, "damaged record header") +
                    " (first: " + firstRepair_ + ")");
  }
  for (const std::string& text : notes_) {
    parts.push_back(text);
  }
  const bool onlyTail = parts.empty();
  if (!tailNote_.empty()) {
    parts.push_back(tailNote_);
  }
  std::string text = path_.string() + ": ";
  for (std::size_t i = 0; i < parts.size(); ++i) {
    text += (i > 0 ? "; " : "") + parts[i];
  }
  text += "; " + std::to_string(r.messagesRecovered) +
          (onlyTail ? " messages before it are intact" : " messages recovered");
  r.problem = std::move(text);
}

void McapReader::endClosed() {
  end_ = End::Closed;
  closedOnce_ = true;
  inChunk_ = false;
  tailNote_.clear();
  report_.cutShort = false;
  report_.unusableTailBytes = 0;
  updateProblem();
}

void McapReader::endCutShort(std::uint64_t at, std::string what) {
  if (!pending_.empty()) {
    // Damage with no intact chunk after it, at the end of a file that was not closed: the torn
    // last write of a crash, or bytes still being written. Part of the cut end.
    const Region& first = pending_.front();
    at = first.begin;
    what = first.truncated
               ? first.why
               : "the bytes from byte " + std::to_string(at) + " to the end (byte " +
                     std::to_string(fileBytes()) +
                     ") hold no intact chunk after the damage there (" + first.why + ")";
    pending_.clear();
  }
  end_ = End::CutShort;
  inChunk_ = false;
  tailOffset_ = at;
  highWater_ = std::min(highWater_, at);
  tailNote_ = std::move(what);
  report_.cutShort = true;
  report_.unusableTailBytes = fileBytes() > at ? fileBytes() - at : 0;
  updateProblem();
}

void McapReader::endFailed(const std::string& what) {
  end_ = End::Failed;
  report_.readFailed = true;
  inChunk_ = false;
  note(what);
}

void McapReader::dataEnd(std::uint64_t at, std::uint32_t storedCrc, std::uint32_t computedCrc) {
  confirmRegions();
  if (dataCrcValid_ && storedCrc != 0 && storedCrc != computedCrc && report_.damagedRegions == 0 &&
      report_.recordsRepaired == 0) {
    note("the data section's CRC32 (stored in DataEnd " + hex32(storedCrc) + ", computed " +
         hex32(computedCrc) + ") does not match: bytes outside the chunks' records are damaged");
  }
  highWater_ = std::max(highWater_, at + kDataEndRecordBytes);
  if (closedOnce_) {
    endClosed();
    return;
  }
  if (!tailTrusted_) {
    (void)loadTail();
  }
  if (tailTrusted_ && tailHasDataEnd_ && tailDataEnd_ == at) {
    endClosed();
    return;
  }
  walkSummary(at + kDataEndRecordBytes, at);
}

void McapReader::walkSummary(std::uint64_t from, std::uint64_t dataEndAt) {
  // The tail did not verify: follow the summary's records to the Footer, to tell a file cut
  // short inside its summary from one whose summary is damaged.
  // Closed means the closing magic is there, even when the Footer before it is damaged.
  const std::uint64_t footerAtEnd = fileBytes() >= kClosingBytes ? fileBytes() - kClosingBytes : 0;
  std::array<std::uint8_t, mcap::kMagic.size()> magic{};
  const bool closed = footerAtEnd >= from && readAt(fileBytes() - mcap::kMagic.size(), magic) &&
                      magic == mcap::kMagic;
  for (std::uint64_t at = from;;) {
    const auto damaged = [&](const std::string& what) {
      if (closed) {
        note("the summary section is damaged at byte " + std::to_string(at) + " (" + what +
             "): its statistics and indexes are not used; every message was read from the data "
             "section");
        footerAt(footerAtEnd, true);
      } else {
        endCutShort(dataEndAt, "truncated at byte " + std::to_string(fileBytes()) +
                                   " inside the summary section (after DataEnd)");
      }
    };
    if (at >= fileBytes() || fileBytes() - at < kPrefixBytes) {
      damaged("it is cut short");
      return;
    }
    std::array<std::uint8_t, kPrefixBytes> prefix{};
    if (!readAt(at, prefix)) {
      return;
    }
    const std::uint8_t opcode = prefix[0];
    const std::uint64_t length = le64(&prefix[1]);
    if (length > fileBytes() - at - kPrefixBytes) {
      damaged(recordName(opcode) + " there runs past the end of the file");
      return;
    }
    if (opcode == static_cast<std::uint8_t>(Op::Footer) && length == mcap::kFooterBytes) {
      footerAt(at, false);
      return;
    }
    if (!isSummaryOpcode(opcode)) {
      damaged("opcode " + std::to_string(opcode) + " has no place there");
      return;
    }
    at += kPrefixBytes + length;
  }
}

void McapReader::footerAt(std::uint64_t at, bool summaryNoted) {
  confirmRegions();
  if (closedOnce_ || (tailTrusted_ && at == tailFooter_)) {
    endClosed();
    return;
  }
  if (fileBytes() < at + kClosingBytes) {
    endCutShort(at, "truncated at byte " + std::to_string(fileBytes()) +
                        " inside the Footer record or the closing magic that starts at byte " +
                        std::to_string(at));
    return;
  }
  std::array<std::uint8_t, mcap::kMagic.size()> magic{};
  if (!readAt(at + kFooterRecordBytes, magic) || magic != mcap::kMagic) {
    note("the Footer at byte " + std::to_string(at) + " is not followed by the closing magic");
  } else if (at + kClosingBytes != fileBytes()) {
    note("there are " + std::to_string(fileBytes() - at - kClosingBytes) +
         " bytes after the closing magic");
  } else if (!loadTail() && !summaryNoted) {
    note("the summary section before the Footer at byte " + std::to_string(at) +
         " does not verify (its CRC32 or its offsets): its statistics and indexes are not used; "
         "every message was read from the data section");
  }
  endClosed();
}

bool McapReader::step(McapMessage& message) {
  const std::uint64_t at = offset_;
  if (tailTrusted_ && tailHasDataEnd_ && at == tailDataEnd_) {
    std::array<std::uint8_t, kDataEndRecordBytes> record{};
    const std::uint32_t computed = dataCrc_.value();
    if (readAt(at, record) && record[0] == static_cast<std::uint8_t>(Op::DataEnd) &&
        le64(&record[1]) == 4) {
      dataEnd(at, le32(&record[9]), computed);
    } else {
      note("the DataEnd record at byte " + std::to_string(at) + " is damaged");
      dataEnd(at, 0, computed);
    }
    return false;
  }
  if (at >= fileBytes()) {
    endCutShort(at, "ends at byte " + std::to_string(at) +
                        " after its last complete record, without DataEnd and Footer (the "
                        "recording was interrupted)");
    return false;
  }
  std::array<std::uint8_t, kPrefixBytes> prefix{};
  const std::uint64_t available = fileBytes() - at;
  if (available < kPrefixBytes) {
    (void)readAt(at, std::span(prefix).first(static_cast<std::size_t>(available)));
    damagedAt(at,
              "truncated at byte " + std::to_string(fileBytes()) + " inside " +
                  recordName(prefix[0]) + " that starts at byte " + std::to_string(at),
              true, prefix[0] == static_cast<std::uint8_t>(Op::Chunk) ? 1 : 0);
    return false;
  }
  if (!readAt(at, prefix)) {
    return false;
  }
  const std::uint8_t opcode = prefix[0];
  const std::uint64_t length = le64(&prefix[1]);
  const std::uint64_t end = at + kPrefixBytes + length;
  const bool fits = length <= available - kPrefixBytes;
  const std::string where = recordName(opcode) + " at byte " + std::to_string(at);
  const std::string truncated = "truncated at byte " + std::to_string(fileBytes()) + " inside " +
                                recordName(opcode) + " that starts at byte " + std::to_string(at);
  const auto damaged = [&](const std::string& why) {
    // Perhaps a chunk whose opcode took the hit: its length fields still agree.
    (void)readChunk(at, false, fits ? why : truncated);
  };
  const auto crcRecord = [&] {
    if (dataCrcValid_) {
      dataCrc_.update(std::span<const std::uint8_t>(prefix));
      dataCrc_.update(record_);
    }
  };
  const auto accountTo = [&](std::uint64_t recordEnd) {
    if (at >= highWater_) {
      highWater_ = recordEnd;
    }
  };

  switch (static_cast<Op>(opcode)) {
    case Op::Chunk:
      (void)readChunk(at, true, "");
      return false;
    case Op::Schema:
    case Op::Channel:
      if (!fits) {
        damaged(truncated);
      } else if (!readContent(at + kPrefixBytes, length, kMaxDefinitionBytes) ||
                 !parseDefinition(opcode, record_, true)) {
        damaged(where + " is malformed");
      } else {
        crcRecord();
        accountTo(end);
        offset_ = end;
      }
      return false;
    case Op::Message:
      if (!fits) {
        damaged(truncated);
        return false;
      }
      if (!unchunkedMessagesAllowed()) {
        // Our writer, and writers of chunked files, put every message in a chunk: a Message
        // record outside is damage (e.g. a MessageIndex whose opcode took a hit), and has no CRC.
        damaged(where + " is outside a chunk, where this file has no messages");
        return false;
      }
      if (length < mcap::kMessageFixedBytes ||
          !readContent(at + kPrefixBytes, length, kMaxMessageBytes)) {
        damaged(where + " is malformed");
        return false;
      }
      crcRecord();
      offset_ = end;
      if (!fillMessage(record_, message)) {
        if (at >= highWater_) {
          ++unknownChannelMessages_;
          updateProblem();
        }
        accountTo(end);
        return false;
      }
      confirmRegions();
      if (at >= highWater_) {
        ++report_.messagesRecovered;
        updateProblem();
      }
      accountTo(end);
      message.recordOffset = at;
      message.indexInRecord = 0;
      return true;
    case Op::MessageIndex: {
      if (!fits) {
        damaged(truncated);
        return false;
      }
      const std::int64_t entries = readContent(at + kPrefixBytes, length, kMaxIndexBytes)
                                       ? messageIndexEntries(record_, false)
                                       : -1;
      if (entries < 0) {
        damaged(where + " is malformed");
        return false;
      }
      if (!pending_.empty()) {
        pending_.back().indexedMessages += static_cast<std::uint64_t>(entries);
      }
      crcRecord();
      accountTo(end);
      offset_ = end;
      return false;
    }
    case Op::Attachment:
    case Op::Metadata:
      if (!fits) {
        damaged(truncated);
        return false;
      }
      if (dataCrcValid_ && !crcOfRange(at, kPrefixBytes + length, dataCrc_)) {
        dataCrcValid_ = false;
      }
      accountTo(end);
      offset_ = end;
      return false;
    case Op::DataEnd: {
      std::array<std::uint8_t, 4> crc{};
      if (length != 4 || !fits || !readAt(at + kPrefixBytes, crc)) {
        damaged(fits ? where + " is malformed" : truncated);
        return false;
      }
      if (tailTrusted_ && tailHasDataEnd_ && at != tailDataEnd_) {
        damaged(where + " is not where the Footer's summary says the data section ends");
        return false;
      }
      dataEnd(at, le32(crc.data()), dataCrc_.value());
      return false;
    }
    case Op::Footer:
      if (length != mcap::kFooterBytes) {
        damaged(where + " is malformed");
        return false;
      }
      // A file without DataEnd (allowed by older writers): the Footer still ends it.
      footerAt(at, false);
      return false;
    default:
      damaged(opcode == 0 ? "the record at byte " + std::to_string(at) +
                                " has the invalid opcode 0 (the file is damaged there)"
                          : "the record at byte " + std::to_string(at) + " has opcode " +
                                std::to_string(opcode) +
                                ", which has no place in the data section (the file is damaged "
                                "there)");
      return false;
  }
}

bool McapReader::nextInChunk(McapMessage& message) {
  // The chunk's structure was checked when it was read: no bounds can fail here.
  while (chunkPosition_ < chunkRecords_.size()) {
    ByteReader reader(chunkRecords_.subspan(chunkPosition_));
    const std::uint8_t opcode = reader.u8();
    const auto content = reader.bytes(reader.u64());
    chunkPosition_ += kPrefixBytes + content.size();
    if (opcode != static_cast<std::uint8_t>(Op::Message)) {
      continue;
    }
    const std::uint32_t ordinal = chunkOrdinal_++;
    if (fillMessage(content, message)) {
      message.recordOffset = chunkOffset_;
      message.indexInRecord = ordinal;
      return true;
    }
  }
  inChunk_ = false;
  return false;
}

bool McapReader::next(McapMessage& message) {
  for (;;) {
    if (pendingMessage_) {
      pendingMessage_ = false;
      if (fillMessage(record_, message)) {
        message.recordOffset = chunkOffset_;
        message.indexInRecord = 0;
        return true;
      }
    }
    if (inChunk_) {
      if (nextInChunk(message)) {
        return true;
      }
      continue;
    }
    if (end_ != End::None) {
      return false;
    }
    const bool yielded = step(message);
    if (!ioError_.empty()) {
      endFailed("reading stopped: " + ioError_);
      return false;
    }
    if (yielded) {
      return true;
    }
  }
}

void McapReader::learnDefinitions(std::uint64_t from, std::uint64_t to) {
  // Its own buffer: record_ may hold the chunk being yielded, which a refused seek() keeps.
  std::vector<std::uint8_t> content;
  for (std::uint64_t at = from; at < to && fileBytes() - at >= kPrefixBytes;) {
    std::array<std::uint8_t, kPrefixBytes> prefix{};
    if (!readAt(at, prefix)) {
      return;
    }
    const std::uint8_t opcode = prefix[0];
    const std::uint64_t length = le64(&prefix[1]);
    if (length > fileBytes() - at - kPrefixBytes) {
      return;
    }
    switch (static_cast<Op>(opcode)) {
      case Op::Schema:
      case Op::Channel:
        if (length > kMaxDefinitionBytes) {
          return;
        }
        content.resize(static_cast<std::size_t>(length));
        if (!readAt(at + kPrefixBytes, content) || !parseDefinition(opcode, content, true)) {
          return;
        }
        break;
      case Op::Chunk:
      case Op::Message:
      case Op::MessageIndex:
      case Op::Attachment:
      case Op::Metadata:
        break;
      default:
        return;  // damage or the end of the data section: what follows is not walked
    }
    at += kPrefixBytes + length;
  }
}

bool McapReader::seek(std::uint64_t recordOffset) {
  if (end_ == End::Failed || !headerRead_ || recordOffset < mcap::kMagic.size() + kPrefixBytes ||
      recordOffset >= fileBytes() || fileBytes() - recordOffset < kPrefixBytes) {
    return false;
  }
  std::array<std::uint8_t, kPrefixBytes + mcap::kMessageFixedBytes> head{};
  const auto headBytes =
      static_cast<std::size_t>(std::min<std::uint64_t>(head.size(), fileBytes() - recordOffset));
  if (!readAt(recordOffset, std::span(head).first(headBytes))) {
    return false;
  }
  if (recordOffset > highWater_) {
    learnDefinitions(highWater_, recordOffset);
  }
  // Everything is checked before record_ is overwritten, so that a refused seek leaves the chunk
  // being yielded as it was.
  const std::uint64_t length = le64(&head[1]);
  if (head[0] == static_cast<std::uint8_t>(Op::Message)) {
    if (!unchunkedMessagesAllowed() || headBytes < head.size() ||
        length < mcap::kMessageFixedBytes || length > fileBytes() - recordOffset - kPrefixBytes ||
        length > kMaxMessageBytes ||
        !channelKnown(static_cast<std::uint16_t>(head[9] | (head[10] << 8))) ||
        !readContent(recordOffset + kPrefixBytes, length, kMaxMessageBytes)) {
      return false;
    }
    inChunk_ = false;
    pendingMessage_ = true;
    chunkOffset_ = recordOffset;
    offset_ = recordOffset + kPrefixBytes + length;
    if (recordOffset >= highWater_) {
      ++report_.messagesRecovered;
      highWater_ = offset_;
    }
  } else {
    ChunkHeader header;
    std::string why;
    if (!chunkHeaderAt(recordOffset, header, why) || header.compressed) {
      return false;
    }
    Crc32 crc;
    if (!crcOfRange(recordOffset + kChunkHeadBytes, header.recordsBytes, crc)) {
      return false;
    }
    const bool crcOk =
        header.storedCrc == 0
            ? !header.repaired
            : crc.value() == header.storedCrc ||
                  (std::popcount(crc.value() ^ header.storedCrc) == 1 && !header.repaired);
    if (!crcOk) {
      return false;
    }
    inChunk_ = false;
    pendingMessage_ = false;
    const std::uint64_t offsetBefore = offset_;
    const std::vector<Region> pendingBefore = pending_;
    if (!readChunk(recordOffset, true, "")) {
      // Its CRC verified but its records do not parse (a writer's bug, not damage): refused,
      // and the rest of a chunk being yielded is dropped.
      offset_ = offsetBefore;
      pending_ = pendingBefore;
      return false;
    }
  }
  if (recordOffset > highWater_) {
    seekedForward_ = true;
  }
  confirmRegions();  // an intact record follows the damage read so far
  end_ = End::None;
  dataCrcValid_ = false;
  updateProblem();
  return true;
}

bool McapReader::resume() {
  if (end_ != End::CutShort) {
    return false;
  }
  struct stat status {};
  if (::fstat(fd_, &status) != 0 || static_cast<std::uint64_t>(status.st_size) <= fileBytes()) {
    return false;
  }
  report_.fileBytes = static_cast<std::uint64_t>(status.st_size);
  end_ = End::None;
  tailNote_.clear();
  report_.cutShort = false;
  report_.unusableTailBytes = 0;
  if (!headerRead_) {
    // Cut short inside the magic or the Header: start over (the file's first bytes are known to
    // be a beginning of them, so this does not throw but for a file that changed).
    try {
      readMagicAndHeader();
    } catch (const InputError&) {
      endFailed("reading stopped: the file no longer begins with the MCAP magic and a Header");
      return false;
    }
    if (!headerRead_) {
      return end_ != End::Failed;  // it grew, not yet past the Header: next() says so
    }
  } else {
    offset_ = tailOffset_;
  }
  updateProblem();
  return true;
}

}  // namespace pipescan::record
