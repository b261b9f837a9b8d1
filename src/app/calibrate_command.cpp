// `pipescan calibrate`: chessboard views of the rig's cameras -> rig.yaml (docs/calibration.md).
// Thin: find the images, detect, calibrate, report, and write the rig unless it is refused.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "command_line.h"
#include "pipescan/calibration/board_detector.h"
#include "pipescan/calibration/calibration_report.h"
#include "pipescan/calibration/chessboard.h"
#include "pipescan/calibration/image_set.h"
#include "pipescan/calibration/rig_calibration.h"
#include "pipescan/calibration/run_check.h"
#include "pipescan/common/input_error.h"
#include "pipescan/io/rig_file.h"
#include "progress_line.h"

namespace pipescan::app {

namespace {

void printHelp() {
  std::printf(
      "usage: pipescan calibrate --board COLSxROWS --square MM [DIR]\n"
      "                          [--left SPEC] [--right SPEC] [--rgb SPEC] [--pair name|index]\n"
      "                          [--out RIG] [--base RIG] [--max-rms PX] [--report FILE] "
      "[--force]\n"
      "                          [--encoder-counts-per-rev N] [--wheel-circumference-mm MM]\n"
      "       pipescan calibrate --check RUN [--rig RIG] [--frames N] [--report FILE]\n\n"
      "Calibrates the IR cameras, the IR pair (R, T), and the colour camera and its pose (R3, T3)\n"
      "from views of a printed chessboard, prints a report and writes rig.yaml (FORMAT.md).\n\n"
      "  --board COLSxROWS   the board's inner corners, e.g. 9x6 for 10 x 7 squares (COLS + ROWS\n"
      "                      must be odd)\n"
      "  --square MM         side of one square, mm (measure the print)\n"
      "  DIR                 a folder with left/, right/ and optionally rgb/ image folders\n"
      "  --left/--right/--rgb SPEC\n"
      "                      a camera's images: a folder, a glob ('shots/l_*.png') or one file\n"
      "  --pair name|index   match the cameras' files by the number in their names (default) or\n"
      "                      by their order\n"
      "  --out RIG           the rig.yaml to write (default: DIR/rig.yaml, or ./rig.yaml)\n"
      "  --base RIG          the rig whose other keys (encoder, laser plane, nominal diameter;\n"
      "                      the colour camera when no --rgb) to keep (default: --out if it "
      "exists)\n"
      "  --max-rms PX        refuse a camera or pair whose RMS reprojection error exceeds PX "
      "(1.0)\n"
      "  --report FILE       also write the report to FILE\n"
      "  --force             write the rig even when the report refuses it\n"
      "  --encoder-counts-per-rev N, --wheel-circumference-mm MM\n"
      "                      the odometry, when there is no rig to keep it from (or to change "
      "it)\n\n"
      "Field check (--check): whether a rig still describes the IR pair, from the laser ring of a\n"
      "recording: row error after rectification, the laser plane and its residual, and the\n"
      "rig's stored laser plane. Exit status 0: the rig holds; 1: it fails (recalibrate);\n"
      "3: inconclusive (too few usable frames or points); 2: bad input.\n"
      "  --check RUN         the recording (a RUN directory) to check on\n"
      "  --rig RIG           the rig to check (default: RUN/rig.yaml)\n"
      "  --frames N          check at most N frames spread over the run (default 60)\n"
      "  --report FILE       also write the report to FILE\n");
}

// A camera's image spec: the option, else DIR/<name> when that folder exists.
std::optional<std::string> imageSpec(const CommandLine& line, const std::string& option,
                                     const std::optional<std::filesystem::path>& directory) {
  if (auto spec = line.value(option)) return spec;
  if (directory && std::filesystem::is_directory(*directory / option)) {
    return (*directory / option).string();
  }
  return std::nullopt;
}

void writeReport(const CommandLine& line, const std::string& report) {
  if (const auto reportFile = line.value("report")) {
    std::ofstream file(*reportFile);
    file << report;
    if (!file.flush()) throw std::runtime_error("cannot write the report to " + *reportFile);
  }
}

// `pipescan calibrate --check RUN`: the field check of a rig on a recording.
int runCheck(const CommandLine& line) {
  for (const char* option : {"board", "square", "left", "right", "rgb", "pair", "out", "base",
                             "max-rms", "encoder-counts-per-rev", "wheel-circumference-mm"}) {
    if (line.value(option)) {
      throw InputError(std::string("pipescan calibrate --check: --") + option +
                       " belongs to a calibration, not to the check (see --help)");
    }
  }
  if (!line.positional().empty() || line.has("force")) {
    throw InputError(
        "pipescan calibrate --check RUN takes no image folder and no --force (see --help)");
  }
  const std::filesystem::path run = *line.value("check");
  if (!std::filesystem::is_directory(run)) {
    throw InputError("pipescan calibrate --check: " + run.string() +
                     " is not a RUN directory (a folder with rig.yaml and frames.csv)");
  }
  const std::filesystem::path rigPath = line.valueOr("rig", (run / "rig.yaml").string());
  const geometry::Rig rig = io::loadRig(rigPath);
  calibration::RunCheckOptions options;
  options.maxFrames = static_cast<int>(line.intValue("frames", options.maxFrames, 1, 100000));

  std::optional<ProgressLine> progress;  // made at the first frame, when the count is known
  const calibration::RunCheckResult result =
      calibration::checkRigOnRun(rig, run, options, [&](int done, int total) {
        if (!progress) progress.emplace("calibrate --check: pairing the laser rings", total);
        progress->update(done, "frames");
      });
  if (progress) progress->finish();
  const std::string report = "rig: " + rigPath.string() + "\nrun: " + run.string() + "\n" +
                             calibration::formatRunCheckReport(result);
  std::fputs(report.c_str(), stdout);
  writeReport(line, report);
  return calibration::exitStatus(result.report.verdict);
}

}  // namespace

int runCalibrateCommand(const std::vector<std::string>& arguments) {
  const CommandLine line(
      "calibrate", arguments,
      {"board", "square", "left", "right", "rgb", "pair", "out", "base", "max-rms", "report",
       "encoder-counts-per-rev", "wheel-circumference-mm", "check", "rig", "frames"},
      {"help", "force"});
  if (line.has("help")) {
    printHelp();
    return 0;
  }
  if (line.value("check")) return runCheck(line);
  for (const char* option : {"rig", "frames"}) {
    if (line.value(option)) {
      throw InputError(std::string("pipescan calibrate: --") + option +
                       " belongs to the field check --check RUN (see --help)");
    }
  }
  if (line.positional().size() > 1) line.requirePositional(1, "at most one image folder DIR");
  const auto boardSize = line.value("board");
  if (!boardSize || !line.value("square")) {
    throw InputError(
        "pipescan calibrate: --board COLSxROWS and --square MM are required (see "
        "--help)");
  }
  const calibration::Chessboard board =
      calibration::Chessboard::parse(*boardSize, line.doubleValue("square", 0.0, 0.01, 10000.0));
  std::optional<std::filesystem::path> directory;
  if (!line.positional().empty()) directory = line.positional().front();
  const auto left = imageSpec(line, "left", directory);
  const auto right = imageSpec(line, "right", directory);
  const auto rgb = imageSpec(line, "rgb", directory);
  if (!left || !right) {
    throw InputError(
        "pipescan calibrate: images of both IR cameras are needed: --left and "
        "--right, or a folder DIR holding left/ and right/");
  }
  const auto files = calibration::matchCaptures(
      calibration::listImages(*left, "left"), calibration::listImages(*right, "right"),
      rgb ? calibration::listImages(*rgb, "rgb") : std::vector<std::filesystem::path>{},
      calibration::parsePairingMode(line.valueOr("pair", "name")));

  const std::filesystem::path out =
      line.valueOr("out", directory ? (*directory / "rig.yaml").string() : "rig.yaml");
  std::optional<std::filesystem::path> basePath;
  if (const auto base = line.value("base")) {
    basePath = *base;
  } else if (std::filesystem::exists(out)) {
    basePath = out;
  }
  std::optional<geometry::Rig> base;
  if (basePath) base = io::loadRig(*basePath);
  // What the calibration does not measure comes from the base rig or the command line; check
  // that before the (long) detection.
  const bool odometryGiven =
      line.value("encoder-counts-per-rev") || line.value("wheel-circumference-mm");
  if (!base && (!line.value("encoder-counts-per-rev") || !line.value("wheel-circumference-mm"))) {
    throw InputError("pipescan calibrate: there is no rig.yaml at " + out.string() +
                     " (or --base) to keep the odometry from: give --encoder-counts-per-rev N "
                     "and --wheel-circumference-mm MM");
  }
  if (!base && !rgb) {
    throw InputError(
        "pipescan calibrate: no colour images (--rgb, or DIR/rgb) and no rig.yaml "
        "(--base) to keep the colour camera from");
  }
  geometry::Rig rig = base.value_or(geometry::Rig{});
  if (odometryGiven || !base) {
    rig.encoderCountsPerRev = static_cast<int>(
        line.intValue("encoder-counts-per-rev", rig.encoderCountsPerRev, 1, 1000000000));
    rig.wheelCircumferenceMm =
        line.doubleValue("wheel-circumference-mm", rig.wheelCircumferenceMm, 1.0, 100000.0);
  }

  ProgressLine progress("calibrate: detecting the board", static_cast<std::int64_t>(files.size()));
  const auto detections = calibration::detectCaptures(
      files, calibration::BoardDetector(board), [&](std::size_t done, std::size_t) {
        progress.update(static_cast<std::int64_t>(done), "captures");
      });
  progress.finish();

  calibration::RigCalibrationOptions options;
  options.maxRmsPx = line.doubleValue("max-rms", options.maxRmsPx, 0.01, 100.0);
  if (base) options.expectedBaselineMm = base->baselineMm();
  const calibration::RigCalibration result = calibration::calibrateRig(detections, board, options);
  const std::string report = calibration::formatCalibrationReport(result);
  std::fputs(report.c_str(), stdout);
  writeReport(line, report);
  if (!result.acceptable() && !line.has("force")) {
    std::fprintf(stderr,
                 "pipescan calibrate: %s not written: the calibration is refused (REFUSED above; "
                 "--force writes it anyway)\n",
                 out.string().c_str());
    return 1;
  }

  if (!base && !(result.rgb && result.rgbPose)) {
    throw InputError(
        "pipescan calibrate: the colour camera could not be calibrated (see the "
        "report) and there is no rig.yaml (--base) to keep it from");
  }
  io::saveRig(result.apply(rig), out);
  if (base) {
    std::printf("kept from %s:%s%s%s%s\n", basePath->string().c_str(),
                odometryGiven ? "" : " the odometry", rig.laserPlane ? " the laser plane" : "",
                rig.nominalDiameterMm ? " the nominal diameter" : "",
                result.rgb && result.rgbPose ? "" : " the colour camera (M3 D3 R3 T3)");
  }
  std::printf("rig written to %s%s\n", out.string().c_str(),
              result.acceptable() ? "" : " (refused, written because of --force)");
  return 0;
}

}  // namespace pipescan::app
