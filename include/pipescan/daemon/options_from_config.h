#pragma once

#include <memory>

#include "pipescan/config/daemon_config.h"
#include "pipescan/hardware/button_service.h"
#include "pipescan/hardware/encoder_reader.h"
#include "pipescan/hardware/v4l2_frame_source.h"
#include "pipescan/pipeline/pipeline.h"
#include "pipescan/profile/scan_core_options.h"
#include "pipescan/record/recorder.h"
#include "pipescan/source/frame_source.h"

/// The daemon's edge (Cartographer's Create...Options): the one place that turns the validated
/// config into each module's own options. The modules below know no config file and no TOML
/// key: their options are plain values that must be valid, and config::loadDaemonConfig has
/// checked every range once, naming the key. A device error found only at run time (a control
/// the camera lacks) names the key through the namers made here.
/// Pure functions of the config (makeFrameSource aside); thread-safe.
namespace pipescan::daemon {

/// [scan]: rays and the laser plane's source.
profile::ScanCoreOptions scanCoreOptions(const config::DaemonConfig& config);

/// [pipeline], [threads], [scan], service.start_scanning, recorder.raw_every_nth (0 with the
/// recorder off). The test hooks (itemHook) stay unset.
pipeline::PipelineOptions pipelineOptions(const config::DaemonConfig& config);

/// [recorder] in the recorder's units.
record::RecorderOptions recorderOptions(const config::DaemonConfig& config);

/// [cameras], with a namer that names each setting by its key ("[cameras.left] gain").
hardware::V4l2FrameSourceOptions cameraSourceOptions(const config::CamerasConfig& cameras);
/// Names camera settings by the config's keys: ("left", "gain") -> "[cameras.left] gain",
/// ("", "layout") -> "[cameras] layout", ("colour", "") -> "[cameras.colour]".
hardware::CameraSettingNamer cameraSettingNamer();

/// [encoder] (mmPerCount stays 1: the rig's scale is applied where the rig is known).
hardware::EncoderReaderOptions encoderOptions(const config::EncoderConfig& encoder);

/// [button].
hardware::ButtonOptions buttonOptions(const config::ButtonConfig& button);

/// The source [source] kind names: the simulator (scenario, overrides file, seed, fps, frames,
/// paced, prerender, render threads), the recording, or the cameras and the encoder (with
/// scan.rig's rig). Throws InputError naming the file for an unusable scenario file, rig file or
/// RUN directory, or cameras that contradict the rig.
std::unique_ptr<source::FrameSource> makeFrameSource(const config::DaemonConfig& config);

}  // namespace pipescan::daemon
