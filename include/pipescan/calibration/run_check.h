#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "pipescan/calibration/laser_pairing.h"
#include "pipescan/calibration/rig_check.h"
#include "pipescan/geometry/rig.h"

namespace pipescan::calibration {

/// Options of the field check on a recording. Plain value type.
struct RunCheckOptions {
  /// At most this many frames are checked, spread evenly over the run (every Nth frame).
  int maxFrames = 60;
  LaserPairingOptions pairing;
  RigCheckOptions check;
};

/// The field check of a rig on a recording: checkRig's report and what the frames gave.
struct RunCheckResult {
  RigCheckReport report;
  std::int64_t framesInRun = 0;  ///< Rows of the run's frames.csv.
  int frameStride = 1;           ///< Every frameStride-th frame was checked.
  int framesChecked = 0;         ///< Frames read and searched for the rings.
  int framesPaired = 0;          ///< ... of which gave correspondences.
  int framesWithoutRing = 0;     ///< ... in which either image had no laser ring.
  int framesIncomplete = 0;      ///< ... in which a ring was partly missing (skipped).
};

/// Called after each checked frame: (frames checked, frames to check).
using RunCheckProgress = std::function<void(int done, int total)>;

/// Checks `rig` (RUN/rig.yaml, or another rig of the same cameras) on the laser rings of the
/// recording in `runDirectory`: reads the run (io::RunReader), pairs the rings of every
/// frameStride-th frame (LaserPairer) and runs checkRig() on all pairs together.
/// Throws InputError when the run cannot be read (naming the file and row), when `rig`'s IR
/// image size differs from the run's, or on unusable options; std::runtime_error when an
/// image cannot be decoded. Thread-compatible.
RunCheckResult checkRigOnRun(const geometry::Rig& rig, const std::filesystem::path& runDirectory,
                             const RunCheckOptions& options = {},
                             const RunCheckProgress& progress = {});

/// The report for the user: the frames line, then formatRigCheckReport(), plus what to do when
/// the check is inconclusive for lack of frames with a ring.
std::string formatRunCheckReport(const RunCheckResult& result);

/// The exit status of `pipescan calibrate --check`: 0 holds, 1 fails, 3 inconclusive.
int exitStatus(RigVerdict verdict);

}  // namespace pipescan::calibration
