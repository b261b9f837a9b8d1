#pragma once

#include <memory>

#include "pipescan/config/daemon_config.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/source/frame_source.h"

namespace pipescan::hardware {

/// The robot's frame source as the daemon builds it from its config ([source] kind = "v4l2"):
/// LibV4l2Device, MonotonicClock, an EncoderReader over libgpiod ([encoder], its thread
/// started) and a V4l2FrameSource ([cameras]), owned together; health() adds the encoder's
/// state. Throws InputError for cameras that contradict the rig. Devices are opened on the
/// first next(); a missing device is a reported, retried fault, not an exception.
std::unique_ptr<source::FrameSource> makeHardwareFrameSource(const config::DaemonConfig& config,
                                                             const geometry::Rig& rig);

}  // namespace pipescan::hardware
