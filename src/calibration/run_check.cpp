#include "pipescan/calibration/run_check.h"

#include <algorithm>
#include <vector>

#include "pipescan/common/input_error.h"
#include "pipescan/io/run_reader.h"
#include "text_format.h"

namespace pipescan::calibration {

namespace {

std::string sizeText(const geometry::CameraModel& camera) {
  return std::to_string(camera.widthPx) + " x " + std::to_string(camera.heightPx);
}

}  // namespace

RunCheckResult checkRigOnRun(const geometry::Rig& rig, const std::filesystem::path& runDirectory,
                             const RunCheckOptions& options, const RunCheckProgress& progress) {
  if (options.maxFrames < 1) {
    throw InputError("rig check: the frame budget must be at least 1 (got " +
                     std::to_string(options.maxFrames) + ")");
  }
  io::RunReader reader(runDirectory);
  const auto checkSize = [&](const geometry::CameraModel& camera,
                             const geometry::CameraModel& runCamera, const char* name) {
    if (camera.widthPx != runCamera.widthPx || camera.heightPx != runCamera.heightPx) {
      throw InputError(std::string("rig check: the rig's ") + name + " camera is " +
                       sizeText(camera) + " px but the run " + runDirectory.string() +
                       " recorded " + sizeText(runCamera) +
                       " px: give the rig of the cameras that recorded it");
    }
  };
  checkSize(rig.left, reader.rig().left, "left");
  checkSize(rig.right, reader.rig().right, "right");

  RunCheckResult result;
  result.framesInRun = reader.frameCount();
  result.frameStride = static_cast<int>(
      std::max<std::int64_t>(1, (result.framesInRun + options.maxFrames - 1) / options.maxFrames));
  const int toCheck = static_cast<int>(std::min<std::int64_t>(
      options.maxFrames, (result.framesInRun + result.frameStride - 1) / result.frameStride));

  LaserPairer pairer(rig, options.pairing);
  std::vector<LaserCorrespondence> pairs;
  std::int64_t row = 0;
  while (const auto frame = reader.next()) {
    if (row++ % result.frameStride != 0 || result.framesChecked >= toCheck) continue;
    ++result.framesChecked;
    switch (pairer.pairFrame(frame->left, frame->right, pairs)) {
      case FramePairingResult::Paired:
        ++result.framesPaired;
        break;
      case FramePairingResult::NoRing:
        ++result.framesWithoutRing;
        break;
      case FramePairingResult::RingIncomplete:
        ++result.framesIncomplete;
        break;
    }
    if (progress) progress(result.framesChecked, toCheck);
  }
  result.report = checkRig(rig, pairs, options.check);
  if (result.report.verdict == RigVerdict::Inconclusive && result.framesPaired < toCheck) {
    result.report.findings.push_back(formatText(
        "%d of %d checked frames had a complete laser ring in both images (%d without a ring, "
        "%d partly hidden): check a recording with the laser on and the ring unobstructed",
        result.framesPaired, result.framesChecked, result.framesWithoutRing,
        result.framesIncomplete));
  }
  return result;
}

std::string formatRunCheckReport(const RunCheckResult& result) {
  std::string text = formatText(
      "frames: %lld in the run, every %d checked: %d checked, %d paired, %d without a ring, %d "
      "with a partly hidden ring\n",
      static_cast<long long>(result.framesInRun), result.frameStride, result.framesChecked,
      result.framesPaired, result.framesWithoutRing, result.framesIncomplete);
  return text + formatRigCheckReport(result.report);
}

int exitStatus(RigVerdict verdict) {
  switch (verdict) {
    case RigVerdict::Holds:
      return 0;
    case RigVerdict::Fails:
      return 1;
    case RigVerdict::Inconclusive:
      return 3;
  }
  return 3;
}

}  // namespace pipescan::calibration
