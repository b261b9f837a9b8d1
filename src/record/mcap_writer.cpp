#include "pipescan/record/mcap_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "record/mcap_format.h"

namespace pipescan::record {
namespace {

using mcap::ByteWriter;
using mcap::Op;

// The open chunk's record prefix and fixed fields, reserved at the front of the chunk buffer.
constexpr std::size_t kChunkHeadBytes = mcap::kRecordPrefixBytes + mcap::kChunkFixedBytes;
// Upper bounds of the summary records' sizes beyond their strings, for closingBytesBound().
constexpr std::uint64_t kChunkIndexFixedBytes = mcap::kRecordPrefixBytes + 8 * 4 + 4 + 8 + 4 + 16;
constexpr std::uint64_t kMapEntryBytes = 2 + 8;
constexpr std::uint64_t kTailFixedBytes = (mcap::kRecordPrefixBytes + 4)         // DataEnd
                                          + (mcap::kRecordPrefixBytes + 46)      // Statistics
                                          + 4 * (mcap::kRecordPrefixBytes + 17)  // SummaryOffset
                                          + (mcap::kRecordPrefixBytes + mcap::kFooterBytes) +
                                          mcap::kMagic.size();

std::string systemError(const std::string& what, const std::filesystem::path& path) {
  return what + " " + path.string() + ": " + std::strerror(errno);
}

}  // namespace

McapWriter::McapWriter(McapWriterOptions options) : options_(std::move(options)) {}

McapWriter::~McapWriter() {
  (void)close();
}

void McapWriter::resetFileState() {
  path_.clear();
  fd_ = -1;
  failed_ = false;
  error_.clear();
  fileBytes_ = 0;
  fileCrc_ = Crc32{};
  schemas_.clear();
  channels_.clear();
  chunkIndexes_.clear();
  messageCount_ = 0;
  messageStartNs_ = 0;
  messageEndNs_ = 0;
  chunk_.clear();
  chunk_.resize(kChunkHeadBytes);
  chunkMessages_ = 0;
  chunkStartNs_ = 0;
  chunkEndNs_ = 0;
  chunkChannels_.clear();
}

bool McapWriter::fail(std::string message) {
  failed_ = true;
  error_ = std::move(message);
  return false;
}

bool McapWriter::open(const std::filesystem::path& path) {
  if (isOpen()) {
    (void)close();
  }
  resetFileState();
  if (options_.chunkBytes == 0) {
    return fail("McapWriter: chunkBytes is 0; give the chunk size in bytes (e.g. 262144)");
  }
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    return fail(systemError("cannot create", path) +
                "; check that the directory exists, is writable and the file is not there yet");
  }
  fd_ = fd;
  path_ = path;
  chunk_.reserve(static_cast<std::size_t>(options_.chunkBytes) + 64 * 1024);

