#pragma once

#include <cstdint>
#include <span>

namespace pipescan::record {

/// Running CRC-32 with the IEEE 802.3 / zlib polynomial (reflected 0xEDB88320, initial value and
/// final XOR 0xFFFFFFFF): the checksum MCAP uses for chunks, the data section and the summary.
/// `Crc32{}.update("123456789").value() == 0xCBF43926`. Table-driven (slicing by 8, about 1 GB/s).
/// A value type: thread-compatible, no allocation.
class Crc32 {
 public:
  /// Feeds `bytes` into the checksum; may be called any number of times.
  Crc32& update(std::span<const std::uint8_t> bytes);

  /// The checksum of every byte fed so far (the CRC of nothing is 0).
  std::uint32_t value() const { return ~state_; }

  /// One-shot checksum of `bytes`.
  static std::uint32_t of(std::span<const std::uint8_t> bytes) {
    return Crc32{}.update(bytes).value();
  }

 private:
  std::uint32_t state_ = 0xFFFFFFFFu;
};

}  // namespace pipescan::record
