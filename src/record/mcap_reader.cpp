#include "pipescan/record/mcap_reader.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <system_error>

#include "pipescan/common/input_error.h"
#include "pipescan/record/crc32.h"
#include "record/mcap_format.h"

namespace pipescan::record {
namespace {

using mcap::ByteReader;
using mcap::Op;

std::string hex32(std::uint32_t value) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08X", value);
  return text;
}

}  // namespace

McapReader::McapReader(const std::filesystem::path& path) : path_(path) {
  std::error_code sizeError;
  const auto size = std::filesystem::file_size(path, sizeError);
  file_ = sizeError ? nullptr : std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) {
    throw InputError("cannot open " + path.string() + ": " +
                     (sizeError ? sizeError.message() : std::strerror(errno)) +
                     "; give the path of an .mcap file written by pipescan");
  }
  report_.fileBytes = size;

  std::array<std::uint8_t, mcap::kMagic.size()> magic{};
  const std::size_t got = std::fread(magic.data(), 1, magic.size(), file_);
  if (!std::equal(magic.begin(), magic.begin() + static_cast<std::ptrdiff_t>(got),
                  mcap::kMagic.begin())) {
    std::fclose(file_);
    file_ = nullptr;
    throw InputError(path.string() +
                     " is not an MCAP file: it does not begin with the MCAP magic bytes "
                     "89 4D 43 41 50 30 0D 0A; give an .mcap file written by pipescan");
  }
  dataCrc_.update(std::span<const std::uint8_t>(magic.data(), got));
  if (got < magic.size()) {
    stop(0, "truncated at byte " + std::to_string(got) + " inside the leading magic");
    return;
  }
  offset_ = magic.size();
  std::uint8_t opcode = 0;
  const Fetch fetched = readRecord(opcode);
  if (fetched != Fetch::Ok) {
    stop(offset_,
         "truncated at byte " + std::to_string(report_.fileBytes) + " inside the Header record");
    return;
  }
  if (opcode != static_cast<std::uint8_t>(Op::Header)) {
    std::fclose(file_);
    file_ = nullptr;
    throw InputError(path.string() + " is not a valid MCAP file: its first record has opcode " +
                     std::to_string(opcode) +
                     ", not a Header (1); give an .mcap file written "
                     "by pipescan");
  }
  ByteReader header(record_);
  profile_ = header.string();
}

