#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "pipescan/common/frame_set.h"
#include "pipescan/geometry/rig.h"

namespace pipescan::testing {

/// A small but complete rig (64x48 IR, 32x24 colour, so tests stay fast) whose values have no
/// short decimal form (thirds, small rotations), with the optional laser plane and nominal
/// diameter set: a round trip through text must keep all 17 significant digits.
geometry::Rig smallRig();

/// Frame `index` of a synthetic recording on `rig`: pseudo-random pixels over the whole byte
/// range, seeded by the index (a lossy or converting codec cannot reproduce them), t_ns = 1e9 +
/// 33333333 * index, encoder counts -500 + 137 * index; with or without a colour image.
FrameSet syntheticFrame(const geometry::Rig& rig, std::int64_t index, bool withColour = true);

/// The whole text of a file.
std::string readText(const std::filesystem::path& path);
/// Replaces a file's content.
void writeText(const std::filesystem::path& path, const std::string& text);

/// The lines of a file, without their '\n'.
std::vector<std::string> readLines(const std::filesystem::path& path);
/// Writes `lines`, each followed by `lineEnd`.
void writeLines(const std::filesystem::path& path, const std::vector<std::string>& lines,
                const std::string& lineEnd = "\n");

}  // namespace pipescan::testing
