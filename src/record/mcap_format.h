#pragma once

// The MCAP wire format (https://mcap.dev/spec, major version 0) as far as pipescan writes and
// reads it: opcodes, fixed record sizes and little-endian field coding. Private to the module.

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <vector>

namespace pipescan::record::mcap {

/// 0x89 "MCAP" '0' "\r\n": the first and last 8 bytes of every MCAP file.
inline constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

/// Record opcodes (spec "Records").
enum class Op : std::uint8_t {
  Header = 0x01,
  Footer = 0x02,
  Schema = 0x03,
  Channel = 0x04,
  Message = 0x05,
  Chunk = 0x06,
  MessageIndex = 0x07,
  ChunkIndex = 0x08,
  Attachment = 0x09,
  AttachmentIndex = 0x0A,
  Statistics = 0x0B,
  Metadata = 0x0C,
  MetadataIndex = 0x0D,
  SummaryOffset = 0x0E,
  DataEnd = 0x0F,
};

/// Opcode byte plus the uint64 content length that prefix every record.
inline constexpr std::size_t kRecordPrefixBytes = 9;
/// Message record content before the payload: channel id, sequence, log time, publish time.
inline constexpr std::size_t kMessageFixedBytes = 2 + 4 + 8 + 8;
/// Chunk record content before its records, with an empty compression string: start and end
/// time, uncompressed size, CRC, compression (length 0) and the records' uint64 length.
inline constexpr std::size_t kChunkFixedBytes = 8 + 8 + 8 + 4 + 4 + 8;
/// Footer content: summary start, summary offset start, summary CRC.
inline constexpr std::size_t kFooterBytes = 8 + 8 + 4;

/// Appends little-endian fields to a byte vector (which keeps its capacity between uses).
class ByteWriter {
 public:
  explicit ByteWriter(std::vector<std::uint8_t>& out) : out_(out) {}

  void u8(std::uint8_t value) { out_.push_back(value); }
  void u16(std::uint16_t value) { little(value, 2); }
  void u32(std::uint32_t value) { little(value, 4); }
  void u64(std::uint64_t value) { little(value, 8); }
  void bytes(std::span<const std::uint8_t> data) {
    out_.insert(out_.end(), data.begin(), data.end());
  }
  /// uint32 byte length, then the bytes (MCAP String, and the Schema's data field).
  void string(std::string_view text) {
    u32(static_cast<std::uint32_t>(text.size()));
    const auto* first = reinterpret_cast<const std::uint8_t*>(text.data());
    out_.insert(out_.end(), first, first + text.size());
  }
  void lengthPrefixed32(std::span<const std::uint8_t> data) {
    u32(static_cast<std::uint32_t>(data.size()));
    bytes(data);
  }
  /// Writes the opcode and reserves the 8-byte content length (zero until endRecord() writes the
  /// real one, once the content is known); returns the position to pass to endRecord().
  std::size_t beginRecord(Op op) {
    u8(static_cast<std::uint8_t>(op));
    const std::size_t lengthAt = out_.size();
    u64(0);
    return lengthAt;
  }
  /// Fills in the content length of the record begun at `lengthAt`.
  void endRecord(std::size_t lengthAt) { patch64(lengthAt, out_.size() - lengthAt - 8); }
  void patch32(std::size_t at, std::uint32_t value) { patch(at, value, 4); }
  void patch64(std::size_t at, std::uint64_t value) { patch(at, value, 8); }
  std::size_t size() const { return out_.size(); }

 private:
  void little(std::uint64_t value, int count) {
    for (int i = 0; i < count; ++i) {
      out_.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
    }
  }
  void patch(std::size_t at, std::uint64_t value, int count) {
    for (int i = 0; i < count; ++i) {
      out_[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(value >> (8 * i));
    }
  }
  std::vector<std::uint8_t>& out_;
};

/// Reads little-endian fields from a byte range. Every read checks the bounds: a read past the
/// end returns zero/empty and sets failed(), so a parser checks once at the end of a record.
class ByteReader {
 public:
  explicit ByteReader(std::span<const std::uint8_t> data) : data_(data) {}

  std::uint8_t u8() { return static_cast<std::uint8_t>(little(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(little(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(little(4)); }
  std::uint64_t u64() { return little(8); }
  std::span<const std::uint8_t> bytes(std::uint64_t count) {
    if (!has(count)) {
      failed_ = true;
      position_ = data_.size();
      return {};
    }
    const auto result = data_.subspan(position_, static_cast<std::size_t>(count));
    position_ += static_cast<std::size_t>(count);
    return result;
  }
  std::string_view string() {
    const auto data = bytes(u32());
    return {reinterpret_cast<const char*>(data.data()), data.size()};
  }
  std::span<const std::uint8_t> rest() { return bytes(remaining()); }
  bool has(std::uint64_t count) const { return !failed_ && count <= remaining(); }
  std::size_t remaining() const { return data_.size() - position_; }
  std::size_t position() const { return position_; }
  bool failed() const { return failed_; }

 private:
  std::uint64_t little(int count) {
    const auto data = bytes(static_cast<std::uint64_t>(count));
    std::uint64_t value = 0;
    for (std::size_t i = 0; i < data.size(); ++i) {
      value |= std::uint64_t{data[i]} << (8 * i);
    }
    return value;
  }
  std::span<const std::uint8_t> data_;
  std::size_t position_ = 0;
  bool failed_ = false;
};

inline std::span<const std::uint8_t> asBytes(std::string_view text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

}  // namespace pipescan::record::mcap