McapReader::~McapReader() {
  if (file_ != nullptr) {
    std::fclose(file_);
  }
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

McapReader::Fetch McapReader::readRecord(std::uint8_t& opcode) {
  recordOffset_ = offset_;
  if (offset_ >= report_.fileBytes) {
    return Fetch::End;
  }
  std::array<std::uint8_t, mcap::kRecordPrefixBytes> prefix{};
  const std::size_t got = std::fread(prefix.data(), 1, prefix.size(), file_);
  opcode = prefix[0];
  if (got < prefix.size()) {
    return Fetch::Truncated;
  }
  ByteReader reader(prefix);
  reader.u8();
  const std::uint64_t length = reader.u64();
  const std::uint64_t available = report_.fileBytes - offset_ - prefix.size();
  if (length > available) {
    return Fetch::Truncated;
  }
  record_.resize(static_cast<std::size_t>(length));
  if (std::fread(record_.data(), 1, record_.size(), file_) != record_.size()) {
    return Fetch::Truncated;  // the file shrank under us
  }
  dataCrc_.update(prefix);
  dataCrc_.update(record_);
  offset_ += prefix.size() + length;
  return Fetch::Ok;
}

void McapReader::stop(std::uint64_t at, const std::string& what) {
  done_ = true;
  inChunk_ = false;
  report_.complete = false;
  report_.unusableTailBytes = report_.fileBytes > at ? report_.fileBytes - at : 0;
  report_.problem = path_.string() + ": " + what + "; " +
                    std::to_string(report_.messagesRecovered) + " messages before it are intact";
}

bool McapReader::parseDefinition(std::uint8_t opcode, std::span<const std::uint8_t> content) {
  ByteReader reader(content);
  const std::uint16_t id = reader.u16();
  if (opcode == static_cast<std::uint8_t>(Op::Schema)) {
    const std::string_view name = reader.string();
    if (reader.failed()) {
      return false;
    }
    if (schemaNames_.size() <= id) {
      schemaNames_.resize(id + 1u);
    }
    schemaNames_[id] = name;
    return true;
  }
  Channel channel;
  channel.schemaId = reader.u16();
  channel.topic = reader.string();
  channel.messageEncoding = reader.string();
  if (reader.failed()) {
    return false;
  }
  if (channels_.size() <= id) {
    channels_.resize(id + 1u);
    channelKnown_.resize(id + 1u, false);
  }
  channels_[id] = std::move(channel);
  channelKnown_[id] = true;
  return true;
}

bool McapReader::fillMessage(std::span<const std::uint8_t> content, McapMessage& message) {
  ByteReader reader(content);
  message.channelId = reader.u16();
  message.sequence = reader.u32();
  message.logTimeNs = reader.u64();
  message.publishTimeNs = reader.u64();
  message.payload = reader.rest();
  if (reader.failed() || message.channelId >= channels_.size() ||
      !channelKnown_[message.channelId]) {
    return false;
  }
  const Channel& channel = channels_[message.channelId];
  message.topic = channel.topic;
  message.messageEncoding = channel.messageEncoding;
  message.schemaName = channel.schemaId < schemaNames_.size()
                           ? std::string_view(schemaNames_[channel.schemaId])
                           : std::string_view();
  ++report_.messagesRecovered;
  return true;
}

bool McapReader::startChunk() {
  ByteReader reader(record_);
  reader.u64();  // message start time
  reader.u64();  // message end time
  const std::uint64_t uncompressedBytes = reader.u64();
  const std::uint32_t storedCrc = reader.u32();
  const std::string_view compression = reader.string();
  const std::uint64_t recordsBytes = reader.u64();
  const auto records = reader.bytes(recordsBytes);
  const std::string where = "the chunk record at byte " + std::to_string(recordOffset_);
  if (reader.failed()) {
    stop(recordOffset_, where + " is malformed (its fields overrun the record)");
    return false;
  }
  if (!compression.empty()) {
    stop(recordOffset_, where + " is compressed with '" + std::string(compression) +
                            "', which this reader does not read (pipescan writes none)");
    return false;
  }
  if (uncompressedBytes != records.size()) {
    stop(recordOffset_, where + " is malformed (uncompressed size " +
                            std::to_string(uncompressedBytes) + " != records size " +
                            std::to_string(records.size()) + ")");
    return false;
  }
  if (storedCrc != 0) {
    const std::uint32_t computed = Crc32::of(records);
    if (computed != storedCrc) {
      stop(recordOffset_, where + " is corrupt (CRC32 stored " + hex32(storedCrc) + ", computed " +
                              hex32(computed) + ")");
      return false;
    }
  }
  chunkRecords_ = records;
  chunkPosition_ = 0;
  inChunk_ = true;
  return true;
}

bool McapReader::nextInChunk(McapMessage& message) {
  while (chunkPosition_ < chunkRecords_.size()) {
    ByteReader reader(chunkRecords_.subspan(chunkPosition_));
    const std::uint8_t opcode = reader.u8();
    const std::uint64_t length = reader.u64();
    const auto content = reader.bytes(length);
    if (reader.failed()) {
      stop(recordOffset_, "the chunk record at byte " + std::to_string(recordOffset_) +
                              " is malformed (a record inside it overruns the chunk)");
      return false;
    }
    chunkPosition_ += mcap::kRecordPrefixBytes + content.size();
    if (opcode == static_cast<std::uint8_t>(Op::Schema) ||
        opcode == static_cast<std::uint8_t>(Op::Channel)) {
      if (!parseDefinition(opcode, content)) {
        stop(recordOffset_, "the chunk record at byte " + std::to_string(recordOffset_) +
                                " holds a malformed " + recordName(opcode).substr(2));
        return false;
      }
    } else if (opcode == static_cast<std::uint8_t>(Op::Message)) {
      if (!fillMessage(content, message)) {
        stop(recordOffset_, "the chunk record at byte " + std::to_string(recordOffset_) +
                                " holds a message on channel " + std::to_string(message.channelId) +
                                " that no Channel record defined before it");
        return false;
      }
      return true;
    }
  }
  inChunk_ = false;
  ++report_.chunksRecovered;
  return false;
}

bool McapReader::readSummaryAndFooter() {
  std::uint8_t opcode = 0;
  for (;;) {
    const Fetch fetched = readRecord(opcode);
    if (fetched != Fetch::Ok) {
      stop(recordOffset_, "truncated at byte " + std::to_string(report_.fileBytes) +
                              " inside the summary section (after DataEnd)");
      return false;
    }
    if (opcode == static_cast<std::uint8_t>(Op::Footer)) {
      break;
    }
  }
  std::array<std::uint8_t, mcap::kMagic.size()> magic{};
  const std::size_t got = std::fread(magic.data(), 1, magic.size(), file_);
  if (got != magic.size() || magic != mcap::kMagic) {
    stop(recordOffset_, "the Footer at byte " + std::to_string(recordOffset_) +
                            " is not followed by the closing magic");
    return false;
  }
  if (offset_ + magic.size() != report_.fileBytes) {
    stop(offset_ + magic.size(), "there are " +
                                     std::to_string(report_.fileBytes - offset_ - magic.size()) +
                                     " bytes after the closing magic");
    return false;
  }
  done_ = true;
  report_.complete = true;
  report_.unusableTailBytes = 0;
  report_.problem.clear();
  return true;
}

bool McapReader::next(McapMessage& message) {
  for (;;) {
    if (inChunk_) {
      if (nextInChunk(message)) {
        return true;
      }
      continue;
    }
    if (done_) {
      return false;
    }
    std::uint8_t opcode = 0;
    const std::uint32_t crcBefore = dataCrc_.value();
    const Fetch fetched = readRecord(opcode);
    if (fetched == Fetch::End) {
      stop(offset_, "ends at byte " + std::to_string(offset_) +
                        " after its last complete record, without DataEnd and Footer (the "
                        "recording was interrupted)");
      return false;
    }
    if (fetched == Fetch::Truncated) {
      stop(recordOffset_, "truncated at byte " + std::to_string(report_.fileBytes) + " inside " +
                              recordName(opcode) + " that starts at byte " +
                              std::to_string(recordOffset_));
      return false;
    }
    if (opcode == 0) {
      // Opcode 0 is invalid (spec "Records"): the bytes are damaged, or not where a record is.
      stop(recordOffset_, "the record at byte " + std::to_string(recordOffset_) +
                              " has the invalid opcode 0 (the file is damaged there)");
      return false;
    }
    switch (static_cast<Op>(opcode)) {
      case Op::Schema:
      case Op::Channel:
        if (!parseDefinition(opcode, record_)) {
          stop(recordOffset_,
               recordName(opcode) + " at byte " + std::to_string(recordOffset_) + " is malformed");
          return false;
        }
        break;
      case Op::Message:
        if (!fillMessage(record_, message)) {
          stop(recordOffset_, "the Message record at byte " + std::to_string(recordOffset_) +
                                  " is on a channel that no Channel record defined before it");
          return false;
        }
        return true;
      case Op::Chunk:
        if (!startChunk()) {
          return false;
        }
        break;
      case Op::DataEnd: {
        ByteReader reader(record_);
        const std::uint32_t storedCrc = reader.u32();
        if (storedCrc != 0 && storedCrc != crcBefore) {
          stop(recordOffset_, "the data section's CRC32 (stored in DataEnd " + hex32(storedCrc) +
                                  ", computed " + hex32(crcBefore) +
                                  ") does not match: bytes outside the chunks are damaged");
          return false;
        }
        readSummaryAndFooter();
        return false;
      }
      case Op::Footer:
        // A file without DataEnd (allowed by older writers): the footer still ends it.
        offset_ = recordOffset_;
        if (::fseeko(file_, static_cast<off_t>(offset_), SEEK_SET) != 0) {
          stop(offset_, std::string("cannot seek back to the Footer: ") + std::strerror(errno));
          return false;
        }
        readSummaryAndFooter();
        return false;
      default:
        break;  // MessageIndex, Attachment, Metadata, private records: not needed here
    }
  }
}

}  // namespace pipescan::record
