#pragma once

#include <filesystem>
#include <string>

#include "support/temp_dir.h"

namespace pipescan::testing {

/// What a test's pipescand config holds. Plain value type.
struct DaemonTestConfig {
  std::filesystem::path replayRun;  ///< Empty: the simulated rig (defects_300); else a RUN.
  bool paced = true;                ///< Sim: 30 fps like a camera, or as fast as it goes.
  int prerender = 0;                ///< Sim: frame sets rendered at start and cycled.
  int frames = 0;                   ///< Sim: frame sets to deliver; 0 = the scenario's.
  bool recorder = true;             ///< Recording into dir/rec.
  bool backfill = true;             ///< Backfill channel on dir/backfill (needs the recorder).
  std::string extra;                ///< TOML appended as it is, right after [recorder].
};

/// Writes dir/pipescand.toml: the source, 1000 rays, the tether on IPC endpoints private to the
/// test (dir/tether, dir/control, dir/backfill) and the recorder as `options` say; returns its
/// path.
std::filesystem::path writeDaemonConfig(const TempDir& dir, const DaemonTestConfig& options);

}  // namespace pipescan::testing
