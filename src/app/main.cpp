// `pipescan`: the offline tool. One subcommand per job; each lives in its own *_command.cpp.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "command_line.h"
#include "pipescan/common/input_error.h"

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>&);
};

constexpr Command kCommands[] = {
    {"sim", "render a simulated pipe scan into a RUN directory", pipescan::app::runSimCommand},
    {"process", "measure a RUN directory into an OUT directory (profiles, summary)",
     pipescan::app::runProcessCommand},
    {"detect", "find the laser ring in one image (for tuning)", pipescan::app::runDetectCommand},
    {"station", "receive the daemon's ring scans over the tether into an OUT directory",
     pipescan::app::runStationCommand},
    {"devices", "list the cameras and GPIO chips (formats, controls, lines)",
     pipescan::app::runDevicesCommand},
    {"calibrate", "calibrate the rig's cameras from chessboard views into rig.yaml",
     pipescan::app::runCalibrateCommand},
};

void printUsage(std::FILE* stream) {
  std::fprintf(stream, "usage: pipescan <command> [options]   (pipescan <command> --help)\n\n");
  for (const Command& command : kCommands) {
    std::fprintf(stream, "  %-10s %s\n", command.name, command.summary);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    printUsage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    printUsage(stdout);
    return 0;
  }
  const std::vector<std::string> arguments(argv + 2, argv + argc);
  for (const Command& command : kCommands) {
    if (name != command.name) continue;
    try {
      return command.run(arguments);
    } catch (const pipescan::InputError& error) {
      std::fprintf(stderr, "error: %s\n", error.what());
      return 2;
    } catch (const std::exception& error) {
      std::fprintf(stderr, "error: pipescan %s failed: %s\n", command.name, error.what());
      return 1;
    }
  }
  std::fprintf(stderr, "error: unknown command '%s'\n\n", name.c_str());
  printUsage(stderr);
  return 2;
}
