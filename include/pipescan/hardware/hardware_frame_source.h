#pragma once

#include <memory>

#include "pipescan/geometry/rig.h"
#include "pipescan/hardware/encoder_reader.h"
#include "pipescan/hardware/v4l2_frame_source.h"
#include "pipescan/source/frame_source.h"

namespace pipescan::hardware {

/// The robot's frame source: LibV4l2Device, MonotonicClock, an EncoderReader over libgpiod
/// (`encoder`, its thread started; mmPerCount is taken from the rig) and a V4l2FrameSource
/// (`cameras`), owned together; health() adds the encoder's state. Throws InputError for
/// cameras that contradict the rig. Devices are opened on the first next(); a missing device is
/// a reported, retried fault, not an exception. The daemon builds the options from its config
/// (daemon/options_from_config.h).
std::unique_ptr<source::FrameSource> makeHardwareFrameSource(const V4l2FrameSourceOptions& cameras,
                                                             EncoderReaderOptions encoder,
                                                             const geometry::Rig& rig);

}  // namespace pipescan::hardware
