#pragma once

#include <filesystem>
#include <ostream>

#include "pipescan/hardware/gpio_chip.h"
#include "pipescan/hardware/v4l2_device.h"

namespace pipescan::hardware {

/// What `pipescan devices` lists, so that an installer can write the config:
///   cameras: every /dev/video* node (natural order) with the stable names in
///     /dev/v4l/by-id and /dev/v4l/by-path that point at it, its driver, card and bus, whether
///     it can stream video capture, each format with its sizes and rates, and its controls
///     (config key, type, range, default, value, menu items);
///   GPIO: every /dev/gpiochip* with its label and lines (offset, name, consumer, used).
/// With no camera it says "no cameras found (no /dev/video* device): check the USB cable and
/// `dmesg`"; likewise for GPIO. `devDirectory` is /dev in production; tests point it at a
/// folder of stand-in files served by the emulations. Returns the number of camera nodes that
/// can capture. Not for the real-time path.
int writeDeviceReport(std::ostream& out, V4l2Device& v4l2, GpioChipOpener& gpio,
                      const std::filesystem::path& devDirectory);

}  // namespace pipescan::hardware
