#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pipescan/pipeline/thread_placement.h"

namespace pipescan::pipeline {

/// The pipeline's stages, in data-flow order (the order of kStages and of every per-stage list:
/// snapshots, status messages, the supervisor's registration).
enum class StageId : std::uint8_t { Capture, Stereo, Fusion, Publish };

/// One stage of the thread table: one thread, one job, one heartbeat.
struct StageInfo {
  StageId id;
  /// Its name everywhere a person or a test sees it: status messages (wire StageStatus.name),
  /// the supervisor's heartbeats and stall messages, PIPESCAN_FAULT_STALL, logs.
  const char* name;
  /// Its placement table in pipescand.toml: [threads.<configKey>] (config/README.md).
  const char* configKey;
  /// The thread's name for top and ps (at most 15 characters).
  const char* threadName;
  /// Its placement in PipelineOptions::threads (the daemon's edge fills it from
  /// [threads.<configKey>]).
  ThreadPlacement StagePlacements::*placement;
  /// Its job and its input, in a few words (the start-up log, docs/architecture.md).
  const char* role;
};

/// Threads that help one stage with its items (the stereo workers): one row for all of them.
struct HelperThreadsInfo {
  StageId stage;           ///< The stage they help; they beat no heartbeat of their own.
  const char* name;        ///< In the start-up table, with the worker number ("stereo-w0").
  const char* configKey;   ///< [threads.<configKey>]: one placement for all of them.
  const char* threadName;  ///< With the worker number appended, at most 15 characters.
  ThreadPlacement StagePlacements::*placement;
  const char* role;
};

/// The thread table (PX4 style): every thread of the pipeline, what it does and where its
/// placement comes from. Nothing else spells a stage's name.
inline constexpr std::array<StageInfo, 4> kStages{{
    {StageId::Capture, "capture", "capture", "ps-capture", &StagePlacements::capture,
     "reads the source into free frame slots; drops by pipeline.drop when stereo lags"},
    {StageId::Stereo, "stereo", "stereo", "ps-stereo", &StagePlacements::stereo,
     "stripes, rectification, row stereo and triangulation of each frame set from capture"},
    {StageId::Fusion, "fusion", "fusion", "ps-fusion", &StagePlacements::fusion,
     "laser plane, fusion, cross-section and colour of each stereo frame into a ring"},
    {StageId::Publish, "publish", "publish", "ps-publish", &StagePlacements::publish,
     "hands each ring to the sink (tether, recorder) and ticks it for status"},
}};

/// The stereo stage's helpers (pipeline.stereo_workers of them).
inline constexpr HelperThreadsInfo kStereoWorkers{
    StageId::Stereo,
    "stereo-w",
    "stereo_worker",
    "ps-stereo-w",
    &StagePlacements::stereoWorker,
    "worker 0 tracks the right image while stereo tracks the left; all share the rays"};

inline constexpr std::size_t kStageCount = kStages.size();

/// The table row of `id`.
constexpr const StageInfo& stageInfo(StageId id) {
  return kStages[static_cast<std::size_t>(id)];
}
/// The name of `id` (static storage, NUL-terminated).
constexpr const char* stageName(StageId id) {
  return stageInfo(id).name;
}
/// The stage named `name`, if any.
std::optional<StageId> findStage(std::string_view name);
/// Every stage's name in table order (for checks of user input that names a stage).
std::vector<std::string> stageNames();

namespace detail {

constexpr bool sameText(const char* a, const char* b) {
  while (*a != '\0' && *a == *b) {
    ++a;
    ++b;
  }
  return *a == *b;
}

constexpr std::size_t textLength(const char* text) {
  std::size_t length = 0;
  while (text[length] != '\0') ++length;
  return length;
}

constexpr bool tableIsConsistent() {
  for (std::size_t i = 0; i < kStages.size(); ++i) {
    if (static_cast<std::size_t>(kStages[i].id) != i) return false;
    if (textLength(kStages[i].threadName) > 15) return false;
    for (std::size_t j = i + 1; j < kStages.size(); ++j) {
      if (sameText(kStages[i].name, kStages[j].name) ||
          sameText(kStages[i].configKey, kStages[j].configKey) ||
          sameText(kStages[i].threadName, kStages[j].threadName)) {
        return false;
      }
    }
    if (sameText(kStages[i].configKey, kStereoWorkers.configKey)) return false;
  }
  // Room for the worker number (0..3) within the 15 characters of a thread name.
  return textLength(kStereoWorkers.threadName) + 1 <= 15;
}

}  // namespace detail

static_assert(detail::tableIsConsistent(),
              "kStages: ids in order, names, config keys and thread names unique, thread names "
              "at most 15 characters");

}  // namespace pipescan::pipeline
