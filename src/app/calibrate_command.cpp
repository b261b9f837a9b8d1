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
      "                          [--encoder-counts-per-rev N] [--wheel-circumference-mm MM]\n\n"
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
      "it)\n");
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

}  // namespace

int runCalibrateCommand(const std::vector<std::string>& arguments) {
  const CommandLine line("calibrate", arguments,
                         {"board", "square", "left", "right", "rgb", "pair", "out", "base",
                          "max-rms", "report", "encoder-counts-per-rev", "wheel-circumference-mm"},
                         {"help", "force"});
  if (line.has("help")) {
    printHelp();
    return 0;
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
  if (const auto reportFile = line.value("report")) {
    std::ofstream file(*reportFile);
    file << report;
    if (!file.flush()) throw std::runtime_error("cannot write the report to " + *reportFile);
  }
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
