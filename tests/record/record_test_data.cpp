#include "record/record_test_data.h"

#include <fstream>
#include <iterator>
#include <stdexcept>

#include "pipescan/record/crc32.h"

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

}  // namespace pipescan::testing
