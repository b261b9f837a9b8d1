#pragma once

#include <filesystem>
#include <string_view>

namespace pipescan::report {

/// Writes `bytes` to `path` so that readers only ever see the old file or the complete new one:
/// the bytes go to `path` + ".tmp" in the same directory, which is then renamed over `path`.
/// Throws std::runtime_error naming the file when it cannot be written or renamed.
void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);

/// Copies `source` to `destination` the same way (temporary name, then rename).
/// Throws std::runtime_error naming the file on failure.
void copyFileAtomically(const std::filesystem::path& source,
                        const std::filesystem::path& destination);

/// The temporary name used by the two functions above: `path` + ".tmp".
std::filesystem::path temporaryPathFor(const std::filesystem::path& path);

}  // namespace pipescan::report