  std::vector<std::uint8_t> head;
  ByteWriter out(head);
  out.bytes(mcap::kMagic);
  const std::size_t header = out.beginRecord(Op::Header);
  out.string(options_.profile);
  out.string(options_.library);
  out.endRecord(header);
  if (!writeAll(head)) {
    return false;
  }
  if (options_.syncEveryChunk) {
    // The new directory entry must survive a power loss too, or the synced chunks are orphaned.
    const int directory = ::open(path.parent_path().empty() ? "." : path.parent_path().c_str(),
                                 O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (directory >= 0) {
      (void)::fsync(directory);
      ::close(directory);
    }
  }
  return true;
}

bool McapWriter::writeAll(std::span<const std::uint8_t> bytes) {
  if (failed_ || fd_ < 0) {
    return false;
  }
  fileCrc_.update(bytes);
  const std::uint8_t* data = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t written = ::write(fd_, data, left);
    if (written < 0) {
      if (errno == EINTR) {
        continue;
      }
      return fail(systemError("cannot write", path_));
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
  fileBytes_ += bytes.size();
  return true;
}

void McapWriter::appendSchemaRecord(std::vector<std::uint8_t>& buffer, std::uint16_t id) const {
  const Schema& schema = schemas_[id - 1u];
  ByteWriter out(buffer);
  const std::size_t record = out.beginRecord(Op::Schema);
  out.u16(id);
  out.string(schema.name);
  out.string(schema.encoding);
  out.lengthPrefixed32(schema.data);
  out.endRecord(record);
}

void McapWriter::appendChannelRecord(std::vector<std::uint8_t>& buffer, std::uint16_t id) const {
  const Channel& channel = channels_[id - 1u];
  ByteWriter out(buffer);
  const std::size_t record = out.beginRecord(Op::Channel);
  out.u16(id);
  out.u16(channel.schemaId);
  out.string(channel.topic);
  out.string(channel.messageEncoding);
  out.u32(0);  // metadata: empty map
  out.endRecord(record);
}

std::uint16_t McapWriter::addSchema(std::string_view name, std::string_view encoding,
                                    std::span<const std::uint8_t> data) {
  if (failed_ || !isOpen()) {
    return 0;
  }
  if (schemas_.size() >= 0xFFFFu) {
    (void)fail("McapWriter: more than 65535 schemas in " + path_.string());
    return 0;
  }
  schemas_.push_back({std::string(name), std::string(encoding), {data.begin(), data.end()}});
  const auto id = static_cast<std::uint16_t>(schemas_.size());
  std::vector<std::uint8_t> record;
  appendSchemaRecord(record, id);
  // Written outside the open chunk, hence before it in the file: the chunk's messages may use it.
  return writeAll(record) ? id : 0;
}

std::uint16_t McapWriter::addChannel(std::uint16_t schemaId, std::string_view topic,
                                     std::string_view messageEncoding) {
  if (failed_ || !isOpen()) {
    return 0;
  }
  if (schemaId > schemas_.size()) {
    error_ = "McapWriter: schema id " + std::to_string(schemaId) + " for topic '" +
             std::string(topic) + "' was not added to " + path_.string();
    return 0;
  }
  if (channels_.size() >= 0xFFFFu) {
    (void)fail("McapWriter: more than 65535 channels in " + path_.string());
    return 0;
  }
  Channel channel;
  channel.schemaId = schemaId;
  channel.topic = topic;
  channel.messageEncoding = messageEncoding;
  channels_.push_back(std::move(channel));
  const auto id = static_cast<std::uint16_t>(channels_.size());
  std::vector<std::uint8_t> record;
  appendChannelRecord(record, id);
  return writeAll(record) ? id : 0;
}

bool McapWriter::write(std::uint16_t channelId, std::uint32_t sequence, std::uint64_t logTimeNs,
                       std::uint64_t publishTimeNs, std::span<const std::uint8_t> payload) {
  if (failed_ || !isOpen()) {
    return false;
  }
  if (channelId == 0 || channelId > channels_.size()) {
    error_ = "McapWriter: channel id " + std::to_string(channelId) + " was not added to " +
             path_.string();
    return false;
  }
  Channel& channel = channels_[channelId - 1u];
  if (channel.chunkEntries.empty()) {
    chunkChannels_.push_back(channelId);
  }
  channel.chunkEntries.emplace_back(logTimeNs, chunk_.size() - kChunkHeadBytes);
  ++channel.messageCount;

  ByteWriter out(chunk_);
  out.u8(static_cast<std::uint8_t>(Op::Message));
  out.u64(mcap::kMessageFixedBytes + payload.size());
  out.u16(channelId);
  out.u32(sequence);
  out.u64(logTimeNs);
  out.u64(publishTimeNs);
  out.bytes(payload);

  if (chunkMessages_ == 0) {
    chunkStartNs_ = chunkEndNs_ = logTimeNs;
  } else {
    chunkStartNs_ = std::min(chunkStartNs_, logTimeNs);
    chunkEndNs_ = std::max(chunkEndNs_, logTimeNs);
  }
  if (messageCount_ == 0) {
    messageStartNs_ = messageEndNs_ = logTimeNs;
  } else {
    messageStartNs_ = std::min(messageStartNs_, logTimeNs);
    messageEndNs_ = std::max(messageEndNs_, logTimeNs);
  }
  ++chunkMessages_;
  ++messageCount_;

  const bool full = chunk_.size() - kChunkHeadBytes >= options_.chunkBytes;
  const bool old =
      options_.chunkMaxAgeNs > 0 && chunkEndNs_ - chunkStartNs_ >= options_.chunkMaxAgeNs;
  return (full || old) ? writeChunk() : true;
}

bool McapWriter::writeChunk() {
  if (chunkMessages_ == 0) {
    return !failed_;
  }
  const std::uint64_t recordsBytes = chunk_.size() - kChunkHeadBytes;
  const std::span<const std::uint8_t> records(chunk_.data() + kChunkHeadBytes,
                                              static_cast<std::size_t>(recordsBytes));
  ByteWriter out(chunk_);
  std::size_t at = 0;
  chunk_[at++] = static_cast<std::uint8_t>(Op::Chunk);
  out.patch64(at, mcap::kChunkFixedBytes + recordsBytes);
  out.patch64(at += 8, chunkStartNs_);
  out.patch64(at += 8, chunkEndNs_);
  out.patch64(at += 8, recordsBytes);
  out.patch32(at += 8, Crc32::of(records));
  out.patch32(at += 4, 0);  // compression: "" (none)
  out.patch64(at += 4, recordsBytes);

  ChunkIndex index;
  index.startNs = chunkStartNs_;
  index.endNs = chunkEndNs_;
  index.offset = fileBytes_;
  index.length = chunk_.size();
  index.recordsBytes = recordsBytes;
  index.messageIndexOffsets.reserve(chunkChannels_.size());
  // The MessageIndex records follow the chunk in the same buffer, hence the same write().
  for (const std::uint16_t channelId : chunkChannels_) {
    Channel& channel = channels_[channelId - 1u];
    index.messageIndexOffsets.emplace_back(channelId, fileBytes_ + chunk_.size());
    const std::size_t record = out.beginRecord(Op::MessageIndex);
    out.u16(channelId);
    out.u32(static_cast<std::uint32_t>(channel.chunkEntries.size() * 16));
    for (const auto& [logTimeNs, offset] : channel.chunkEntries) {
      out.u64(logTimeNs);
      out.u64(offset);
    }
    out.endRecord(record);
    channel.chunkEntries.clear();
  }
  index.messageIndexLength = chunk_.size() - index.length;
  chunkIndexes_.push_back(std::move(index));

  const bool written = writeAll(chunk_);
  chunk_.resize(kChunkHeadBytes);
  chunkMessages_ = 0;
  chunkChannels_.clear();
  if (!written) {
    return false;
  }
  if (options_.syncEveryChunk && ::fdatasync(fd_) != 0) {
    return fail(systemError("cannot sync", path_));
  }
  return true;
}

bool McapWriter::flush() {
  if (failed_ || !isOpen()) {
    return false;
  }
  return writeChunk();
}

std::uint64_t McapWriter::pendingBytes() const {
  return chunk_.size() > kChunkHeadBytes ? chunk_.size() : 0;
}

std::uint64_t McapWriter::closingBytesBound() const {
  std::uint64_t bytes = pendingBytes() + kTailFixedBytes;
  // The open chunk's MessageIndex records and ChunkIndex.
  bytes += chunkMessages_ * 16 + chunkChannels_.size() * (mcap::kRecordPrefixBytes + 6);
  bytes += (chunkIndexes_.size() + 1) * (kChunkIndexFixedBytes + channels_.size() * kMapEntryBytes);
  for (const Schema& schema : schemas_) {
    bytes += mcap::kRecordPrefixBytes + 14 + schema.name.size() + schema.encoding.size() +
             schema.data.size();
  }
  for (const Channel& channel : channels_) {
    bytes += mcap::kRecordPrefixBytes + 16 + channel.topic.size() + channel.messageEncoding.size() +
             kMapEntryBytes;
  }
  return bytes;
}

bool McapWriter::close() {
  if (fd_ < 0) {
    return true;
  }
  bool ok = !failed_ && writeChunk();
  if (ok) {
    std::vector<std::uint8_t> tail;
    ByteWriter out(tail);
    const std::size_t dataEnd = out.beginRecord(Op::DataEnd);
    out.u32(fileCrc_.value());
    out.endRecord(dataEnd);

    const std::uint64_t summaryStart = fileBytes_ + tail.size();
    struct Group {
      Op op;
      std::uint64_t start;
      std::uint64_t length;
    };
    std::vector<Group> groups;
    const auto group = [&](Op op, auto&& writeRecords) {
      const std::size_t begin = tail.size();
      writeRecords();
      if (tail.size() > begin) {
        groups.push_back({op, fileBytes_ + begin, tail.size() - begin});
      }
    };
    group(Op::Schema, [&] {
      for (std::size_t id = 1; id <= schemas_.size(); ++id) {
        appendSchemaRecord(tail, static_cast<std::uint16_t>(id));
      }
    });
    group(Op::Channel, [&] {
      for (std::size_t id = 1; id <= channels_.size(); ++id) {
        appendChannelRecord(tail, static_cast<std::uint16_t>(id));
      }
    });
    group(Op::Statistics, [&] {
      const std::size_t record = out.beginRecord(Op::Statistics);
      out.u64(messageCount_);
      out.u16(static_cast<std::uint16_t>(schemas_.size()));
      out.u32(static_cast<std::uint32_t>(channels_.size()));
      out.u32(0);  // attachments
      out.u32(0);  // metadata
      out.u32(static_cast<std::uint32_t>(chunkIndexes_.size()));
      out.u64(messageStartNs_);
      out.u64(messageEndNs_);
      std::uint32_t counted = 0;
      for (const Channel& channel : channels_) {
        counted += channel.messageCount > 0 ? 1u : 0u;
      }
      out.u32(counted * static_cast<std::uint32_t>(kMapEntryBytes));
      for (std::size_t id = 1; id <= channels_.size(); ++id) {
        if (channels_[id - 1].messageCount > 0) {
          out.u16(static_cast<std::uint16_t>(id));
          out.u64(channels_[id - 1].messageCount);
        }
      }
      out.endRecord(record);
    });
    group(Op::ChunkIndex, [&] {
      for (const ChunkIndex& index : chunkIndexes_) {
        const std::size_t record = out.beginRecord(Op::ChunkIndex);
        out.u64(index.startNs);
        out.u64(index.endNs);
        out.u64(index.offset);
        out.u64(index.length);
        out.u32(static_cast<std::uint32_t>(index.messageIndexOffsets.size() * kMapEntryBytes));
        for (const auto& [channelId, offset] : index.messageIndexOffsets) {
          out.u16(channelId);
          out.u64(offset);
        }
        out.u64(index.messageIndexLength);
        out.string("");
        out.u64(index.recordsBytes);  // compressed size: no compression
        out.u64(index.recordsBytes);
        out.endRecord(record);
      }
    });
    const std::uint64_t summaryOffsetStart = fileBytes_ + tail.size();
    for (const Group& summaryGroup : groups) {
      const std::size_t record = out.beginRecord(Op::SummaryOffset);
      out.u8(static_cast<std::uint8_t>(summaryGroup.op));
      out.u64(summaryGroup.start);
      out.u64(summaryGroup.length);
      out.endRecord(record);
    }
    out.u8(static_cast<std::uint8_t>(Op::Footer));
    out.u64(mcap::kFooterBytes);
    out.u64(summaryStart);
    out.u64(summaryOffsetStart);
    const std::size_t summaryFrom = static_cast<std::size_t>(summaryStart - fileBytes_);
    out.u32(Crc32::of(std::span<const std::uint8_t>(tail).subspan(summaryFrom)));
    out.bytes(mcap::kMagic);
    ok = writeAll(tail) && (!options_.syncEveryChunk || ::fdatasync(fd_) == 0 ||
                            fail(systemError("cannot sync", path_)));
  }
  if (::close(fd_) != 0 && ok) {
    ok = fail(systemError("cannot close", path_));
  }
  fd_ = -1;
  return ok;
}

}  // namespace pipescan::record
