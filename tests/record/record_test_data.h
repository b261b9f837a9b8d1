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

}  // namespace pipescan::testing
