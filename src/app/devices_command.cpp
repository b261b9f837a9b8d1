// `pipescan devices`: the cameras and GPIO chips this computer has, for writing the config.
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "command_line.h"
#include "pipescan/hardware/device_report.h"
#include "pipescan/hardware/libgpiod_chip.h"
#include "pipescan/hardware/libv4l2_device.h"

namespace pipescan::app {

namespace {

constexpr const char* kUsage = R"(usage: pipescan devices [options]

Lists the V4L2 cameras (/dev/video*, with their /dev/v4l/by-id and by-path names, formats,
sizes, frame rates and controls) and the GPIO chips (/dev/gpiochip*, with each line's name and
whether it is in use), so that [cameras], [encoder] and [button] in pipescand.toml can be
written. Prefer the by-id names in the config: they survive re-plugging into another port.
Needs read/write access to the devices (groups 'video' and 'gpio').

options:
  --dev DIR   the device directory to scan (default /dev)
  --help      this text
)";

}  // namespace

int runDevicesCommand(const std::vector<std::string>& arguments) {
  const CommandLine line("devices", arguments, {"dev"}, {"help"});
  if (line.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  line.requirePositional(0, "no positional arguments");
  hardware::LibV4l2Device v4l2;
  hardware::LibgpiodChipOpener gpio;
  hardware::writeDeviceReport(std::cout, v4l2, gpio, line.valueOr("dev", "/dev"));
  std::cout.flush();
  return 0;
}

}  // namespace pipescan::app
